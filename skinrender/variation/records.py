"""What the annotations record of a run's variation: at the top, the seed (given or
drawn) and the part names; per frame and view, where the camera looked from, the
background image and the key light."""

from __future__ import annotations

import numpy as np

from .lights import light_record
from .views import view_angles


def frame_variation(camera_pose: np.ndarray, centre, background: str | None,
                    lighting) -> dict:
    """One frame's record in one view: ``azimuth`` and ``elevation`` (degrees, as
    ``--view`` takes them) of ``camera_pose`` (4, 4) about ``centre`` (the camera path's),
    ``background`` (the image's path, or null), ``light`` (the key light: its direction
    towards the light in world coordinates, its azimuth and elevation relative to the
    camera, its intensity and linear RGB colour)."""
    azimuth, elevation = view_angles(camera_pose, centre)
    return {"azimuth": azimuth, "elevation": elevation, "background": background,
            "light": light_record(lighting, camera_pose)}


def run_variation(seed: int, part_names=None) -> dict:
    """The top-level fields: ``seed``, and ``part_names`` (label i is part_names[i - 1])
    when parts are written."""
    out = {"seed": int(seed)}
    if part_names is not None:
        out["part_names"] = list(part_names)
    return out
