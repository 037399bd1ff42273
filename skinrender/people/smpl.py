"""The SMPL family's forward pass, as the smplx package computes it (its ``lbs.py``),
in numpy and vectorized over frames: shape blend shapes, joint regression, pose
correctives from ``posedirs``, then linear blend skinning about the regressed joints.

F frames, V vertices, J joints, S shape coefficients, P = 9 (J - 1) pose features.
"""

from __future__ import annotations

import numpy as np

from ..model import hierarchy_levels
from ..rig import chain


def blend_shapes(coefficients: np.ndarray, directions: np.ndarray) -> np.ndarray:
    """(..., S) coefficients, (V, 3, S) directions -> (..., V, 3) offsets Σ_s b_s D_s."""
    return np.einsum("...s,vcs->...vc", coefficients, directions)


def regress_joints(regressor: np.ndarray, vertices: np.ndarray) -> np.ndarray:
    """(J, V) regressor, (..., V, 3) vertices -> (..., J, 3) joint locations."""
    return np.einsum("jv,...vc->...jc", regressor, vertices)


def rodrigues(rotations: np.ndarray) -> np.ndarray:
    """(..., 3) axis-angle vectors -> (..., 3, 3) rotation matrices (smplx's
    ``batch_rodrigues``: the angle is |r + 1e-8|, so r = 0 is exactly the identity)."""
    rotations = np.asarray(rotations, dtype=np.float64)
    angle = np.linalg.norm(rotations + 1e-8, axis=-1, keepdims=True)
    axis = rotations / angle
    x, y, z = np.moveaxis(axis, -1, 0)
    zero = np.zeros_like(x)
    cross = np.stack([zero, -z, y, z, zero, -x, -y, x, zero], axis=-1)
    cross = cross.reshape(rotations.shape[:-1] + (3, 3))
    sin, cos = np.sin(angle)[..., None], np.cos(angle)[..., None]
    return np.eye(3) + sin * cross + (1 - cos) * (cross @ cross)


def pose_features(rotations: np.ndarray) -> np.ndarray:
    """(..., J, 3, 3) local rotations -> (..., 9 (J - 1)): R_j - I of every joint but the
    root, each flattened row by row (what ``posedirs`` multiplies)."""
    features = rotations[..., 1:, :, :] - np.eye(3)
    return features.reshape(rotations.shape[:-3] + (-1,))


def pose_offsets(features: np.ndarray, directions: np.ndarray) -> np.ndarray:
    """(..., P) pose features, (P, V, 3) directions (``posedirs``, pose features first)
    -> (..., V, 3) pose-corrective offsets."""
    return np.tensordot(features, directions, axes=1)


def rigid_transforms(rotations: np.ndarray, joints: np.ndarray,
                     parents: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(F, J, 3, 3) local rotations about (J, 3) or (F, J, 3) rest joints, (J,) parents
    (-1 for the root) -> (F, J, 4, 4) joint-to-world transforms G and (F, J, 4, 4)
    skinning transforms A = G · T(-joint) (smplx's ``batch_rigid_transform``)."""
    joints = np.broadcast_to(joints, rotations.shape[:-2] + (3,))
    offsets = joints.copy()
    offsets[:, 1:] -= joints[:, parents[1:]]
    local = np.zeros(rotations.shape[:-2] + (4, 4))
    local[..., :3, :3] = rotations
    local[..., :3, 3] = offsets
    local[..., 3, 3] = 1.0
    world = chain(parents, local, hierarchy_levels(parents))
    skinning = world.copy()
    skinning[..., :3, 3] -= np.einsum("fjab,fjb->fja", world[..., :3, :3], joints)
    return world, skinning


def skin_vertices(weights: np.ndarray, skinning: np.ndarray, vertices: np.ndarray) -> np.ndarray:
    """(V, J) weights, (F, J, 4, 4) skinning transforms, (F, V, 3) posed-rest vertices ->
    (F, V, 3) skinned vertices Σ_j w_vj A_j v."""
    blended = np.einsum("vj,fjab->fvab", weights, skinning[..., :3, :])
    return np.einsum("fvab,fvb->fva", blended[..., :3], vertices) + blended[..., 3]


def forward(body, full_pose: np.ndarray, betas: np.ndarray | None = None,
            expression: np.ndarray | None = None,
            trans: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """A body (:class:`.body.Body`) posed: (F, J, 3) axis-angle rotations of every joint in
    its order, (B,) betas (at most the body's shape space; default its own), (E,) or
    (F, E) SMPL-X expression coefficients, (F, 3) translations -> (F, V, 3) vertices and
    (F, J, 3) joints, as smplx's ``lbs`` gives them (then + trans)."""
    full_pose = np.asarray(full_pose, dtype=np.float64)
    v_shaped = body.shaped(body.betas if betas is None else betas, expression)  # (F,) V, 3
    joints = regress_joints(body.J_regressor, v_shaped)
    rotations = rodrigues(full_pose)
    v_posed = v_shaped + pose_offsets(pose_features(rotations), body.pose_directions)
    world, skinning = rigid_transforms(rotations, joints, body.parents)
    vertices = skin_vertices(body.weights, skinning, v_posed)
    posed_joints = world[..., :3, 3]
    if trans is not None:
        trans = np.asarray(trans, dtype=np.float64)[:, None, :]
        vertices, posed_joints = vertices + trans, posed_joints + trans
    return vertices, posed_joints


def hand_poses(body, left: np.ndarray, right: np.ndarray, use_pca: bool = False,
               flat_hand_mean: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """SMPL-H's and SMPL-X's hand conventions, as smplx applies them: (F, C) PCA
    coefficients of each hand (use_pca: C <= 45 components of ``hands_components``) or
    (F, 45) axis-angles -> (F, 15, 3) axis-angles of each hand's joints, with the hands'
    mean pose ``hands_mean`` added unless flat_hand_mean (AMASS's convention: flat)."""
    hands = []
    for pose, components, mean in ((left, body.hands_components[0], body.hands_mean[0]),
                                   (right, body.hands_components[1], body.hands_mean[1])):
        pose = np.asarray(pose, dtype=np.float64)
        if use_pca:
            pose = pose @ components[:pose.shape[-1]]
        if not flat_hand_mean:
            pose = pose + mean
        hands.append(pose.reshape(pose.shape[:-1] + (15, 3)))
    return hands[0], hands[1]
