"""Test-only stand-ins for the scene math another branch writes
(``skinrender.scene.cameras`` and ``skinrender.scene.crowd``), installed only where
those modules are absent, so that the scene's plumbing is tested before they land. The
tests of the math itself (a follow camera, a path camera, a crowd of 15) run on the
real modules only, and skip without them."""

from __future__ import annotations

import sys
import types
from collections import namedtuple

import numpy as np

CameraTrack = namedtuple("CameraTrack", "eye target fov_y up")


class SceneValueError(ValueError):
    def __init__(self, pointer, problem):
        super().__init__(f"{pointer}: {problem}")
        self.pointer, self.problem = pointer, problem


def check_camera(spec, where):
    if spec.get("type") != "fixed":
        raise SceneValueError(f"{where}/type", "the stand-in knows fixed cameras only")


def camera_path(spec, times, hips, aspect):
    count = len(times)
    return CameraTrack(np.tile(np.asarray(spec["eye"], float), (count, 1)),
                       np.tile(np.asarray(spec["target"], float), (count, 1)),
                       np.full(count, float(spec.get("fov", 45.0))), np.array([0.0, 1.0, 0.0]))


class CrowdError(Exception):
    pass


def place_crowd(radii, paths, rng, area_for):
    """Characters side by side along x, far enough apart for their discs and paths."""
    reach = max(float(np.abs(p).max()) if len(p) else 0.0 for p in paths)
    spacing = 2.0 * (float(np.max(radii)) + reach) * 1.01
    order = rng.permutation(len(radii))
    positions = np.stack([order * spacing, np.zeros(len(radii))], axis=1)
    return positions, np.zeros(len(radii))


def install(monkeypatch) -> bool:
    """Put the stand-ins in place of the absent modules; True where any was needed."""
    needed = False
    for name, members in (("cameras", dict(CameraTrack=CameraTrack, SceneValueError=SceneValueError,
                                           check_camera=check_camera, camera_path=camera_path)),
                          ("crowd", dict(CrowdError=CrowdError, place_crowd=place_crowd))):
        try:
            __import__(f"skinrender.scene.{name}")
        except ImportError:
            module = types.ModuleType(f"skinrender.scene.{name}")
            module.__dict__.update(members)
            monkeypatch.setitem(sys.modules, f"skinrender.scene.{name}", module)
            needed = True
    return needed
