"""The floor: a soft grey disc under the model, fading to the background at its rim.

It is one static pyrender mesh, a unit disc in y = 0 made once; each frame only its node's
pose changes, which places it (scaled to its radius, at its centre) in that frame's draw
coordinates. It is a node of its own, so that a pass that must show the model alone (a
depth map, a mask) can leave it out, and it casts no shadow (nothing is under it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model import Material

SEGMENTS = 96          # around the disc: its rim is a 96-gon
RINGS = 24             # from the centre out; the fade gets most of them
FADE_START = 0.3       # share of the radius where the grey starts fading out
# Floor albedo (linear): lit by the three-point rig it shows as a soft grey (sRGB about
# 0.85 in the open) against the white background; its shadow is a darker grey.
FLOOR = Material(name="floor", base_color=(0.62, 0.62, 0.62, 1.0), metallic=0.0,
                 roughness=1.0, alpha_mode="BLEND")


@dataclass(frozen=True)
class Floor:
    """A ground plane: a disc of ``radius`` around ``centre`` (3,), a world point whose y
    is the floor's height, facing up (+y)."""

    centre: np.ndarray
    radius: float

    def rim(self) -> np.ndarray:
        """(SEGMENTS, 3) world points of its rim, which bound every point of it (the disc
        is their convex hull), for fitting clip planes."""
        angles = 2 * np.pi * np.arange(SEGMENTS) / SEGMENTS
        ring = np.stack([np.cos(angles), np.zeros(SEGMENTS), np.sin(angles)], axis=1)
        return np.asarray(self.centre, dtype=np.float64) + self.radius * ring

    def pose(self, origin: np.ndarray, unit: float) -> np.ndarray:
        """(4, 4) the unit disc's node pose in draw coordinates whose origin (3,) and
        unit are a DrawFrame's: (centre + radius · p - origin) / unit, in float64."""
        pose = np.eye(4)
        pose[:3, :3] *= self.radius / unit
        pose[:3, 3] = (np.asarray(self.centre, dtype=np.float64) - origin) / unit
        return pose


def fade(radius: np.ndarray) -> np.ndarray:
    """Opacity at (N,) radii (share of the floor's radius): 1 inside FADE_START, then a
    smoothstep down to 0 at the rim."""
    x = np.clip((np.asarray(radius, dtype=np.float64) - FADE_START) / (1 - FADE_START), 0, 1)
    return 1.0 - x * x * (3.0 - 2.0 * x)


def unit_disc() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The disc's (V, 3) vertices (radius 1, y = 0), (V, 4) linear RGBA colours (white,
    alpha the fade) and (F, 3) faces, counter-clockwise seen from above.

    Rings are spaced evenly inside FADE_START and more densely over the fade, so that the
    colours interpolated between rings follow the smoothstep closely.
    """
    inner = np.linspace(0.0, FADE_START, 5)[1:]
    radii = np.concatenate([inner, np.linspace(FADE_START, 1.0, RINGS - 3)[1:]])
    angles = 2 * np.pi * np.arange(SEGMENTS) / SEGMENTS
    rings = radii[:, None, None] * np.stack([np.cos(angles), np.sin(angles)], axis=-1)[None]
    flat = np.vstack([[0.0, 0.0], rings.reshape(-1, 2)])
    vertices = np.stack([flat[:, 0], np.zeros(len(flat)), flat[:, 1]], axis=1)
    colours = np.ones((len(vertices), 4))
    colours[:, 3] = fade(np.hypot(flat[:, 0], flat[:, 1]))
    nxt = (np.arange(SEGMENTS) + 1) % SEGMENTS
    ring = np.arange(SEGMENTS)
    # x = cos, z = sin: increasing angle turns from +x to +z, clockwise seen from +y, so
    # each triangle lists the later angle first.
    centre_fan = np.stack([np.zeros(SEGMENTS, int), 1 + nxt, 1 + ring], axis=1)
    quads = []
    for k in range(len(radii) - 1):
        a, b = 1 + k * SEGMENTS, 1 + (k + 1) * SEGMENTS
        quads.append(np.stack([a + ring, a + nxt, b + nxt], axis=1))
        quads.append(np.stack([a + ring, b + nxt, b + ring], axis=1))
    faces = np.vstack([centre_fan, *quads])
    return vertices, colours, faces


def floor_mesh(pyrender, material):
    """The unit disc as a pyrender Mesh, with ``material`` (a pyrender material)."""
    vertices, colours, faces = unit_disc()
    normals = np.tile([0.0, 1.0, 0.0], (len(vertices), 1))
    primitive = pyrender.Primitive(positions=vertices, normals=normals, color_0=colours,
                                   indices=faces, material=material)
    return pyrender.Mesh([primitive])
