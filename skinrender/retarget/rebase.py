"""One rig in two files whose rest frames differ: a model's own BVH export played back
on the model.

A BVH joint has no rest rotation (its frame is the world's at rest), so the export of a
glTF model keeps every joint's name and rest position but not its rest orientation, and
binding its channels by name (:mod:`.binding`) would turn each joint about the wrong
axes. Where every joint of the motion has a namesake in the model at the same rest
position (:func:`rest_positions_agree`), each model joint j instead takes its namesake
s's change of world orientation since rest and its world position:

    W_m(t)[j] = [ D_s(t) · L_m0(j) | P_s(t) ],  D_s(t) = R_s(t) · R_s0^T

(L_m0 the linear part of the model joint's rest world transform, scale included), and
its local transform is its parent's world inverted times that; the model's other nodes
keep their rest transforms. That reproduces the model's own clip wherever the export
kept it (every joint's world position exactly, to the digits the file holds).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..animation import LocalPose
from ..model import Skeleton
from ..quaternions import matrix_to_quaternion
from ..rig import local_transforms, rest_world, world_transforms
from .body import rotation_part


def rest_positions_agree(source: Skeleton, target: Skeleton, pairs, tolerance: float) -> bool:
    """Whether each pair's two joints have the same rest world position, within
    ``tolerance`` times the size of the model's paired joints."""
    if not pairs:
        return False
    s = rest_world(source)[[p.source for p in pairs], :3, 3]
    t = rest_world(target)[[p.target for p in pairs], :3, 3]
    size = max(float(np.ptp(t, axis=0).max()), 1e-12)
    return bool(np.abs(s - t).max() <= tolerance * size)


@dataclass(frozen=True)
class RebasedClip:
    """``clip`` of the ``source`` skeleton played on a model's skeleton of
    ``target_size`` nodes (see the module docstring). targets, sources: (J,) the paired
    nodes; rest_inverse: (J, 3, 3) R_s0^T of the sources; model_rest: (J, 3, 3) L_m0 of
    the targets."""

    clip: object
    source: Skeleton
    targets: np.ndarray
    sources: np.ndarray
    rest_inverse: np.ndarray
    model_rest: np.ndarray
    target_size: int

    @classmethod
    def of(cls, source, clip, target, pairs) -> "RebasedClip":
        """The clip for Models ``source`` (giving ``clip``) and ``target``, paired by
        ``pairs`` (matching.Pair)."""
        targets = np.array([p.target for p in pairs], dtype=np.int64)
        sources = np.array([p.source for p in pairs], dtype=np.int64)
        s_rest = rest_world(source.skeleton)[sources, :3, :3]
        return cls(clip, source.skeleton, targets, sources,
                   np.swapaxes(rotation_part(s_rest), -1, -2),
                   rest_world(target.skeleton)[targets, :3, :3], len(target.skeleton))

    @property
    def name(self) -> str:
        return self.clip.name

    @property
    def duration(self) -> float:
        return float(self.clip.duration)

    @property
    def interpolations(self) -> tuple[str, ...]:
        return self.clip.interpolations

    @property
    def channels(self) -> tuple:
        return ()

    @property
    def source_clip(self):
        return self.clip

    def sample(self, skeleton: Skeleton, times) -> LocalPose:
        """The model's local pose at (F,) seconds."""
        if len(skeleton) != self.target_size:
            raise ValueError("a rebased clip samples the skeleton it was made for")
        times = np.atleast_1d(np.asarray(times, dtype=np.float64))
        joints = self.joint_world(times)
        world = np.broadcast_to(rest_world(skeleton), (len(times),) + skeleton.rest_local.shape)
        world = self.model_world(skeleton, joints, world.copy())
        return self.local_pose(skeleton, world)

    def joint_world(self, times: np.ndarray) -> np.ndarray:
        """(F, J, 4, 4) the paired model joints' world transforms at (F,) times."""
        pose = self.clip.sample(self.source, times)
        source = world_transforms(self.source, local_transforms(self.source, pose))
        turn = rotation_part(source[:, self.sources, :3, :3]) @ self.rest_inverse
        out = np.zeros(turn.shape[:2] + (4, 4))
        out[..., :3, :3] = turn @ self.model_rest
        out[..., :3, 3] = source[:, self.sources][..., :3, 3]
        out[..., 3, 3] = 1.0
        return out

    def model_world(self, skeleton: Skeleton, joints: np.ndarray, world: np.ndarray):
        """(F, N, 4, 4) every model node's world transform: the paired joints' as given
        (``joints``, (F, J, 4, 4)), every other node at its rest under its parent,
        one depth level at a time."""
        driven = np.zeros(len(skeleton), dtype=bool)
        driven[self.targets] = True
        where = np.full(len(skeleton), -1)
        where[self.targets] = np.arange(len(self.targets))
        for level in skeleton.levels:
            parents = skeleton.parents[level]
            below = parents >= 0
            rest = level[~driven[level] & below]
            if len(rest):
                world[:, rest] = world[:, skeleton.parents[rest]] @ skeleton.rest_local[rest]
            own = level[driven[level]]
            if len(own):
                world[:, own] = joints[:, where[own]]
        return world

    def local_pose(self, skeleton: Skeleton, world: np.ndarray) -> LocalPose:
        """The LocalPose whose forward kinematics gives ``world`` at the paired joints:
        their local rotation and translation from their parents' world transforms (their
        rest scales kept), every other node at rest."""
        nodes = self.targets
        parents = skeleton.parents[nodes]
        parent_world = np.where((parents >= 0)[None, :, None, None],
                                world[:, np.maximum(parents, 0)], np.eye(4))
        local = np.linalg.solve(parent_world, world[:, nodes])
        frames, n = len(world), len(skeleton)
        translations = np.broadcast_to(skeleton.translations, (frames, n, 3)).copy()
        rotations = np.broadcast_to(skeleton.rotations, (frames, n, 4)).copy()
        translations[:, nodes] = local[..., :3, 3]
        rotations[:, nodes] = matrix_to_quaternion(rotation_part(local[..., :3, :3]))
        animated = np.zeros(n, dtype=bool)
        animated[nodes] = True
        return LocalPose(translations, rotations,
                         np.broadcast_to(skeleton.scales, (frames, n, 3)), animated)

    def framing(self, skeleton, timeline):
        """Yield the poses the camera must keep in view: every frame shown, in batches."""
        for numbers in timeline.chunks():
            yield self.sample(skeleton, timeline.times(numbers))
