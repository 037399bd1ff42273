"""Skinning: rest-pose vertices and normals to posed ones, given per-joint transforms.

Weights are kept as each vertex's K strongest influences (K = the most non-zero weights
any vertex has). Linear blending picks the cheaper of a dense BLAS product over all J
joints and a gather of the K influences (see LinearBlend); DQS always gathers.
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

    @classmethod
    def strongest_first(cls, joints: np.ndarray, weights: np.ndarray) -> "Influences":
        """(V, K) joints and weights (a glTF JOINTS_n/WEIGHTS_n set) with each row sorted by
        weight, strongest first (DQS aligns every influence with the first); entries of
        weight 0 point at joint 0."""
        weights = np.asarray(weights, dtype=np.float64)
        order = np.argsort(-weights, axis=1, kind="stable")
        picked = np.take_along_axis(weights, order, axis=1)
        joints = np.take_along_axis(np.asarray(joints, dtype=np.int64), order, axis=1)
        return cls(joints=np.where(picked > 0, joints, 0), weights=picked)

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


# BLAS multiplies the dense (V, J) weights about this many times faster per product than
# numpy gathers the K sparse influences (measured on 2 cores): dense wins unless J > 16 K.
DENSE_ADVANTAGE = 16


class RowSkinning:
    """What a skinning method sets up once per mesh: the rest pose as (3, V) rows and,
    when a BLAS product beats gathering K influences, the weights as dense (J, V).

    vertices, normals: (V, 3) rest pose; influences: (V, K); joint_count: J.
    """

    def __init__(self, vertices: np.ndarray, normals: np.ndarray, influences: Influences,
                 joint_count: int):
        self.rest = np.ascontiguousarray(np.asarray(vertices, dtype=np.float64).T)      # (3, V)
        self.rest_normals = np.ascontiguousarray(np.asarray(normals, dtype=np.float64).T)
        self.influences = influences
        k = influences.joints.shape[1]
        self.dense_weights = (np.ascontiguousarray(influences.to_dense(joint_count).T)  # (J, V)
                              if joint_count <= DENSE_ADVANTAGE * k else None)


class LinearBlend(RowSkinning):
    """Linear blend skinning for one mesh, set up once and applied per frame.

    Works on rows, (3, V) per quantity, so that every step is a long contiguous vector
    operation; the blend Σ_j w_j M(j) is one BLAS product with the dense weights when
    that is cheaper than gathering each vertex's K influences.

    vertices, normals: (V, 3) rest pose; influences: (V, K); joint_count: J.
    """

    def blend(self, transforms: np.ndarray) -> np.ndarray:
        """(J, 3, 4) joint transforms -> (12, V): row 4i + c is entry (i, c) of Σ_k w_k M(j_k)."""
        flat = transforms.reshape(len(transforms), 12)
        if self.dense_weights is not None:
            return flat.T @ self.dense_weights
        return np.ascontiguousarray(blend_transforms(transforms, self.influences).reshape(-1, 12).T)

    def __call__(self, transforms: np.ndarray, rest: np.ndarray | None = None,
                 rest_normals: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(J, 3, 4) transforms -> posed (V, 3) vertices and (V, 3) unit normals (views of
        (3, V) rows). rest, rest_normals: (3, V) rows to skin instead of the rest pose
        given at set-up (a morphed mesh, say)."""
        b = self.blend(transforms)
        x, y, z = self.rest if rest is None else rest
        nx, ny, nz = self.rest_normals if rest_normals is None else rest_normals
        posed, turned = np.empty((3, b.shape[1])), np.empty((3, b.shape[1]))
        scratch = np.empty(b.shape[1])
        for i in range(3):  # each output coordinate is a few whole-mesh in-place vector ops
            m0, m1, m2, t = b[4 * i:4 * i + 4]
            _dot3(m0, m1, m2, x, y, z, out=posed[i], scratch=scratch)
            posed[i] += t
            _dot3(m0, m1, m2, nx, ny, nz, out=turned[i], scratch=scratch)
        length = np.sqrt(np.einsum("iv,iv->v", turned, turned))
        np.divide(turned, length, out=turned, where=length > 0)  # zero stays zero
        return posed.T, turned.T


def _dot3(a0, a1, a2, b0, b1, b2, out: np.ndarray, scratch: np.ndarray) -> None:
    """out = a0 b0 + a1 b1 + a2 b2, elementwise over (V,) rows, without temporaries."""
    np.multiply(a0, b0, out=out)
    np.multiply(a1, b1, out=scratch)
    out += scratch
    np.multiply(a2, b2, out=scratch)
    out += scratch


def blend_transforms(transforms: np.ndarray, influences: Influences) -> np.ndarray:
    """Σ_k w_k M(j_k) per vertex: (J, 3, 4) joint transforms -> (V, 3, 4)."""
    flat = transforms.reshape(len(transforms), 12)
    blended = np.einsum("vk,vkc->vc", influences.weights, flat[influences.joints])
    return blended.reshape(-1, 3, 4)


def linear_blend_skinning(vertices: np.ndarray, normals: np.ndarray, transforms: np.ndarray,
                          influences: Influences) -> tuple[np.ndarray, np.ndarray]:
    """v' = Σ_j w_j F(j) A(j)^-1 v, and normals through the same blended matrices.

    vertices, normals: (V, 3) rest pose; transforms: (J, 3, 4) from Rig.skinning_transforms.
    Returns posed (V, 3) vertices and (V, 3) unit normals. To skin many frames of one
    mesh, make a :class:`LinearBlend` once instead.
    """
    return LinearBlend(vertices, normals, influences, len(transforms))(transforms)


def apply_vertex_transforms(transforms: np.ndarray, vertices: np.ndarray,
                            normals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each vertex through its own transform: v' = M v + t, n' = normalize(M n).

    transforms: (V, 3, 4); vertices, normals: (V, 3). Returns (V, 3) vertices and normals.
    """
    linear = transforms[:, :, :3]
    posed = np.einsum("vij,vj->vi", linear, vertices) + transforms[:, :, 3]
    posed_normals = normalize_rows(np.einsum("vij,vj->vi", linear, normals))
    return posed, posed_normals
