"""A local pose: what animation hands to forward kinematics, for a batch of frames."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class LocalPose:
    """Local node transforms for F frames.

    translations: (F, N, 3); rotations: (F, N, 4) unit quaternions (w, x, y, z); scales:
    (F, N, 3); animated: (N,) bool, the nodes whose TRS these arrays set (the others keep
    their rest transform exactly); morph_weights: node -> (F, T) weights of the morph
    targets of the mesh that node instances (nodes not listed keep their defaults).
    """

    translations: np.ndarray
    rotations: np.ndarray
    scales: np.ndarray
    animated: np.ndarray
    morph_weights: dict = field(default_factory=dict)

    def __len__(self) -> int:
        return self.rotations.shape[0]

    @classmethod
    def rest(cls, skeleton, frames: int = 1) -> "LocalPose":
        """The rest pose, repeated for ``frames`` frames."""
        n = len(skeleton)
        return cls(translations=np.broadcast_to(skeleton.translations, (frames, n, 3)),
                   rotations=np.broadcast_to(skeleton.rotations, (frames, n, 4)),
                   scales=np.broadcast_to(skeleton.scales, (frames, n, 3)),
                   animated=np.zeros(n, dtype=bool))

    @classmethod
    def of_rotations(cls, skeleton, rotations: np.ndarray) -> "LocalPose":
        """(N, 4) or (F, N, 4) rotations of every node, with the rest translations and
        scales: the homework's key poses and walk."""
        rotations = np.asarray(rotations, dtype=np.float64)
        if rotations.ndim == 2:
            rotations = rotations[None]
        frames, n = rotations.shape[:2]
        return cls(translations=np.broadcast_to(skeleton.translations, (frames, n, 3)),
                   rotations=rotations,
                   scales=np.broadcast_to(skeleton.scales, (frames, n, 3)),
                   animated=np.ones(n, dtype=bool))

    def frames(self, index) -> "LocalPose":
        """The frames ``index`` selects (a slice or an index array), as a LocalPose."""
        index = np.arange(len(self))[index]
        index = np.atleast_1d(index)
        return LocalPose(self.translations[index], self.rotations[index], self.scales[index],
                         self.animated, {n: w[index] for n, w in self.morph_weights.items()})


@dataclass(frozen=True)
class PoseSequence:
    """Given poses shown one after another: frame k (at time k) is pose k; one pose is a
    still, held at any time.

    poses: a LocalPose of P frames; framed_with: (clip, timeline) whose frames the camera
    frames instead of these poses alone (so that a still of a clip, or of a key pose, has
    the camera of the whole animation).
    """

    poses: LocalPose
    framed_with: tuple | None = None
    name: str = "poses"

    @property
    def duration(self) -> float:
        return float(len(self.poses)) if len(self.poses) > 1 else 0.0

    def sample(self, skeleton, times) -> LocalPose:
        # Clipped as floats: a time past int64's range (a still at 1e20 s) holds the last pose.
        times = np.clip(np.round(np.atleast_1d(np.asarray(times, np.float64))), 0,
                        len(self.poses) - 1)
        index = times.astype(np.int64)
        return self.poses.frames(index)

    def framing(self, skeleton, timeline):
        if self.framed_with is None:
            yield self.poses
        else:
            clip, clip_timeline = self.framed_with
            yield from clip.framing(skeleton, clip_timeline)

    def centre_pose(self, skeleton) -> LocalPose | None:
        """The framed clip's centre pose, if it has one (see :func:`framing.frame_camera`)."""
        clip = None if self.framed_with is None else self.framed_with[0]
        return getattr(clip, "centre_pose", lambda skeleton: None)(skeleton)


def Still(pose: LocalPose, framed_with: tuple | None = None) -> PoseSequence:  # noqa: N802
    """One pose (a LocalPose of one frame) held: a clip of no length, for single images."""
    return PoseSequence(pose, framed_with, name="pose")
