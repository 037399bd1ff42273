"""Retargeting as a clip: the source clip sampled and posed on its own skeleton, and the
model's local pose derived from it (see :mod:`.plan` for the rules), for a batch of
frames at once.

Per batch of F frames: forward kinematics of the source; D_s(t) = R_s(t) R_s0^T for the
driving joints; R_m(t) = D(t) A_j for every driven model joint (the torso's D slerped
between two source joints); the torso turned as one about its first joint so that the
model's hips-to-head line points along the source's; the hips placed at the scaled
travel; then the model's hierarchy walked level by level, each driven joint's local
rotation R_parent(t)^T R_m(t) (its rest translation and scale kept, the hips' translation
set so that they land on their travel), every other node at its rest. Then, unless it
is off, foot locking (:mod:`.legs`) holds each planted foot where it landed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..animation import LocalPose
from ..quaternions import axis_angle_to_quaternion, matrix_to_quaternion, \
    quaternion_to_matrix, slerp
from ..rig import compose, local_transforms, world_transforms
from .body import rotation_part, smallest_rotation, unit
from .legs import FootLock, lock_feet
from .plan import Plan, ground_times

CHUNK = 256         # frames posed at once while looking for the lowest point


@dataclass(frozen=True)
class RetargetClip:
    """A source clip played on another rig: ``name`` and ``duration`` are the source
    clip's; sample it like any clip (for the model's skeleton, ``plan`` was made for).
    feet: its foot locking (None: off, the retargeted pose as it is)."""

    plan: Plan
    target_size: int
    feet: FootLock | None = None

    @property
    def name(self) -> str:
        return self.plan.clip.name

    @property
    def duration(self) -> float:
        return float(self.plan.clip.duration)

    @property
    def interpolations(self) -> tuple[str, ...]:
        return ("retargeted",)

    @property
    def channels(self) -> tuple:
        return ()

    @property
    def source_clip(self):
        return self.plan.clip

    def sample(self, skeleton, times: np.ndarray) -> LocalPose:
        """The model's local pose at (F,) seconds of the source clip."""
        if len(skeleton) != self.target_size:
            raise ValueError("a retargeted clip samples the skeleton it was made for")
        times = np.atleast_1d(np.asarray(times, dtype=np.float64))
        pose = retarget_pose(self.plan, skeleton, times)
        if self.feet is None:
            return pose
        return lock_feet(self.feet, skeleton, pose, times)

    def framing(self, skeleton, timeline):
        """Yield the poses the camera must keep in view: every frame shown, in batches."""
        for numbers in timeline.chunks():
            yield self.sample(skeleton, timeline.times(numbers))


def source_world(plan: Plan, times: np.ndarray) -> np.ndarray:
    """(F, S, 4, 4) the source's world transforms at (F,) times."""
    pose = plan.clip.sample(plan.source, times)
    return world_transforms(plan.source, local_transforms(plan.source, pose))


def driven_rotations(plan: Plan, world: np.ndarray) -> np.ndarray:
    """(F, S, 4, 4) source world -> (F, M1 + M2, 3, 3) world rotations of the model's
    driven joints (direct first, then the torso chain)."""
    delta = rotation_part(world[:, plan.drivers, :3, :3]) @ plan.rest_inverse    # D_s(t)
    direct = delta[:, plan.direct_driver] @ plan.direct_aligned
    if not len(plan.chain):
        return direct
    between = slerp(matrix_to_quaternion(delta[:, plan.chain_a]),
                    matrix_to_quaternion(delta[:, plan.chain_b]), plan.chain_w)
    chain = quaternion_to_matrix(between) @ plan.chain_aligned
    chain = straighten_torso(plan, world, direct[:, plan.hips_column], chain)
    if len(plan.shoulders):
        chain = twist_to_shoulders(plan, world, direct[:, plan.hips_column], chain)
        chain = straighten_torso(plan, world, direct[:, plan.hips_column], chain)
    return np.concatenate([direct, chain], axis=1)


def twist_to_shoulders(plan: Plan, world: np.ndarray, hips: np.ndarray,
                       chain: np.ndarray) -> np.ndarray:
    """The chain's (F, M2, 3, 3) rotations twisted about the source's hips-to-head line so
    that, seen along it, the shoulder line each joint carries turns evenly from where the
    hips (``hips``: (F, 3, 3) their world rotations) carry it to the source's own (its
    upper arms' positions): joint i of M2 by (i + 1) / M2 of the way. A take may put the
    torso's twist in its clavicles rather than its chest (Bandai Namco's do, by 90
    degrees): the shoulders' positions say where the chest faces, whatever its joint
    says."""
    axis = unit(world[:, plan.head, :3, 3] - world[:, plan.hips, :3, 3])          # (F, 3)
    wanted = world[:, plan.shoulders[0], :3, 3] - world[:, plan.shoulders[1], :3, 3]
    base = hips @ plan.shoulder_vectors[0]                                       # (F, 3)
    carried = np.einsum("fmij,mj->fmi", chain, plan.shoulder_vectors[1:])        # (F, M2, 3)
    total = turn_about(axis, base, wanted)                                       # (F,)
    now = turn_about(axis[:, None], base[:, None], carried)                      # (F, M2)
    shares = np.arange(1, chain.shape[1] + 1) / chain.shape[1]
    error = np.angle(np.exp(1j * (total[:, None] * shares - now)))               # (-pi, pi]
    turns = quaternion_to_matrix(axis_angle_to_quaternion(
        np.broadcast_to(axis[:, None], chain.shape[:2] + (3,)), error))
    return turns @ chain


def turn_about(axis: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(...) the signed angle (radians) from (..., 3) a to b about unit (..., 3) axis, both
    seen along it (0 where either lies along the axis)."""
    flat = [v - np.sum(v * axis, axis=-1, keepdims=True) * axis for v in (a, b)]
    sine = np.sum(np.cross(flat[0], flat[1]) * axis, axis=-1)
    cosine = np.sum(flat[0] * flat[1], axis=-1)
    seen = np.minimum(*(np.linalg.norm(v, axis=-1) for v in flat)) > 1e-12
    return np.where(seen, np.arctan2(sine, cosine), 0.0)


def straighten_torso(plan: Plan, world: np.ndarray, hips: np.ndarray,
                     chain: np.ndarray) -> np.ndarray:
    """The chain's (F, M2, 3, 3) rotations turned, all by one rotation per frame about
    the chain's first joint, so that the model's hips-to-head line is parallel to the
    source's. hips: (F, 3, 3) the hips' world rotations.

    With a the hips' segment and r the rest of the chain, the head must lie along the
    source's unit direction c: a + x = λ c with |x| = |r|, so
    λ = c·a + sqrt((c·a)² - |a|² + |r|²), and the turn is the smallest from r to x.
    """
    a = hips @ plan.hips_vector                                      # (F, 3)
    r = np.einsum("fmij,mj->fi", chain, plan.chain_vectors)          # (F, 3)
    c = unit(world[:, plan.head, :3, 3] - world[:, plan.hips, :3, 3])
    along = np.sum(c * a, axis=-1)
    reach = along ** 2 - np.sum(a * a, axis=-1) + np.sum(r * r, axis=-1)
    x = (along + np.sqrt(np.maximum(reach, 0.0)))[:, None] * c - a
    return smallest_rotation(r, x)[:, None] @ chain


def retarget_pose(plan: Plan, skeleton, times: np.ndarray) -> LocalPose:
    """The model's LocalPose at (F,) times (see the module docstring)."""
    world_s = source_world(plan, times)
    rotations_w = driven_rotations(plan, world_s)                     # (F, M, 3, 3)
    hips_at = plan.origin + plan.scale * world_s[:, plan.hips, :3, 3]
    frames, n = len(times), len(skeleton)
    translations = np.broadcast_to(skeleton.translations, (frames, n, 3)).copy()
    rotations = np.broadcast_to(skeleton.rotations, (frames, n, 4)).copy()
    scales = np.broadcast_to(skeleton.scales, (frames, n, 3))
    world = np.empty((frames, n, 4, 4))
    for level in plan.levels:
        parent = np.broadcast_to(np.eye(4), (frames, len(level.nodes), 4, 4)).copy()
        inner = level.parents >= 0
        parent[:, inner] = world[:, level.parents[inner]]
        local = np.broadcast_to(skeleton.rest_local[level.nodes],
                                (frames, len(level.nodes), 4, 4)).copy()
        if len(level.driven):
            nodes = level.nodes[level.driven]
            parent_rotation = rotation_part(parent[:, level.driven, :3, :3])
            wanted = swing_only(plan, skeleton, rotations_w[:, level.columns], level.columns,
                                nodes, parent_rotation)
            turn = np.swapaxes(parent_rotation, -1, -2)
            rotations[:, nodes] = matrix_to_quaternion(turn @ wanted)
            if level.hips >= 0:
                back = np.linalg.inv(parent[:, level.hips])
                translations[:, level.nodes[level.hips]] = \
                    (back[:, :3, :3] @ hips_at[..., None])[..., 0] + back[:, :3, 3]
            local[:, level.driven] = compose(translations[:, nodes], rotations[:, nodes],
                                             scales[:, nodes])
        world[:, level.nodes] = parent @ local
    animated = np.zeros(n, dtype=bool)
    animated[plan.direct] = True
    animated[plan.chain] = True
    return LocalPose(translations, rotations, np.ascontiguousarray(scales), animated)


def swing_only(plan: Plan, skeleton, wanted: np.ndarray, columns: np.ndarray,
               nodes: np.ndarray, parent: np.ndarray) -> np.ndarray:
    """(F, d, 3, 3) world rotations of a level's driven ``nodes``: ``wanted`` as it is,
    but for the joints of plan.swing (a clavicle), which follow their parent's world
    rotation (``parent``, (F, d, 3, 3)) from their rest and then turn by the smallest
    rotation that points their bone where ``wanted`` points it: the same bone direction,
    no twist of their own."""
    picked = np.flatnonzero(np.isin(columns, plan.swing))
    if not len(picked):
        return wanted
    bones = plan.swing_bones[np.searchsorted(plan.swing, columns[picked])]      # (w, 3)
    rest = rotation_part(skeleton.rest_local[nodes[picked], :3, :3])            # (w, 3, 3)
    follow = parent[:, picked] @ rest                                          # (F, w, 3, 3)
    turn = smallest_rotation(np.einsum("fwij,wj->fwi", follow, bones),
                             np.einsum("fwij,wj->fwi", wanted[:, picked], bones))
    out = wanted.copy()
    out[:, picked] = turn @ follow
    return out


def on_the_ground(plan: Plan, skeleton, joints: np.ndarray, feet: FootLock | None = None):
    """The plan with its hips' height set so that the lowest that the model's ``joints``
    reach over the clip is their lowest at rest: where the source touches its ground, the
    model touches its own (the source's ground need not be y = 0, nor its rest upright).
    With ``feet`` (a foot lock made for ``plan``), the lowest is the locked pose's, and the
    result is (plan, the lock raised as much as the hips)."""
    import dataclasses

    from ..rig import rest_world

    lowest = np.inf
    times = ground_times(plan.clip)
    for begin in range(0, len(times), CHUNK):
        some = times[begin:begin + CHUNK]
        pose = retarget_pose(plan, skeleton, some)
        if feet is not None:
            pose = lock_feet(feet, skeleton, pose, some)
        world = world_transforms(skeleton, local_transforms(skeleton, pose))
        lowest = min(lowest, float(world[:, joints, 1, 3].min()))
    rise = float(rest_world(skeleton)[joints, 1, 3].min()) - lowest
    raised = dataclasses.replace(plan, origin=plan.origin + np.array([0.0, rise, 0.0]))
    return raised if feet is None else (raised, feet.raised(rise))
