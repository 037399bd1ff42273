"""Offscreen rendering with pyrender: backend choice (:mod:`.backends`), the camera
(:mod:`.camera`), what is drawn of each part (:mod:`.parts`) and the per-run renderer
(:mod:`.renderer`).

pyrender (and PyOpenGL under it) is imported only when a renderer is made, after
PYOPENGL_PLATFORM is set, so that commands which do not render stay fast.
"""

from .backends import (ALL_PACKAGES, BACKENDS, PACKAGES, choose_backend, egl_available,
                       osmesa_available)
from .camera import (FRAME_FILL, VIEW_DIRECTION, YFOV, CameraPath, DrawFrame, clip_distances,
                     fit_distance, look_at, orbit_angle, orbit_direction)
from .parts import DrawPart, encloses_volume, homework_part, is_closed_oriented
from .renderer import BACKGROUND, Renderer

__all__ = ["ALL_PACKAGES", "BACKENDS", "PACKAGES", "choose_backend", "egl_available",
           "osmesa_available", "FRAME_FILL", "VIEW_DIRECTION", "YFOV", "CameraPath",
           "DrawFrame", "clip_distances", "fit_distance", "look_at", "orbit_angle",
           "orbit_direction", "DrawPart", "encloses_volume", "homework_part",
           "is_closed_oriented", "BACKGROUND", "Renderer"]
