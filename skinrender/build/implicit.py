"""Implicit modelling: signed distance primitives, smooth union and subtraction,
polygonization, smoothing.

Fields are negative inside. Only +, *, / and sqrt touch the data (no transcendental
functions, no BLAS), so that a build gives the same bytes on every machine.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


# --- primitives -----------------------------------------------------------------------

@dataclass(frozen=True)
class Capsule:
    """A tapered capsule (round cone) from a to b, radius ra at a and rb at b."""

    a: tuple
    b: tuple
    ra: float
    rb: float

    def distance(self, points: np.ndarray) -> np.ndarray:
        """(N, 3) -> (N,) approximate signed distance (exact for ra == rb)."""
        a, b = np.asarray(self.a, float), np.asarray(self.b, float)
        t = segment_parameter(points, a, b)
        closest = a + t[:, None] * (b - a)
        return length(points - closest) - (self.ra + t * (self.rb - self.ra))


@dataclass(frozen=True)
class Ellipsoid:
    """An axis-aligned ellipsoid around centre with semi-axes radii."""

    centre: tuple
    radii: tuple

    def distance(self, points: np.ndarray) -> np.ndarray:
        """(N, 3) -> (N,) signed distance, Quilez's first-order bound k0 (k0 - 1) / k1."""
        radii = np.asarray(self.radii, float)
        local = points - np.asarray(self.centre, float)
        k0 = length(local / radii)
        k1 = length(local / (radii * radii))
        return k0 * (k0 - 1.0) / np.maximum(k1, 1e-12)


@dataclass(frozen=True)
class Carve:
    """A primitive cut out of everything blended before it (an eye socket, say)."""

    shape: Capsule | Ellipsoid

    def distance(self, points: np.ndarray) -> np.ndarray:
        """(N, 3) -> (N,) the carved shape's own signed distance."""
        return self.shape.distance(points)


def length(vectors: np.ndarray) -> np.ndarray:
    """(N, 3) -> (N,) Euclidean lengths, summed axis by axis (no BLAS)."""
    return np.sqrt(vectors[:, 0] ** 2 + vectors[:, 1] ** 2 + vectors[:, 2] ** 2)


def segment_parameter(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(N, 3) points -> (N,) parameter in [0, 1] of the closest point on segment a-b."""
    ab = b - a
    ap = points - a
    along = ap[:, 0] * ab[0] + ap[:, 1] * ab[1] + ap[:, 2] * ab[2]
    return np.clip(along / max(float(ab[0] ** 2 + ab[1] ** 2 + ab[2] ** 2), 1e-12), 0.0, 1.0)


def segment_distance(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(N, 3) points -> (N,) distance to the segment a-b."""
    t = segment_parameter(points, a, b)
    return length(points - (a + t[:, None] * (b - a)))


def smooth_min(a: np.ndarray, b: np.ndarray, k: float) -> np.ndarray:
    """Polynomial smooth minimum: min(a, b) with a fillet of size k where they meet."""
    if k <= 0:
        return np.minimum(a, b)
    h = np.clip(0.5 + 0.5 * (b - a) / k, 0.0, 1.0)
    return b + h * (a - b) - k * h * (1.0 - h)


def smooth_subtract(a: np.ndarray, b: np.ndarray, k: float) -> np.ndarray:
    """a with b's inside cut away, the rim of the cut filleted by k: max(a, -b), smoothed."""
    return -smooth_min(-a, b, k)


def blend(fields: np.ndarray, blends: np.ndarray, carves: np.ndarray | None = None) -> np.ndarray:
    """(P, N) primitive fields -> (N,) their smooth union, primitive p blended in with k[p].

    carves: optional (P,) bool; a carved primitive is cut out of the union so far instead.
    """
    carves = np.zeros(len(fields), dtype=bool) if carves is None else carves
    total = fields[0]
    for field, k, carve in zip(fields[1:], blends[1:], carves[1:]):
        combine = smooth_subtract if carve else smooth_min
        total = combine(total, field, float(k))
    return total


# --- polygonization -------------------------------------------------------------------

def polygonize(field, lower: np.ndarray, upper: np.ndarray,
               spacing: float) -> tuple[np.ndarray, np.ndarray]:
    """Marching cubes of the zero set of ``field`` ((N, 3) -> (N,)) over a box.

    lower, upper: (3,) corners, padded by two cells so that the surface closes.
    Returns (V, 3) vertices and (F, 3) faces, counter-clockwise seen from outside.
    """
    from skimage.measure import marching_cubes

    lower = np.asarray(lower, float) - 2 * spacing
    counts = np.ceil((np.asarray(upper, float) + 2 * spacing - lower) / spacing).astype(int) + 1
    axes = [lower[i] + spacing * np.arange(counts[i]) for i in range(3)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    values = field(grid).reshape(tuple(counts))
    # A value of exactly 0 on a grid corner makes zero-area triangles: nudge it outside.
    values = np.where(np.abs(values) < 1e-9, 1e-9, values)
    vertices, faces, _normals, _values = marching_cubes(values, level=0.0,
                                                        spacing=(spacing,) * 3,
                                                        allow_degenerate=False)
    vertices = vertices.astype(np.float64) + lower
    faces = faces.astype(np.int64)
    if signed_volume(vertices, faces) < 0:
        faces = faces[:, ::-1].copy()
    return vertices, faces


def signed_volume(vertices: np.ndarray, faces: np.ndarray) -> float:
    """Volume enclosed by a closed mesh, positive when its faces wind outward."""
    a, b, c = (vertices[faces[:, i]] for i in range(3))
    cross = np.stack([b[:, 1] * c[:, 2] - b[:, 2] * c[:, 1],
                      b[:, 2] * c[:, 0] - b[:, 0] * c[:, 2],
                      b[:, 0] * c[:, 1] - b[:, 1] * c[:, 0]], axis=1)
    return float(np.sum(a * cross) / 6.0)


def largest_component(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Keep the largest edge-connected piece, vertices renumbered in their original order."""
    from scipy.sparse.csgraph import connected_components

    _count, labels = connected_components(adjacency(faces, len(vertices)), directed=False)
    keep_label = np.argmax(np.bincount(labels))
    keep = labels == keep_label
    renumber = np.cumsum(keep) - 1
    kept_faces = faces[keep[faces[:, 0]]]
    return vertices[keep], renumber[kept_faces]


def adjacency(faces: np.ndarray, vertex_count: int):
    """(V, V) sparse symmetric 0/1 matrix of the mesh's edges."""
    from scipy.sparse import coo_matrix

    rows = np.concatenate([faces[:, 0], faces[:, 1], faces[:, 2]])
    cols = np.concatenate([faces[:, 1], faces[:, 2], faces[:, 0]])
    matrix = coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(vertex_count,) * 2).tocsr()
    matrix = ((matrix + matrix.T) > 0).astype(np.float64)
    return matrix.tocsr()


def averaging_operator(faces: np.ndarray, vertex_count: int):
    """(V, V) sparse matrix taking each vertex to the mean of its neighbours."""
    from scipy.sparse import diags

    edges = adjacency(faces, vertex_count)
    degree = np.asarray(edges.sum(axis=1)).ravel()
    return (diags(1.0 / np.maximum(degree, 1.0)) @ edges).tocsr()


def taubin_smooth(vertices: np.ndarray, faces: np.ndarray, iterations: int = 10,
                  lam: float = 0.5, mu: float = -0.53) -> np.ndarray:
    """λ|μ smoothing: shrink then inflate, so the staircase goes and the volume stays.

    vertices: (V, 3); faces: (F, 3). Returns the smoothed (V, 3).
    """
    average = averaging_operator(faces, len(vertices))
    smoothed = vertices.copy()
    for _ in range(iterations):
        for factor in (lam, mu):
            smoothed = smoothed + factor * (average @ smoothed - smoothed)
    return smoothed
