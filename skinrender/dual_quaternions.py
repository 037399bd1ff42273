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
from .skinning import Influences, RowSkinning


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
    return blended_rows(dual_quaternions, influences).T.reshape(-1, 2, 4)


def blended_rows(dual_quaternions: np.ndarray, influences: Influences,
                 dense_weights: np.ndarray | None = None) -> np.ndarray:
    """blend_dual_quaternions as (8, V) rows: real w x y z, then dual w x y z.

    dense_weights: optionally the same weights as (J, V), which makes the sum one BLAS
    product (cheaper than gathering when J is not much more than K).
    """
    flat = dual_quaternions.reshape(len(dual_quaternions), 8)
    real = flat[:, :4]
    # Influence j of a vertex whose strongest joint is r keeps its sign iff q_r · q_j >= 0:
    # a (J, J) table, looked up per vertex, rather than a dot per vertex and influence.
    keeps = np.where(real @ real.T < 0, -1.0, 1.0)
    reference = influences.joints[:, 0]
    if dense_weights is not None:
        rows = flat.T @ (dense_weights * keeps[:, reference])
    else:
        signed = influences.weights * keeps[reference[:, None], influences.joints]
        rows = np.einsum("vk,vkc->cv", signed, flat[influences.joints])
    rows /= np.sqrt(np.einsum("cv,cv->v", rows[:4], rows[:4]))
    return rows


def dual_quaternion_skinning(vertices: np.ndarray, normals: np.ndarray, transforms: np.ndarray,
                             influences: Influences) -> tuple[np.ndarray, np.ndarray]:
    """Skin with blended dual quaternions: rigid per vertex, so no candy-wrapper collapse.

    vertices, normals: (V, 3) rest pose; transforms: (J, 3, 4) rigid, from
    Rig.skinning_transforms (each joint becomes a dual quaternion once). Returns posed
    (V, 3) vertices and (V, 3) unit normals.
    """
    return DualQuaternionBlend(vertices, normals, influences, len(transforms))(transforms)


class DualQuaternionBlend(RowSkinning):
    """Dual quaternion skinning for one mesh, set up once and applied per frame, like
    :class:`skinning.LinearBlend`: on (3, V) rows, each vertex rotated by its blended
    quaternion directly (v' = v + w t + r × t with t = 2 r × v) and translated.

    vertices, normals: (V, 3) rest pose; influences: (V, K); joint_count: J.
    """

    def __call__(self, transforms: np.ndarray, rest: np.ndarray | None = None,
                 rest_normals: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(J, 3, 4) rigid transforms -> posed (V, 3) vertices and (V, 3) unit normals;
        rest, rest_normals: (3, V) rows to skin instead of the set-up rest pose."""
        rows = blended_rows(dual_quaternion_from_transform(transforms), self.influences,
                            self.dense_weights)
        w, r, d0, d = rows[0], rows[1:4], rows[4], rows[5:8]
        translation = 2.0 * (w * d - d0 * r + _cross(r, d))
        posed = _rotate(w, r, self.rest if rest is None else rest) + translation
        turned = _rotate(w, r, self.rest_normals if rest_normals is None else rest_normals)
        return posed.T, turned.T


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross products of (3, V) rows."""
    return np.stack([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


def _rotate(w: np.ndarray, r: np.ndarray, v: np.ndarray) -> np.ndarray:
    """(3, V) rows v turned by the unit quaternions (w (V,), r (3, V))."""
    t = 2.0 * _cross(r, v)
    return v + w * t + _cross(r, t)
