"""Foot locking planned once per retargeted clip: each source foot's contacts found over
the whole clip (:mod:`.contacts`), sampled DETECT_RATE times a second, and where the
character's foot is held through each (the mean of its retargeted positions there);
:func:`.legs.lock_feet` applies it to any frames.

Only retargeted motion is locked: a clip bound by name plays the model's own rig, whose
feet already do what the source's do.
"""

from __future__ import annotations

import numpy as np

from .. import stopping
from ..rig import local_transforms, rest_world, world_transforms
from .body import rotation_part
from .clip import CHUNK, retarget_pose, source_world
from .contacts import contacts, planted
from .hinges import rest_axis
from .legs import FootLock, LockedLeg
from .matching import JointMatch, is_descendant
from .plan import Plan, body_frames, key_times, leg_length

DETECT_RATE = 60.0          # instants a second at which the source's feet are read
DETECT_PER_KEY = 8          # but at most so many between two of the source's keys


def detect_times(duration: float, keys: np.ndarray) -> np.ndarray:
    """(T,) the instants contacts are read at, for a clip of ``duration`` seconds and
    (K,) key times: DETECT_RATE a second from 0, and the end, but no more than
    DETECT_PER_KEY for each interval between keys (a take of 24 keys 100 s apart is read
    184 times, not 138,000: between keys the pose only interpolates)."""
    if duration <= 0:
        return np.zeros(1)
    count = min(int(np.ceil(duration * DETECT_RATE)), DETECT_PER_KEY * max(len(keys) - 1, 1))
    return np.linspace(0.0, duration, count + 1)


def chained(parents: np.ndarray, nodes: list[int]) -> bool:
    """Whether each of ``nodes`` (thigh, shin, foot) lies below the one before it."""
    return all(is_descendant(parents, nodes[k + 1], nodes[k]) for k in range(len(nodes) - 1))


def plan_foot_lock(plan: Plan, model, match: JointMatch) -> FootLock:
    """The FootLock of a retargeted clip (``plan``, its hips already on the ground) on
    Model ``model``: a leg for each side whose thigh, shin and foot are matched and
    chained in both rigs and whose source foot plants at least once."""
    skeleton = model.skeleton
    times = detect_times(float(plan.clip.duration), key_times(plan.clip))
    sides = []
    for side in ("left", "right"):
        pairs = [match.role_pair(f"{side}_{bone}") for bone in ("thigh", "shin", "foot")]
        if all(pairs) and chained(skeleton.parents, [p.target for p in pairs]) \
                and chained(plan.source.parents, [p.source for p in pairs]):
            sides.append((side, pairs))
    if not sides:
        return FootLock(())
    s_rest = rest_world(plan.source)[:, :3, 3]
    legs = np.mean([leg_length(s_rest, match, side, "source") for side, _ in sides])
    feet = [pairs[2].source for _, pairs in sides]
    ankles = np.concatenate([_checked(source_world(plan, times[k:k + CHUNK]))[:, feet]
                             [..., :3, 3] for k in range(0, len(times), CHUNK)])  # (T, L, 3)
    floor = float(ankles[..., 1].min())
    masks = np.stack([planted(ankles[:, k], times, legs, floor) for k in range(len(sides))],
                     axis=1)                                                  # (T, L)
    # The character's feet where either source foot is planted (all a contact needs).
    needed = masks.any(axis=1)
    held = np.zeros(ankles.shape)
    held[needed] = character_feet(plan, skeleton, times[needed], [p[2].target for _, p in sides])
    axes = knee_axes(model, plan, match, sides)
    out = [LockedLeg(side, *(p.target for p in pairs), axes[k],
                     contacts(masks[:, k], times, held[:, k]))
           for k, (side, pairs) in enumerate(sides) if masks[:, k].any()]
    return FootLock(tuple(out))


def _checked(world: np.ndarray) -> np.ndarray:
    """``world``, after honouring a stop asked for meanwhile: a long take's plan takes a
    while, mostly in numpy, where a signal is only recorded."""
    stopping.check()
    return world


def character_feet(plan: Plan, skeleton, times: np.ndarray, feet: list[int]) -> np.ndarray:
    """(T, L, 3) the model's ``feet`` as retargeting places them (unlocked) at (T,) times."""
    out = [np.zeros((0, len(feet), 3))]
    for k in range(0, len(times), CHUNK):
        stopping.check()
        pose = retarget_pose(plan, skeleton, times[k:k + CHUNK])
        world = world_transforms(skeleton, local_transforms(skeleton, pose))
        out.append(world[:, feet][..., :3, 3])
    return np.concatenate(out)


def knee_axes(model, plan: Plan, match: JointMatch, sides) -> list[np.ndarray]:
    """Each leg's knee bending axis at rest (as :mod:`.hinges` reads the model's: its rest
    bend, else the anatomical one), in its thigh's frame."""
    world = rest_world(model.skeleton)
    positions = world[:, :3, 3]
    forward = body_frames(match, positions, rest_world(plan.source)[:, :3, 3])[0][:, 2]
    out = []
    for _, pairs in sides:
        nodes = [p.target for p in pairs]
        axis = rest_axis(positions, nodes, forward, -1.0)
        out.append(rotation_part(world[nodes[0], :3, :3]).T @ axis)
    return out


def describe_feet(clip) -> list[str]:
    """What ``info --motion`` says of a clip's foot locking: one line."""
    feet = getattr(clip, "feet", None)
    if not hasattr(clip, "plan"):
        return ["feet: as the source's (the two files share the rig: nothing to lock)"]
    if feet is None:
        return ["feet: not locked (--no-foot-lock): they follow the retargeted legs"]
    if not feet.legs:
        return ["feet: locked where the source's are planted; they never are"]
    duration = float(clip.duration)
    parts = []
    for leg in feet.legs:
        c = leg.contacts
        held = float(np.sum(c.ends - c.starts))
        parts.append(f"{leg.side} {len(c)} contact{'s' * (len(c) != 1)} ({held:.3g} s of "
                     f"{duration:.3g} s)")
    return ["feet: locked where the source's are planted: " + ", ".join(parts)]
