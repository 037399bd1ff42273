"""Forward kinematics: local joint rotations to the transforms that skinning applies.

Transforms are (..., 4, 4) homogeneous matrices acting on column vectors; every function
takes any number of leading batch dimensions (frames, say).
"""

from __future__ import annotations

import numpy as np

from .quaternions import quaternion_to_matrix


def local_transforms(offsets: np.ndarray, rotations: np.ndarray) -> np.ndarray:
    """T(j) · R(j) per joint.

    offsets: (J, 3); rotations: (..., J, 4) unit quaternions. Returns (..., J, 4, 4).
    """
    rotations = np.asarray(rotations, dtype=np.float64)
    local = np.zeros(rotations.shape[:-1] + (4, 4))
    local[..., :3, :3] = quaternion_to_matrix(rotations)
    local[..., :3, 3] = offsets
    local[..., 3, 3] = 1.0
    return local


def forward_kinematics(parents: np.ndarray, offsets: np.ndarray,
                       rotations: np.ndarray) -> np.ndarray:
    """F(j) = F(p(j)) · T(j) · R(j), in one pass because parents precede children.

    parents: (J,); offsets: (J, 3); rotations: (..., J, 4). Returns (..., J, 4, 4).
    """
    local = local_transforms(offsets, rotations)
    world = np.empty_like(local)
    for j, parent in enumerate(parents):
        world[..., j, :, :] = local[..., j, :, :] if parent < 0 else \
            world[..., parent, :, :] @ local[..., j, :, :]
    return world


def skinning_transforms(world: np.ndarray, rest_world_inverse: np.ndarray) -> np.ndarray:
    """F(j) · A(j)^-1: rest-pose space to posed space, per joint.

    world: (..., J, 4, 4); rest_world_inverse: (J, 4, 4). Returns (..., J, 3, 4), the
    bottom row (0 0 0 1) dropped.
    """
    return (world @ rest_world_inverse)[..., :3, :]


class Rig:
    """A skeleton with its rest pose, ready to turn rotations into skinning transforms.

    parents: (J,); offsets: (J, 3); rest_rotations: (J, 4).
    """

    def __init__(self, parents: np.ndarray, offsets: np.ndarray, rest_rotations: np.ndarray):
        self.parents = np.asarray(parents, dtype=np.int64)
        self.offsets = np.asarray(offsets, dtype=np.float64)
        self.rest_world = forward_kinematics(self.parents, self.offsets, rest_rotations)
        self.rest_world_inverse = np.linalg.inv(self.rest_world)

    @classmethod
    def from_model(cls, model) -> "Rig":
        return cls(model.parents, model.offsets, model.rest_rotations)

    @property
    def joint_count(self) -> int:
        return len(self.parents)

    def world(self, rotations: np.ndarray) -> np.ndarray:
        """(..., J, 4) local rotations -> (..., J, 4, 4) joint-to-world transforms F."""
        return forward_kinematics(self.parents, self.offsets, rotations)

    def skinning_transforms(self, rotations: np.ndarray) -> np.ndarray:
        """(..., J, 4) local rotations -> (..., J, 3, 4) transforms F(j) A(j)^-1."""
        return skinning_transforms(self.world(rotations), self.rest_world_inverse)

    def joint_positions(self, rotations: np.ndarray) -> np.ndarray:
        """(..., J, 4) local rotations -> (..., J, 3) joint positions in world space."""
        return self.world(rotations)[..., :3, 3]
