"""Closed surfaces for models built in code: sphere-like grids of rings between two poles.

A grid has R rings of S points, closed around, between pole 0 (before ring 0) and pole 1
(after ring R-1). :func:`sphere_grid` lays it out welded, one vertex per point, for
normals and weights; :func:`seamed_grid` lays out the same grid for a texture mapped by
(ring, around) coordinates, which needs its seam and poles cut: the first point of each
ring is repeated at the end (texture coordinate 1 around instead of 0), and each pole
has one copy per segment (each at that segment's middle around).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def sphere_grid(rings: int, segments: int) -> np.ndarray:
    """(F, 3) faces over [pole 0, ring 0 (S points), ..., ring R-1, pole 1]: 2·S·R
    triangles, each turning from ring r to ring r+1 and then along +around."""
    ring = lambda r: 1 + r * segments + np.arange(segments)   # noqa: E731
    following = lambda index: np.roll(index, -1)                # noqa: E731
    faces = [np.stack([np.zeros(segments, np.int64), ring(0), following(ring(0))], axis=1)]
    for r in range(rings - 1):
        a, b = ring(r), ring(r + 1)
        faces.append(np.stack([a, b, following(b)], axis=1))
        faces.append(np.stack([a, following(b), following(a)], axis=1))
    last, pole = ring(rings - 1), 1 + rings * segments
    faces.append(np.stack([last, np.full(segments, pole), following(last)], axis=1))
    return np.concatenate(faces).astype(np.int64)


@dataclass(frozen=True)
class SeamedGrid:
    """A grid laid out with its seam and poles cut (see the module docstring).

    welded: (V,) the welded vertex (as :func:`sphere_grid` numbers them) each vertex
    copies; ring: (V,) its ring coordinate (-1 for pole 0, R for pole 1); around: (V,) its
    around coordinate in segments, 0..S; faces: (F, 3), the welded faces renumbered.
    """

    welded: np.ndarray
    ring: np.ndarray
    around: np.ndarray
    faces: np.ndarray


def seamed_grid(rings: int, segments: int) -> SeamedGrid:
    """The grid of :func:`sphere_grid` with its seam column and poles duplicated.

    Layout: S copies of pole 0, then each ring's S + 1 points (the last repeats the
    first), then S copies of pole 1.
    """
    s, width = segments, segments + 1
    j = np.arange(s)
    ring = lambda r: s + r * width + j                  # noqa: E731  (points 0..S-1)
    pole1 = s + rings * width
    faces = [np.stack([j, ring(0), ring(0) + 1], axis=1)]
    for r in range(rings - 1):
        a, b = ring(r), ring(r + 1)
        faces.append(np.stack([a, b, b + 1], axis=1))
        faces.append(np.stack([a, b + 1, a + 1], axis=1))
    last = ring(rings - 1)
    faces.append(np.stack([last, pole1 + j, last + 1], axis=1))

    ring_points = 1 + np.arange(rings)[:, None] * s + np.arange(width)[None, :] % s
    welded = np.concatenate([np.zeros(s, np.int64), ring_points.reshape(-1),
                             np.full(s, 1 + rings * s)])
    ring_of = np.concatenate([np.full(s, -1.0), np.repeat(np.arange(rings, dtype=np.float64),
                                                           width), np.full(s, float(rings))])
    middle = j + 0.5
    around = np.concatenate([middle, np.tile(np.arange(width, dtype=np.float64), rings), middle])
    return SeamedGrid(welded=welded, ring=ring_of, around=around,
                      faces=np.concatenate(faces).astype(np.int64))


def signed_volume(vertices: np.ndarray, faces: np.ndarray) -> float:
    """The volume a closed (F, 3) surface over (V, 3) vertices encloses: positive when its
    faces wind counter-clockwise seen from outside."""
    corners = vertices[faces]
    return float(np.einsum("ij,ij->i", corners[:, 0],
                           np.cross(corners[:, 1], corners[:, 2])).sum()) / 6.0
