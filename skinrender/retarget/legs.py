"""Foot locking, the job between retargeting and forward kinematics: the retargeted local
pose in, the same pose out with each leg turned by an analytic two-bone IK so that a
planted foot stays where it landed (the contacts of :mod:`.contacts`).

Per leg and frame: the hip, knee and ankle from the retargeted pose; the thigh turned
about the hip and the shin about the knee (two rotations, R1 and R2) so that the ankle
reaches the contact's target with the bone lengths kept and the knee on the side of the
hip-to-ankle line it was on (its bending plane's normal kept: the retargeted knee
direction is the pole); the thigh's and shin's local rotations slerped from the
retargeted ones to those by the contact's lock weight; the foot's local rotation set so
that its world orientation stays the retargeted one. Frames whose weight is 0 are the
retargeted pose exactly. Parents' scales are taken as uniform (as retargeting takes
them).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..animation import LocalPose
from ..quaternions import matrix_to_quaternion, quaternion_to_matrix, slerp
from ..rig import local_transforms, world_transforms
from .body import rotation_part, smallest_rotation, unit
from .contacts import Contacts, lock_weights

SOFTNESS = 0.03         # of thigh plus shin: where a target nears the leg's reach, the
                        # ankle eases towards it and never gets there (a knee snapping
                        # straight would pop)
MIN_SOFTNESS = 0.005    # ... less where the retargeted leg is straighter, down to this
POLE_MIX = 0.05         # the rest hinge's weight in the bend plane (a straight leg's pole)


@dataclass(frozen=True)
class LockedLeg:
    """One leg of the model as foot locking turns it: thigh, shin, foot (model nodes; the
    shin below the thigh and the foot below the shin, other nodes between them allowed);
    axis: (3,) the knee's bending axis at rest in the thigh's frame; contacts: its
    source foot's."""

    side: str
    thigh: int
    shin: int
    foot: int
    axis: np.ndarray
    contacts: Contacts


@dataclass(frozen=True)
class FootLock:
    """The legs foot locking turns (those whose source foot plants at all)."""

    legs: tuple[LockedLeg, ...]

    def raised(self, height: float) -> "FootLock":
        """The same lock with every target ``height`` higher (the hips raised as much)."""
        up = np.array([0.0, height, 0.0])
        return FootLock(tuple(replace(leg, contacts=replace(leg.contacts,
                                                            targets=leg.contacts.targets + up))
                              for leg in self.legs))


def bone_frames(direction: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """(F, 3, 3) orthonormal frames: each (F, 3) direction, its reference made
    perpendicular to it, and their cross product."""
    d = unit(direction)
    n = unit(reference - np.sum(reference * d, axis=-1, keepdims=True) * d)
    return np.stack([d, n, np.cross(d, n)], axis=-1)


def soft_reach(distance: np.ndarray, l1: np.ndarray, l2: np.ndarray,
               straight: np.ndarray | None = None) -> np.ndarray:
    """(F,) hip-to-target distances -> the distances the ankle is put at: as they are up
    to l1 + l2 - s, then l1 + l2 - s exp(-(D - (l1 + l2 - s)) / s), which meets them with
    the same slope and tends to l1 + l2 without reaching it; and no nearer than |l1 - l2|
    (a knee folded flat). s is SOFTNESS (l1 + l2), less where the leg already reaches
    further (``straight``, (F,) its hip-to-ankle distance: a leg held where it is stays
    as it is), down to MIN_SOFTNESS (l1 + l2)."""
    full = l1 + l2
    soft = SOFTNESS * full
    if straight is not None:
        soft = np.clip(full - straight, MIN_SOFTNESS * full, soft)
    start = full - soft
    eased = full - soft * np.exp(-(distance - start) / np.where(soft > 0, soft, 1.0))
    return np.maximum(np.where(distance > start, eased, distance),
                      np.abs(l1 - l2) * 1.0001 + 1e-12 * full)


def two_bone(hip: np.ndarray, knee: np.ndarray, ankle: np.ndarray, target: np.ndarray,
             hinge: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The rotations that bring a leg's ankle to a target: (R1, R2), (F, 3, 3) each.

    hip, knee, ankle, target: (F, 3) world positions; hinge: (F, 3) the knee's bending
    axis (unit), which sets the bend plane where the leg is nearly straight. R1 turns the
    thigh (and all it carries) about the hip, then R2 the shin about the knee. With
    l1 = |knee - hip|, l2 = |ankle - knee| and D the hip-to-target distance (clamped to
    what the leg reaches), the new knee is hip + x d + h p, x = (l1² - l2² + D²) / 2D,
    h = sqrt(l1² - x²), d the unit hip-to-target direction and p = d x n the knee's side
    of it, n the bend plane's normal (upper x lower, plus POLE_MIX l1 l2 the hinge).
    """
    upper, lower = knee - hip, ankle - knee
    l1, l2 = np.linalg.norm(upper, axis=-1), np.linalg.norm(lower, axis=-1)
    normal = np.cross(upper, lower) + POLE_MIX * (l1 * l2)[:, None] * hinge
    d = unit(target - hip)
    reach = soft_reach(np.linalg.norm(target - hip, axis=-1), l1, l2,
                       np.linalg.norm(ankle - hip, axis=-1))
    p = unit(np.cross(d, normal))
    x = (l1 ** 2 - l2 ** 2 + reach ** 2) / (2.0 * reach)
    h = np.sqrt(np.maximum(l1 ** 2 - x ** 2, 0.0))
    new_knee = x[:, None] * d + h[:, None] * p                      # from the hip
    new_lower = reach[:, None] * d - new_knee
    turn_thigh = bone_frames(new_knee, np.cross(p, d)) @ np.swapaxes(bone_frames(upper, normal),
                                                                     -1, -2)
    turn_shin = smallest_rotation(np.einsum("fij,fj->fi", turn_thigh, lower), new_lower)
    return turn_thigh, turn_shin


def lock_feet(lock: FootLock, skeleton, pose: LocalPose, times: np.ndarray) -> LocalPose:
    """The retargeted ``pose`` at (F,) ``times`` with its planted feet locked (see the
    module docstring)."""
    rotations = pose.rotations.copy()
    world = world_transforms(skeleton, local_transforms(skeleton, pose))
    turns = rotation_part(world[..., :3, :3])                             # (F, N, 3, 3)
    for leg in lock.legs:
        weight, target = lock_weights(leg.contacts, times)
        on = weight > 0
        if on.any():
            rotations[on] = locked_leg(leg, skeleton, world[on], turns[on], rotations[on],
                                       weight[on], target[on])
    return LocalPose(pose.translations, rotations, pose.scales, pose.animated,
                     pose.morph_weights)


def parent_turn(skeleton, turns: np.ndarray, node: int) -> np.ndarray:
    """(F, 3, 3) the world rotation of ``node``'s parent (the identity for a root)."""
    parent = int(skeleton.parents[node])
    if parent < 0:
        return np.broadcast_to(np.eye(3), turns.shape[:1] + (3, 3))
    return turns[:, parent]


def locked_leg(leg: LockedLeg, skeleton, world: np.ndarray, turns: np.ndarray,
               rotations: np.ndarray, weight: np.ndarray, target: np.ndarray) -> np.ndarray:
    """(F, N, 4) local rotations with one leg locked: world (F, N, 4, 4) and turns
    (F, N, 3, 3) the retargeted world transforms and rotations; rotations (F, N, 4) the
    local ones; weight (F,) > 0 and target (F, 3) its lock."""
    thigh, shin, foot = leg.thigh, leg.shin, leg.foot
    position = world[..., :3, 3]
    hinge = np.einsum("fij,j->fi", turns[:, thigh], leg.axis)
    r1, r2 = two_bone(position[:, thigh], position[:, shin], position[:, foot], target, hinge)
    above, carry = parent_turn(skeleton, turns, thigh), parent_turn(skeleton, turns, shin)
    t = np.swapaxes
    # Local = parent^T world: the thigh's world becomes R1 W, the shin's R2 R1 W, and the
    # shin's parent (the thigh or a node below it) turns with the thigh, to R1 Q.
    thigh_local = t(above, -1, -2) @ r1 @ turns[:, thigh]
    shin_local = t(r1 @ carry, -1, -2) @ r2 @ r1 @ turns[:, shin]
    out = rotations.copy()
    out[:, thigh] = slerp(rotations[:, thigh], matrix_to_quaternion(thigh_local), weight)
    out[:, shin] = slerp(rotations[:, shin], matrix_to_quaternion(shin_local), weight)
    # The blended thigh and shin in the world, and the foot turned back to its own
    # world orientation (the nodes between them move rigidly with the bone above).
    thigh_world = above @ quaternion_to_matrix(out[:, thigh])
    carry_world = thigh_world @ t(turns[:, thigh], -1, -2) @ carry
    shin_world = carry_world @ quaternion_to_matrix(out[:, shin])
    holder = parent_turn(skeleton, turns, foot)
    holder_world = shin_world @ t(turns[:, shin], -1, -2) @ holder
    out[:, foot] = matrix_to_quaternion(t(holder_world, -1, -2) @ turns[:, foot])
    return out
