"""The homework's sine-driven walk: from times (or frame numbers) to each joint's local
rotation, as a clip like any other."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import SkinrenderError
from ..quaternions import slerp
from .pose import LocalPose

# One walk cycle lasts 2 s: `walk`'s default 60 frames at 30 fps, so that `play --clip walk`
# gives walk's frames.
WALK_DURATION = 2.0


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


@dataclass(frozen=True)
class WalkClip:
    """The walk as a clip named ``walk``, one cycle long: at time s the phase is
    2π s / duration and the walk parameter t = sin(phase) (see :func:`blend_pose`).

    key_poses: (P, N, 4) rotations of every node, P >= 2, pose 1 the rest pose.
    """

    key_poses: np.ndarray
    name: str = "walk"
    duration: float = WALK_DURATION
    interpolations: tuple[str, ...] = ("sine",)

    @property
    def channels(self) -> tuple:
        return ()

    def parameters(self, times: np.ndarray) -> np.ndarray:
        """(F,) seconds -> (F,) walk parameters t in [-1, 1]."""
        return np.sin(2.0 * np.pi * np.asarray(times, dtype=np.float64) / self.duration)

    def sample(self, skeleton, times: np.ndarray) -> LocalPose:
        return LocalPose.of_rotations(skeleton, blend_pose(self.key_poses, self.parameters(times)))

    def framing(self, skeleton, timeline):
        """Yield the key poses: the walk swings between them, so they bound what it shows."""
        yield LocalPose.of_rotations(skeleton, self.key_poses)

    def centre_pose(self, skeleton) -> LocalPose:
        """The pose whose bounding box centre the camera looks at: the rest pose, as the
        homework viewer did."""
        return LocalPose.of_rotations(skeleton, self.key_poses[0])
