"""Skinning: rest-pose vertices and normals to posed ones, given per-joint transforms.

Weights are kept as each vertex's K strongest influences (K = the most non-zero weights
any vertex has), so the cost grows with K, not with the joint count.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Influences:
    """Sparse skinning weights.

    joints: (V, K) int64 joint indices; weights: (V, K) float64, rows summing to 1
    (padding entries have weight 0 and joint 0).
    """

    joints: np.ndarray
    weights: np.ndarray

    @classmethod
    def from_dense(cls, weights: np.ndarray) -> "Influences":
        """(V, J) dense weights -> the same weights as (V, K) influences, K <= J."""
        weights = np.asarray(weights, dtype=np.float64)
        k = max(1, int((weights > 0).sum(axis=1).max()))
        order = np.argsort(-weights, axis=1, kind="stable")[:, :k]
        picked = np.take_along_axis(weights, order, axis=1)
        return cls(joints=np.where(picked > 0, order, 0), weights=picked)

    def to_dense(self, joint_count: int) -> np.ndarray:
        """(V, J) dense weights."""
        dense = np.zeros((len(self.joints), joint_count))
        np.add.at(dense, (np.arange(len(self.joints))[:, None], self.joints), self.weights)
        return dense


def vertex_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Area-weighted unit normals from counter-clockwise faces.

    vertices: (V, 3); faces: (F, 3). Returns (V, 3); vertices no face uses get (0, 0, 0).
    """
    corners = vertices[faces]
    face_normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    normals = np.zeros_like(vertices, dtype=np.float64)
    for corner in range(3):
        for axis in range(3):
            normals[:, axis] += np.bincount(faces[:, corner], weights=face_normals[:, axis],
                                            minlength=len(vertices))
    return normalize_rows(normals)


def normalize_rows(vectors: np.ndarray) -> np.ndarray:
    """(..., 3) -> unit length; zero vectors stay zero."""
    length = np.linalg.norm(vectors, axis=-1, keepdims=True)
    return np.divide(vectors, length, out=np.zeros_like(vectors), where=length > 0)


def blend_transforms(transforms: np.ndarray, influences: Influences) -> np.ndarray:
    """Σ_k w_k M(j_k) per vertex: (J, 3, 4) joint transforms -> (V, 3, 4)."""
    flat = transforms.reshape(len(transforms), 12)
    blended = np.einsum("vk,vkc->vc", influences.weights, flat[influences.joints])
    return blended.reshape(-1, 3, 4)


def linear_blend_skinning(vertices: np.ndarray, normals: np.ndarray, transforms: np.ndarray,
                          influences: Influences) -> tuple[np.ndarray, np.ndarray]:
    """v' = Σ_j w_j F(j) A(j)^-1 v, and normals through the same blended matrices.

    vertices, normals: (V, 3) rest pose; transforms: (J, 3, 4) from Rig.skinning_transforms.
    Returns posed (V, 3) vertices and (V, 3) unit normals.
    """
    return apply_vertex_transforms(blend_transforms(transforms, influences), vertices, normals)


def apply_vertex_transforms(transforms: np.ndarray, vertices: np.ndarray,
                            normals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each vertex through its own transform: v' = M v + t, n' = normalize(M n).

    transforms: (V, 3, 4); vertices, normals: (V, 3). Returns (V, 3) vertices and normals.
    """
    linear = transforms[:, :, :3]
    posed = np.einsum("vij,vj->vi", linear, vertices) + transforms[:, :, 3]
    posed_normals = normalize_rows(np.einsum("vij,vj->vi", linear, normals))
    return posed, posed_normals
