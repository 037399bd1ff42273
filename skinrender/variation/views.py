"""Random views (``--views random:K``): K camera directions, azimuth uniform in [0, 360)
and elevation uniform in [-10, 45] degrees (uniform in the angle, not on the sphere),
view i drawn from its own generator, so that random:2's views are random:4's first two."""

from __future__ import annotations

import numpy as np

from ..rendering.camera import view_direction
from .seeds import VIEWS, generator

ELEVATIONS = (-10.0, 45.0)


def random_views(seed: int, count: int) -> list[tuple[float, float]]:
    """``count`` (azimuth, elevation) pairs in degrees."""
    if count < 1:
        raise ValueError(f"random views need a count of at least 1, not {count}")
    views = []
    for view in range(count):
        rng = generator(seed, VIEWS, 0, view)
        azimuth = float(rng.uniform(0.0, 360.0))
        views.append((azimuth, float(rng.uniform(*ELEVATIONS))))
    return views


def directions(views) -> tuple[tuple[float, float, float], ...]:
    """(azimuth, elevation) pairs -> unit directions from the centre to the camera, as
    View.directions takes them (:func:`..rendering.camera.view_direction`)."""
    return tuple(tuple(float(x) for x in view_direction(a, e)) for a, e in views)


def view_angles(camera_pose: np.ndarray, centre: np.ndarray) -> tuple[float, float]:
    """(azimuth in [0, 360), elevation) in degrees of a (4, 4) camera pose seen from the
    point it looks at (``--view``'s convention): what the annotations record per frame."""
    direction = np.asarray(camera_pose, dtype=np.float64)[:3, 3] - np.asarray(centre, float)
    direction /= np.linalg.norm(direction)
    azimuth = float(np.degrees(np.arctan2(direction[0], direction[2]))) % 360.0
    elevation = float(np.degrees(np.arcsin(np.clip(direction[1], -1.0, 1.0))))
    return azimuth, elevation


def random_count(text: str) -> int | None:
    """``--views``' ``random:K`` -> K (1 to 360, as ``--views K``); None for any other
    value (a plain count, for the option's own parsing); ValueError with the reason for
    a bad K."""
    if not text.startswith("random:"):
        return None
    count = text[len("random:"):]
    if not count.isdigit() or not 1 <= int(count) <= 360:
        raise ValueError(f"random:K needs a whole number K from 1 to 360, not {count!r}")
    return int(count)
