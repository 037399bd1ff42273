"""The elbows' and knees' bending axes at rest, which fix how each limb bone is twisted
when the model's rest is turned onto the source's.

A limb (upper arm, forearm, hand; thigh, shin, foot) bends in the plane of its two bones;
n = upper x lower is the axis it bends about. The model's axis is read from its rest
pose where the limb is bent there (by more than REST_BEND, the anatomical way), else the
anatomical one: an elbow bends the forearm forwards, about upper x forward; a knee the
shin backwards, about upper x backward. The source's is read from its motion: n(t)
expressed in each of the three joints' own frames, summed over the instants where the
limb bends by more than MOTION_BEND, and turned back into the rest pose (so a rest that
is not a pose at all, as Bandai Namco's, still gives each joint's axis); where the motion
never bends the limb, from the source's rest as for the model.
"""

from __future__ import annotations

import numpy as np

from ..rig import local_transforms, world_transforms
from .body import rotation_part, unit
from .matching import JointMatch

LIMBS = ((("upper_arm", "forearm", "hand"), 1.0), (("thigh", "shin", "foot"), -1.0))
REST_BEND = np.sin(np.radians(3.0))
MOTION_BEND = np.sin(np.radians(15.0))
MIN_INSTANTS = 3          # bent instants needed to read an axis from the motion
AGREEMENT = 0.5           # |sum of axes| / sum of their lengths: a consistent hinge


def limbs(match: JointMatch):
    """Yield (side, (upper, lower, end) pairs, sign of forward in the anatomical axis)
    for every limb whose three joints are matched."""
    for side in ("left", "right"):
        for bones, sign in LIMBS:
            pairs = [match.role_pair(f"{side}_{bone}") for bone in bones]
            if all(pairs):
                yield side, pairs, sign


def rest_axis(positions: np.ndarray, nodes, forward: np.ndarray, sign: float) -> np.ndarray:
    """(3,) a limb's bending axis at rest: its rest bend's, if bent the anatomical way by
    more than REST_BEND, else the anatomical axis."""
    upper = positions[nodes[1]] - positions[nodes[0]]
    lower = positions[nodes[2]] - positions[nodes[1]]
    anatomical = unit(np.cross(upper, sign * forward))
    bent = np.cross(upper, lower)
    if np.linalg.norm(bent) > REST_BEND * np.linalg.norm(upper) * np.linalg.norm(lower) \
            and np.dot(bent, anatomical) > 0:
        return unit(bent)
    return anatomical


def model_axes(positions: np.ndarray, match: JointMatch,
               frame: np.ndarray) -> dict[int, np.ndarray]:
    """{model node: (3,) its limb's bending axis at rest} for the joints of matched limbs;
    frame: (3, 3) the model's body frame (left, up, forward columns)."""
    axes = {}
    for _, pairs, sign in limbs(match):
        nodes = [p.target for p in pairs]
        axis = rest_axis(positions, nodes, frame[:, 2], sign)
        axes.update({node: axis for node in nodes})
    return axes


def source_axes(source, clip, times: np.ndarray, match: JointMatch, positions: np.ndarray,
                rest_rotations: np.ndarray, frame: np.ndarray) -> dict[int, np.ndarray]:
    """{source node: (3,) the bending axis of its limb, in the rest pose's world} for the
    joints of matched limbs, read from the clip at (T,) times (see the module docstring).
    positions: (N, 3) and rest_rotations: (N, 3, 3) the source's rest world; frame: its
    body frame."""
    world = world_transforms(source, local_transforms(source, clip.sample(source, times)))
    axes = {}
    for _, pairs, sign in limbs(match):
        nodes = [p.source for p in pairs]
        p = world[:, nodes][..., :3, 3]
        upper, lower = p[:, 1] - p[:, 0], p[:, 2] - p[:, 1]
        bend = np.cross(upper, lower)                                           # (T, 3)
        bent = np.linalg.norm(bend, axis=-1) > MOTION_BEND * np.linalg.norm(upper, axis=-1) \
            * np.linalg.norm(lower, axis=-1)
        fallback = rest_axis(positions, nodes, frame[:, 2], sign)
        for node in nodes:
            axes[node] = fallback
            if bent.sum() < MIN_INSTANTS:
                continue
            turn = rotation_part(world[bent, node, :3, :3])
            local = np.einsum("tji,tj->ti", turn, bend[bent])                 # R^T n
            total = local.sum(axis=0)
            if np.linalg.norm(total) > AGREEMENT * np.linalg.norm(local, axis=-1).sum():
                axes[node] = rest_rotations[node] @ unit(total)
    return axes
