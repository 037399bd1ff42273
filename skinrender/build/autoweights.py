"""Automatic skinning weights: bone distances within a body part, smoothed over the surface.

Each vertex belongs to one body part (the primitive it lies on). Only that part's joints
may drive it, weighted by inverse distance to each joint's bone segment; a few rounds of
averaging over the mesh's edges then blend the parts into each other where they meet.
"""

from __future__ import annotations

import numpy as np

from .implicit import averaging_operator, segment_distance

MAX_INFLUENCES = 4
DECIMALS = 6          # written weights are rounded, so a build is the same everywhere
NEGLIGIBLE = 1e-3     # smaller weights are dropped: they move nothing you could see


def bone_distances(vertices: np.ndarray, heads: np.ndarray, tails: np.ndarray) -> np.ndarray:
    """(V, 3) vertices, (J, 3) bone heads and tails -> (V, J) distance to each bone."""
    return np.stack([segment_distance(vertices, h, t) for h, t in zip(heads, tails)], axis=1)


def inverse_distance_weights(distances: np.ndarray, allowed: np.ndarray) -> np.ndarray:
    """(V, J) distances and (V, J) bool allowed joints -> (V, J) rows ∝ 1 / d^8.

    A high power keeps a thick limb's surface on its own bone (a thigh's top, under the
    belly, off the knee) and leaves the blending between bones to the smoothing. The
    eighth power is three squarings, not pow(), so that it rounds the same everywhere.
    """
    squared = np.maximum(distances, 1e-3) ** 2
    fourth = squared * squared
    closeness = 1.0 / (fourth * fourth)
    closeness = np.where(allowed, closeness, 0.0)
    return closeness / closeness.sum(axis=1, keepdims=True)


def smooth_weights(weights: np.ndarray, faces: np.ndarray, iterations: int) -> np.ndarray:
    """Average (V, J) weights over each vertex's neighbours ``iterations`` times."""
    average = averaging_operator(faces, len(weights))
    for _ in range(iterations):
        weights = average @ weights
    return weights


def keep_strongest(weights: np.ndarray, count: int = MAX_INFLUENCES,
                   decimals: int = DECIMALS, negligible: float = NEGLIGIBLE) -> np.ndarray:
    """(V, J) -> (V, J) with each row's ``count`` largest weights, rounded, summing to 1.

    Weights under ``negligible`` (of the row's sum) are dropped. The strongest weight
    takes up the rounding so that every row sums to 1 exactly as written; ties keep the
    lower joint index.
    """
    order = np.argsort(-weights, axis=1, kind="stable")
    rows = np.arange(len(weights))[:, None]
    kept = np.zeros_like(weights)
    top = order[:, :count]
    kept[rows, top] = weights[rows, top]
    kept = np.where(kept >= negligible * kept.sum(axis=1, keepdims=True), kept, 0.0)
    kept = np.round(kept / kept.sum(axis=1, keepdims=True), decimals)
    strongest = order[:, 0]
    others = kept.sum(axis=1) - kept[rows[:, 0], strongest]
    kept[rows[:, 0], strongest] = 1.0 - others
    return kept


def part_weights(vertices: np.ndarray, faces: np.ndarray, heads: np.ndarray,
                 tails: np.ndarray, allowed: np.ndarray,
                 iterations: int = 20) -> np.ndarray:
    """The whole scheme: (V, J) skinning weights, <= 4 per vertex, rows summing to 1.

    vertices (V, 3), faces (F, 3); heads, tails (J, 3) each joint's bone segment;
    allowed (V, J) bool, the joints of the body part each vertex lies on.
    """
    weights = inverse_distance_weights(bone_distances(vertices, heads, tails), allowed)
    weights = keep_strongest(weights, decimals=12)
    return keep_strongest(smooth_weights(weights, faces, iterations))
