"""The sine-driven walk cycle: from frame numbers to each joint's local rotation."""

from __future__ import annotations

import numpy as np

from .errors import SkinrenderError
from .quaternions import slerp


def walk_phases(frames: int, cycles: float = 1.0) -> np.ndarray:
    """(N,) phase 2π·cycles·k/N of frame k; a whole number of cycles loops seamlessly."""
    return 2.0 * np.pi * cycles * np.arange(frames) / frames


def walk_parameters(frames: int, cycles: float = 1.0) -> np.ndarray:
    """(N,) the walk parameter t = sin(phase) in [-1, 1] for each frame."""
    return np.sin(walk_phases(frames, cycles))


def blend_pose(poses: np.ndarray, t) -> np.ndarray:
    """Local rotations at walk parameter t.

    t >= 0 slerps rest (pose 1) -> pose 2 by t; t < 0 slerps rest -> pose 3 by -t. A model
    with only two poses uses |t| with pose 2, as the original homework did.

    poses: (P, J, 4), P >= 2; t: scalar or (N,). Returns (J, 4) or (N, J, 4).
    """
    if len(poses) < 2:
        raise SkinrenderError("the model has only its rest pose; animating it needs pose 2")
    t = np.asarray(t, dtype=np.float64)
    rest, forward = poses[0], poses[1]
    backward = poses[2] if len(poses) >= 3 else poses[1]
    amount = np.abs(t)[..., None]
    target = np.where((t < 0)[..., None, None], backward, forward)
    return slerp(rest, target, amount)


def pose_rotations(poses: np.ndarray, pose_number: int) -> np.ndarray:
    """(J, 4) rotations of pose ``pose_number``, counted from 1 like the homework's poses."""
    if not 1 <= pose_number <= len(poses):
        raise SkinrenderError(f"pose {pose_number} does not exist: the model has poses "
                              f"1..{len(poses)}")
    return poses[pose_number - 1]
