"""A skeleton drawn as bones: one closed mesh part for a model that has joints but no mesh
(a BVH file, an animation-only glTF file), so that it renders like any model.

Each bone is a tapered solid (an octahedral bone, as Blender draws them) from a joint to
its child joint or to a bone tip (a BVH End Site): a point at the joint, a ring of
``SIDES`` corners a fifth of the way along, and a point at the far end. Its vertices
are its own (never shared with another bone): the point at the joint and the ring weigh 1
on the joint, the far point 1 on the child (it sits at the child's origin, so the bone
always reaches the child, even when the motion moves the child's translation). A joint
with no bone leaving it (a leaf without a tip) gets a small ball. Bones of zero length
(CMU files put joints at their parents) are left out. Each solid is closed and wound
outward, so back faces are culled.

The radius grows with the bone's length (a tenth of it) within bounds set by the
skeleton's size, so that a skeleton in centimetres and one in metres look the same, and
short bones stay visible. Bones are coloured by side, from the joint names: left blue,
right orange, the centre grey (:func:`side`).
"""

from __future__ import annotations

import re

import numpy as np

from .model import Material, MeshPart, Skeleton, Skin, nearest_joint_parents
from .srgb import linear_rgba

SIDES = 4
RING_AT = 0.2                  # the ring's place along the bone, from the joint
RADIUS_OF_LENGTH = 0.1         # a bone's radius, as a share of its length ...
RADIUS_MIN = 0.005             # ... within these shares of the skeleton's size
RADIUS_MAX = 0.025
BALL_OF_SIZE = 0.008           # a leaf's ball, as a share of the skeleton's size
ZERO_LENGTH = 1e-9             # bones shorter than this share of the size are not drawn

# sRGB; left and right as far apart as hue allows, both clear of the grey centre.
LEFT, RIGHT, CENTRE = (0.16, 0.42, 0.85), (0.93, 0.45, 0.12), (0.56, 0.56, 0.55)
BONES = Material(name="bones", base_color=(1.0, 1.0, 1.0, 1.0), metallic=0.0, roughness=0.6)

_LEFT = re.compile(r"(?i:left)|(^|[._\-\s])[lL]($|[._\-\s])|^[lL](?=[A-Z])|(?<=[a-z])L$")
_RIGHT = re.compile(r"(?i:right)|(^|[._\-\s])[rR]($|[._\-\s])|^[rR](?=[A-Z])|(?<=[a-z])R$")


def side(name: str) -> int:
    """1 for a left joint, -1 for a right one, 0 for the centre, from its name (after any
    ``namespace:`` prefix): ``Left``/``left`` anywhere (LeftUpLeg, leftEye), an ``L`` or
    ``l`` standing apart (UpperLeg_L, upperarm.l, l_hand) or starting a camel-case name
    (lShldr, LHipJoint), or ending one (HandL); the same with R for the right."""
    name = name.rsplit(":", 1)[-1]
    if _LEFT.search(name):
        return 1
    if _RIGHT.search(name):
        return -1
    return 0


def skeleton_bones(skeleton: Skeleton, skins: tuple[Skin, ...] = (), end_sites=(),
                   source: str = "") -> tuple[tuple[Skin, ...], MeshPart]:
    """The skins with one more, ``bones``, and the part it skins: bones between the joints
    of the skins (every node where there is no skin) in the rest pose, each joint joined
    to its nearest ancestor among them, and to its ``end_sites`` ((node, (3,) offset in
    the node's frame) pairs). The new skin's inverse bind matrices are the inverse rest
    transforms, so the existing posing moves the bones with the joints."""
    from .rig import rest_world

    world = rest_world(skeleton)
    if skins:
        joints = np.unique(np.concatenate([s.joints for s in skins]))
    else:
        joints = np.arange(len(skeleton))
    index = {int(n): i for i, n in enumerate(joints)}
    tips = [(index[int(n)], world[n, :3, :3] @ np.asarray(offset, dtype=np.float64)
             + world[n, :3, 3]) for n, offset in end_sites if int(n) in index]
    skin = Skin(joints=joints, inverse_bind=np.linalg.inv(world[joints]), name="bones")
    part = bones_part(world[joints, :3, 3], nearest_joint_parents(skeleton.parents, joints),
                      [skeleton.names[n] for n in joints], tips, skin=len(skins), source=source)
    return tuple(skins) + (skin,), part


def bones_part(positions: np.ndarray, parents: np.ndarray, names, tips=(), skin: int = 0,
               source: str = "") -> MeshPart:
    """The bones of a skeleton in its rest pose, as one rigidly skinned part.

    positions: (J, 3) the joints' rest positions in model space; parents: (J,) each
    joint's parent among them (-1 for a root); names: J names (for the sides); tips:
    (joint, (3,) position in model space) pairs, bones to a tip that is not a joint;
    skin: the part's skin, whose joints are these J in this order.
    """
    positions = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    parents = np.asarray(parents, dtype=np.int64)
    tip_joints = np.array([int(j) for j, _ in tips], dtype=np.int64)
    tip_points = np.array([p for _, p in tips], dtype=np.float64).reshape(-1, 3)
    size = skeleton_size(np.vstack([positions, tip_points]))
    children = np.flatnonzero(parents >= 0)
    heads = np.concatenate([parents[children], tip_joints])
    ends = np.concatenate([children, np.full(len(tip_joints), -1)])
    tails = np.vstack([positions[children], tip_points])
    sides = np.array([side(n) for n in names], dtype=np.int64)
    # A bone takes the side of its far joint (the hip bone from the centre to the left
    # leg is the left's), or of its own joint where the far end is the centre or a tip.
    far = np.where(ends >= 0, sides[np.maximum(ends, 0)], 0)
    bone_sides = np.where(far != 0, far, sides[heads])
    length = np.linalg.norm(tails - positions[heads], axis=1)
    keep = length > ZERO_LENGTH * size
    leaves = np.setdiff1d(np.arange(len(positions)), heads[keep])
    far_joints = np.where(ends >= 0, ends, heads)
    bone_v, bone_f, bone_j = _octahedral_bones(positions[heads[keep]], tails[keep], heads[keep],
                                               far_joints[keep], size)
    ball_v, ball_f, ball_j = _balls(positions[leaves], leaves, BALL_OF_SIZE * size)
    vertices = np.vstack([bone_v, ball_v])
    faces = np.vstack([bone_f, ball_f + len(bone_v)])
    colours = np.vstack([np.repeat(colours_of(bone_sides[keep]), SIDES + 2, axis=0),
                         np.repeat(colours_of(sides[leaves]), len(_ICOSAHEDRON[0]), axis=0)])
    joints = np.concatenate([bone_j, ball_j])
    return MeshPart(vertices=vertices, faces=faces, material=BONES, colors=colours, skin=skin,
                    joints=joints[:, None], weights=np.ones((len(joints), 1)), name="bones",
                    source=source, attributes=("POSITION", "COLOR_0", "JOINTS_0", "WEIGHTS_0"))


def skeleton_size(points: np.ndarray) -> float:
    """The diagonal of the points' bounding box, or 1 where they all coincide (a lone
    joint: any size draws it)."""
    if not len(points):
        return 1.0
    diagonal = float(np.linalg.norm(points.max(axis=0) - points.min(axis=0)))
    return diagonal if diagonal > 0 else 1.0


def colours_of(sides: np.ndarray) -> np.ndarray:
    """(B,) sides (1 left, -1 right, 0 centre) -> (B, 4) linear RGBA."""
    table = linear_rgba(np.array([CENTRE, LEFT, RIGHT]))
    return table[np.asarray(sides, dtype=np.int64) % 3]


def _octahedral_bones(heads: np.ndarray, tails: np.ndarray, head_joints: np.ndarray,
                      tail_joints: np.ndarray, size: float):
    """B bones from (B, 3) heads to (B, 3) tails -> (B·(SIDES + 2), 3) vertices, (B·2·SIDES,
    3) faces, and the joint of each vertex (the head's, the tail's for the far point)."""
    count = len(heads)
    axis = tails - heads
    length = np.linalg.norm(axis, axis=1)
    direction = axis / np.where(length > 0, length, 1.0)[:, None]
    u, v = _perpendiculars(direction)
    radius = np.clip(RADIUS_OF_LENGTH * length, RADIUS_MIN * size, RADIUS_MAX * size)
    angles = 2 * np.pi * np.arange(SIDES) / SIDES
    ring = (heads + RING_AT * axis)[:, None, :] + radius[:, None, None] * (
        np.cos(angles)[None, :, None] * u[:, None, :] + np.sin(angles)[None, :, None] * v[:, None, :])
    vertices = np.concatenate([heads[:, None], ring, tails[:, None]], axis=1).reshape(-1, 3)
    i = np.arange(SIDES)
    nxt = (i + 1) % SIDES
    # The ring turns counter-clockwise about the direction (u, v, direction is right-handed):
    # from the head, looking along the bone, triangles (head, next, this) face backwards.
    template = np.concatenate([np.stack([np.zeros(SIDES, int), 1 + nxt, 1 + i], axis=1),
                               np.stack([np.full(SIDES, SIDES + 1), 1 + i, 1 + nxt], axis=1)])
    faces = (template[None] + (SIDES + 2) * np.arange(count)[:, None, None]).reshape(-1, 3)
    joints = np.concatenate([np.repeat(head_joints[:, None], SIDES + 1, axis=1),
                             tail_joints[:, None]], axis=1).reshape(-1)
    return vertices, faces.astype(np.int64), joints.astype(np.int64)


def _perpendiculars(direction: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(B, 3) unit directions d -> unit u, v with (u, v, d) right-handed: u from the world
    axis least along d, so that it is never near parallel."""
    helper = np.eye(3)[np.argmin(np.abs(direction), axis=1)]
    u = np.cross(direction, helper)
    u /= np.linalg.norm(u, axis=1)[:, None]
    return u, np.cross(direction, u)


def _icosahedron() -> tuple[np.ndarray, np.ndarray]:
    """The unit icosahedron: (12, 3) vertices and (20, 3) outward counter-clockwise faces."""
    g = (1 + 5 ** 0.5) / 2
    v = np.array([[-1, g, 0], [1, g, 0], [-1, -g, 0], [1, -g, 0], [0, -1, g], [0, 1, g],
                  [0, -1, -g], [0, 1, -g], [g, 0, -1], [g, 0, 1], [-g, 0, -1], [-g, 0, 1]],
                 dtype=np.float64)
    f = np.array([[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9],
                  [5, 11, 4], [11, 10, 2], [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2],
                  [3, 2, 6], [3, 6, 8], [3, 8, 9], [4, 9, 5], [2, 4, 11], [6, 2, 10],
                  [8, 6, 7], [9, 8, 1]], dtype=np.int64)
    return v / np.linalg.norm(v, axis=1)[:, None], f


_ICOSAHEDRON = _icosahedron()


def _balls(centres: np.ndarray, joints: np.ndarray, radius: float):
    """An icosahedron of ``radius`` at each of (L, 3) centres, on its joint."""
    unit, template = _ICOSAHEDRON
    vertices = (centres[:, None, :] + radius * unit[None]).reshape(-1, 3)
    faces = (template[None] + len(unit) * np.arange(len(centres))[:, None, None]).reshape(-1, 3)
    return vertices, faces, np.repeat(np.asarray(joints, dtype=np.int64), len(unit))
