"""Scenes: several characters in one shot, a set around them, a camera that moves; and a
single model's shot, a scene of one.

:mod:`.frames` is the one frame loop: a Shot (a cast, its timeline, its cameras) in,
frames out; :mod:`.framing` frames the camera to what the shot shows; :mod:`.single`
makes the Shot of one model (a clip, the walk, a held pose) and :mod:`.build` the Shot
of a scene file. :mod:`.cast` poses the characters together (a single-character render
is a cast of one), :mod:`.truth` reads each character's ground truth from the
renderer's passes, :mod:`.spec` checks a scene file, :mod:`.tracks` turns a scene camera's track into
the loop's camera, :mod:`.crowds` draws a crowd and :mod:`.write` saves a scene as
drawn; :mod:`.cameras` (with :mod:`.camera_checks` and :mod:`.camera_curves`) and
:mod:`.crowd` are the camera and placement math.
"""
