"""Dual quaternion skinning (Kavan et al., "Geometric Skinning with Approximate Dual
Quaternion Blending", 2008).

A unit dual quaternion q_r + ε q_d is stored as a (..., 2, 4) array: [..., 0, :] is the
real part q_r, the rotation as a (w, x, y, z) unit quaternion, and [..., 1, :] the dual
part q_d = ½ (0, t) q_r for the translation t. q and -q are the same rigid transform.
"""

from __future__ import annotations

import numpy as np

from .quaternions import matrix_to_quaternion, quaternion_conjugate, quaternion_multiply, \
    quaternion_to_matrix
from .skinning import Influences, apply_vertex_transforms


def dual_quaternion_from_transform(transforms: np.ndarray) -> np.ndarray:
    """(..., 3, 4) rigid transforms [R | t] -> (..., 2, 4) unit dual quaternions."""
    transforms = np.asarray(transforms, dtype=np.float64)
    real = matrix_to_quaternion(transforms[..., :3, :3])
    translation = np.concatenate([np.zeros(real.shape[:-1] + (1,)), transforms[..., :3, 3]],
                                 axis=-1)
    dual = 0.5 * quaternion_multiply(translation, real)
    return np.stack([real, dual], axis=-2)


def dual_quaternion_to_transform(dual_quaternions: np.ndarray) -> np.ndarray:
    """(..., 2, 4) dual quaternions with a unit real part -> (..., 3, 4) rigid [R | t].

    t = 2 vec(q_d q_r*), which is Kavan et al.'s translation term: it stays right when a
    blend leaves q_d not quite orthogonal to q_r.
    """
    real, dual = dual_quaternions[..., 0, :], dual_quaternions[..., 1, :]
    translation = 2.0 * quaternion_multiply(dual, quaternion_conjugate(real))[..., 1:]
    return np.concatenate([quaternion_to_matrix(real), translation[..., None]], axis=-1)


def blend_dual_quaternions(dual_quaternions: np.ndarray, influences: Influences) -> np.ndarray:
    """Per vertex, normalize(Σ_k ±w_k q(j_k)): (J, 2, 4) joints -> (V, 2, 4) unit.

    Each influence's sign puts its real part in the hemisphere of the vertex's strongest
    influence (column 0), so that q and -q blend alike. The real parts of the sum then
    have a positive dot with the reference (>= its weight), so the norm is never zero.
    """
    picked = dual_quaternions[influences.joints]                       # (V, K, 2, 4)
    reference = picked[:, :1, 0, :]                                    # (V, 1, 4)
    alignment = np.sum(picked[:, :, 0, :] * reference, axis=-1)        # (V, K)
    signed = np.where(alignment < 0, -influences.weights, influences.weights)
    blended = np.einsum("vk,vkij->vij", signed, picked)
    return blended / np.linalg.norm(blended[:, 0, :], axis=-1)[:, None, None]


def dual_quaternion_skinning(vertices: np.ndarray, normals: np.ndarray, transforms: np.ndarray,
                             influences: Influences) -> tuple[np.ndarray, np.ndarray]:
    """Skin with blended dual quaternions: rigid per vertex, so no candy-wrapper collapse.

    vertices, normals: (V, 3) rest pose; transforms: (J, 3, 4) rigid, from
    Rig.skinning_transforms (each joint becomes a dual quaternion once). Returns posed
    (V, 3) vertices and (V, 3) unit normals.
    """
    joints = dual_quaternion_from_transform(transforms)
    blended = blend_dual_quaternions(joints, influences)
    return apply_vertex_transforms(dual_quaternion_to_transform(blended), vertices, normals)


class DualQuaternionBlend:
    """Dual quaternion skinning for one mesh, set up once and applied per frame, like
    :class:`skinning.LinearBlend`.

    vertices, normals: (V, 3) rest pose; influences: (V, K); joint_count: J (unused: the
    influences name the joints).
    """

    def __init__(self, vertices: np.ndarray, normals: np.ndarray, influences: Influences,
                 joint_count: int):
        self.vertices, self.normals, self.influences = vertices, normals, influences

    def __call__(self, transforms: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(J, 3, 4) rigid transforms -> posed (V, 3) vertices and (V, 3) unit normals."""
        return dual_quaternion_skinning(self.vertices, self.normals, transforms, self.influences)
