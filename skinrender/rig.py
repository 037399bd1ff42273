"""Forward kinematics: local node transforms to world transforms, and the per-joint
transforms that skinning applies.

G(n) = G(p(n)) · L(n), with L(n) = T(n) · R(n) · S(n) (or the node's fixed matrix). The
homework's F(j) = F(p(j)) · T(j) · R(j) is the case S = I. Transforms are (..., 4, 4)
matrices acting on column vectors; every function takes leading batch dimensions
(frames), and forward kinematics runs one batched product per depth of the hierarchy,
not one per node or frame.
"""

from __future__ import annotations

import numpy as np

from .model import Skeleton, hierarchy_levels
from .quaternions import quaternion_to_matrix


def compose(translations: np.ndarray, rotations: np.ndarray, scales: np.ndarray) -> np.ndarray:
    """T · R · S as matrices: (..., 3), (..., 4) unit quaternions, (..., 3) -> (..., 4, 4)."""
    rotations = np.asarray(rotations, dtype=np.float64)
    local = np.zeros(rotations.shape[:-1] + (4, 4))
    local[..., :3, :3] = quaternion_to_matrix(rotations) * np.asarray(scales)[..., None, :]
    local[..., :3, 3] = translations
    local[..., 3, 3] = 1.0
    return local


def local_transforms(skeleton: Skeleton, pose) -> np.ndarray:
    """(F, N, 4, 4) local transforms of a LocalPose of F frames: the TRS of the nodes the
    pose animates, every other node's rest transform exactly (a glTF ``matrix`` stays
    as given)."""
    frames = pose.rotations.shape[0]
    local = np.broadcast_to(skeleton.rest_local, (frames,) + skeleton.rest_local.shape).copy()
    moved = np.flatnonzero(pose.animated)
    if moved.size:
        local[:, moved] = compose(pose.translations[:, moved], pose.rotations[:, moved],
                                  pose.scales[:, moved])
    return local


def world_transforms(skeleton: Skeleton, local: np.ndarray) -> np.ndarray:
    """(..., N, 4, 4) local transforms -> (..., N, 4, 4) node-to-world transforms."""
    return chain(skeleton.parents, local, skeleton.levels)


def rest_world(skeleton: Skeleton) -> np.ndarray:
    """(N, 4, 4) node-to-world transforms in the rest pose."""
    return world_transforms(skeleton, skeleton.rest_local)


def chain(parents: np.ndarray, local: np.ndarray, levels: tuple[np.ndarray, ...]) -> np.ndarray:
    """G(n) = G(p(n)) · L(n) over (..., N, 4, 4), one batched product per depth level."""
    world = np.empty_like(local)
    world[..., levels[0], :, :] = local[..., levels[0], :, :]
    for nodes in levels[1:]:
        world[..., nodes, :, :] = world[..., parents[nodes], :, :] @ local[..., nodes, :, :]
    return world


def skinning_transforms(world: np.ndarray, skin) -> np.ndarray:
    """G(j) · IBM(j) for a skin's joints: (..., N, 4, 4) world -> (..., J, 3, 4), the
    bottom row (0 0 0 1) dropped."""
    return (world[..., skin.joints, :, :] @ skin.inverse_bind)[..., :3, :]


def forward_kinematics(parents: np.ndarray, offsets: np.ndarray,
                       rotations: np.ndarray) -> np.ndarray:
    """The homework's F(j) = F(p(j)) · T(j) · R(j) for a joint chain with parents[j] < j.

    parents: (J,); offsets: (J, 3); rotations: (..., J, 4). Returns (..., J, 4, 4).
    """
    rotations = np.asarray(rotations, dtype=np.float64)
    local = compose(np.broadcast_to(offsets, rotations.shape[:-1] + (3,)), rotations,
                    np.ones(rotations.shape[:-1] + (3,)))
    return chain(np.asarray(parents), local, hierarchy_levels(parents))
