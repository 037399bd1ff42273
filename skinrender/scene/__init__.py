"""Scenes: several characters in one shot, a set around them, a camera that moves.

:mod:`.cast` poses the characters together (a single-character render is a cast of
one), :mod:`.truth` reads each character's ground truth from the renderer's passes,
:mod:`.spec` checks a scene file, :mod:`.build` resolves it into the Shot that the one
frame loop (:mod:`..frames`) renders, :mod:`.tracks` turns a scene camera's track into
the loop's camera, :mod:`.crowds` draws a crowd and :mod:`.write` saves a scene as
drawn; :mod:`.cameras` (with :mod:`.camera_checks` and :mod:`.camera_curves`) and
:mod:`.crowd` are the camera and placement math.
"""
