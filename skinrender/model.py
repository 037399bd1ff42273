"""A skinned model: mesh, skeleton, weights and poses."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Model:
    """Everything skinning needs, validated against each other.

    Attributes:
        vertices: (V, 3) rest-pose positions, in mesh.obj order.
        faces: (F, 3) zero-based triangles.
        parents: (J,) parent joint of each joint, -1 for roots, parents[j] < j.
        offsets: (J, 3) joint offsets from the parent (absolute for roots).
        weights: (V, J) non-negative, each row summing to 1.
        poses: (P, J, 4) unit quaternions (w, x, y, z); poses[0] is the rest pose.
        joint_names: J names (``joint0``, ... when the folder has no joints.txt).
        name: the model's name (its folder's name).
    """

    vertices: np.ndarray
    faces: np.ndarray
    parents: np.ndarray
    offsets: np.ndarray
    weights: np.ndarray
    poses: np.ndarray
    joint_names: tuple[str, ...]
    name: str = "model"

    @property
    def joint_count(self) -> int:
        return len(self.parents)

    @property
    def pose_count(self) -> int:
        return len(self.poses)

    @property
    def rest_rotations(self) -> np.ndarray:
        """(J, 4) the rest pose's local rotations."""
        return self.poses[0]
