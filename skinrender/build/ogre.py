"""The bundled ogre: implicit primitives, a 30-joint rig, automatic weights, a walk.

The ogre stands on y = 0 facing +z with y up, about 2 units tall; its left side is +x.
Side joints and primitives are given once, for the left, and mirrored across x = 0 for
the right; pose 3 is pose 2 mirrored through that symmetry.
"""

from __future__ import annotations

import numpy as np

from ..quaternions import axis_angle_to_quaternion
from .autoweights import part_weights
from .implicit import (Capsule, Carve, Ellipsoid, blend, largest_component, polygonize,
                       taubin_smooth)
from .model_folder import write_model_folder

SPACING = 0.019         # marching cubes cell size: about 29k vertices
SMOOTHING = 20          # Taubin iterations: no voxel staircase
POSITION_DECIMALS = 6   # written vertices are rounded, so a build is the same everywhere
POSE_DECIMALS = 12

# --- the skeleton ---------------------------------------------------------------------
# name, parent, position (rest, world), tail (the far end of the bone it drives).
# SIDE_JOINTS are given for the left (+x) without suffix and become name_l and name_r.

CENTRE_JOINTS = [
    ("root", None, (0.0, 0.92, -0.02), (0.0, 0.92, -0.02)),
    ("pelvis", "root", (0.0, 0.88, -0.02), (0.0, 0.74, -0.02)),
    ("spine1", "pelvis", (0.0, 1.02, -0.05), (0.0, 1.26, -0.08)),
    ("belly", "spine1", (0.0, 0.99, 0.12), (0.0, 0.96, 0.36)),
    ("spine2", "spine1", (0.0, 1.26, -0.08), (0.0, 1.46, -0.04)),
    ("neck", "spine2", (0.0, 1.46, 0.02), (0.0, 1.6, 0.16)),
    ("head", "neck", (0.0, 1.6, 0.16), (0.0, 1.86, 0.22)),
    ("jaw", "head", (0.0, 1.6, 0.2), (0.0, 1.5, 0.48)),
]
SIDE_JOINTS = [  # given for the left side (+x)
    ("ear", "head", (0.2, 1.72, 0.16), (0.4, 1.83, 0.1)),
    ("clavicle", "spine2", (0.1, 1.42, -0.06), (0.54, 1.38, -0.04)),
    ("shoulder", "clavicle", (0.54, 1.38, -0.04), (0.64, 1.02, -0.02)),
    ("elbow", "shoulder", (0.64, 1.02, -0.02), (0.68, 0.68, 0.04)),
    ("wrist", "elbow", (0.68, 0.68, 0.04), (0.69, 0.6, 0.05)),
    ("fingers", "wrist", (0.7, 0.54, 0.05), (0.7, 0.36, 0.05)),
    ("thumb", "wrist", (0.65, 0.62, 0.16), (0.61, 0.5, 0.25)),
    # The hip pivots low and forward in the thigh's top, near the groin crease, so that a
    # forward swing does not push the front of the thigh up into the belly (faces flip).
    ("hip", "pelvis", (0.2, 0.74, 0.06), (0.25, 0.45, 0.04)),
    ("knee", "hip", (0.25, 0.45, 0.04), (0.27, 0.15, -0.02)),
    ("ankle", "knee", (0.27, 0.15, -0.02), (0.27, 0.07, 0.2)),
    ("toes", "ankle", (0.27, 0.07, 0.2), (0.27, 0.06, 0.32)),
]

# --- the body -------------------------------------------------------------------------
# The primitives that the colours (ogre_colors.py) pick out by name; side ones for the left.
MUZZLE = Ellipsoid((0.0, 1.63, 0.29), (0.24, 0.11, 0.17))
JAW = Ellipsoid((0.0, 1.53, 0.31), (0.25, 0.1, 0.21))
CHIN = Ellipsoid((0.0, 1.48, 0.4), (0.15, 0.07, 0.1))
BROW = Capsule((0.0, 1.79, 0.41), (0.19, 1.795, 0.33), 0.056, 0.04)
EYEBALL = Ellipsoid((0.105, 1.708, 0.368), (0.046, 0.046, 0.046))
TUSK = Capsule((0.14, 1.55, 0.48), (0.21, 1.72, 0.53), 0.048, 0.012)
# The three fingers, each from the palm to the knuckle and from the knuckle to its tip.
FINGERS = [(Capsule(a, b, ra, rb), k) for a, b, ra, rb, k in (
    ((0.72, 0.52, -0.055), (0.72, 0.41, -0.08), 0.05, 0.046, 0.02),
    ((0.72, 0.41, -0.08), (0.67, 0.335, -0.09), 0.046, 0.04, 0.015),
    ((0.72, 0.52, 0.045), (0.72, 0.41, 0.045), 0.052, 0.048, 0.02),
    ((0.72, 0.41, 0.045), (0.67, 0.335, 0.045), 0.048, 0.042, 0.015),
    ((0.72, 0.52, 0.145), (0.72, 0.41, 0.17), 0.05, 0.046, 0.02),
    ((0.72, 0.41, 0.17), (0.67, 0.335, 0.18), 0.046, 0.04, 0.015))]
FINGERTIPS = [shape for shape, _k in FINGERS[1::2]]
THUMB_TIP = Capsule((0.62, 0.53, 0.23), (0.6, 0.47, 0.215), 0.044, 0.036)

# part, primitive, blend radius. Side primitives are given for the left side. A Carve cuts
# its shape out of the rows before it. Neighbouring shapes either overlap or keep over a
# cell and a half apart (tusk and lip, finger and finger): a gap near the cell size closes
# at some grid offsets and not others, and leaves a handle in the surface.

CENTRE_SHAPES = [
    ("hips", Ellipsoid((0.0, 0.84, -0.04), (0.36, 0.2, 0.28)), 0.0),
    ("belly", Ellipsoid((0.0, 1.0, 0.1), (0.42, 0.4, 0.38)), 0.08),
    ("chest", Ellipsoid((0.0, 1.28, -0.04), (0.44, 0.26, 0.32)), 0.08),
    ("chest", Ellipsoid((0.0, 1.43, -0.1), (0.5, 0.16, 0.24)), 0.08),
    ("chest", Ellipsoid((0.0, 1.4, -0.2), (0.38, 0.22, 0.2)), 0.08),
    ("neck", Capsule((0.0, 1.4, -0.02), (0.0, 1.6, 0.16), 0.18, 0.16), 0.06),
    ("head", Ellipsoid((0.0, 1.76, 0.16), (0.24, 0.21, 0.23)), 0.05),       # skull
    ("head", MUZZLE, 0.05),
    ("head", Capsule((0.0, 1.76, 0.41), (0.0, 1.68, 0.47), 0.035, 0.05), 0.04),  # nose
    ("head", Ellipsoid((0.0, 1.65, 0.45), (0.105, 0.045, 0.05)), 0.03),    # its wings
    ("jaw", JAW, 0.015),
    ("jaw", CHIN, 0.03),
]
SIDE_SHAPES = [
    ("head", BROW, 0.04),
    ("head", Carve(Ellipsoid((0.105, 1.715, 0.43), (0.075, 0.06, 0.07))), 0.02),  # socket
    ("head", EYEBALL, 0.01),
    ("jaw", TUSK, 0.02),
    ("ear", Capsule((0.22, 1.72, 0.16), (0.4, 1.83, 0.1), 0.055, 0.014), 0.03),
    ("arm", Ellipsoid((0.54, 1.38, -0.04), (0.16, 0.16, 0.16)), 0.06),
    ("arm", Capsule((0.54, 1.38, -0.04), (0.64, 1.02, -0.02), 0.13, 0.11), 0.05),
    ("arm", Capsule((0.64, 1.02, -0.02), (0.68, 0.68, 0.04), 0.12, 0.095), 0.05),
    ("arm", Ellipsoid((0.655, 0.92, -0.01), (0.14, 0.17, 0.14)), 0.06),
    ("hand", Ellipsoid((0.7, 0.6, 0.05), (0.095, 0.13, 0.15)), 0.04),          # palm
    # Three thick fingers, joined in the palm, fanning apart below it and curling in (-x).
    *[("hand", shape, k) for shape, k in FINGERS],
    ("hand", Capsule((0.66, 0.63, 0.15), (0.62, 0.53, 0.23), 0.05, 0.044), 0.02),  # thumb
    ("hand", THUMB_TIP, 0.015),
    ("leg", Capsule((0.2, 0.78, 0.0), (0.25, 0.45, 0.04), 0.17, 0.14), 0.06),
    ("leg", Capsule((0.25, 0.45, 0.04), (0.27, 0.15, -0.02), 0.14, 0.11), 0.05),
    ("leg", Ellipsoid((0.25, 0.34, -0.03), (0.12, 0.12, 0.12)), 0.05),
    ("foot", Ellipsoid((0.27, 0.08, 0.08), (0.14, 0.08, 0.22)), 0.05),
]

# The joints each part may use ({s}: the part's own side).
PART_JOINTS = {
    "hips": ["pelvis", "spine1", "hip_l", "hip_r"],
    "belly": ["belly", "spine1", "pelvis", "spine2"],
    "chest": ["spine2", "spine1", "neck"],
    "neck": ["neck", "spine2", "head"],
    "head": ["head", "neck"],
    "jaw": ["jaw", "head"],
    "ear": ["ear_{s}", "head"],
    "arm": ["spine2", "clavicle_{s}", "shoulder_{s}", "elbow_{s}", "wrist_{s}"],
    "hand": ["elbow_{s}", "wrist_{s}", "fingers_{s}", "thumb_{s}"],
    "leg": ["pelvis", "hip_{s}", "knee_{s}", "ankle_{s}"],
    "foot": ["ankle_{s}", "toes_{s}"],
}

# Pose 2, mid-stride: left leg forward, right leg back with its knee bent, arms against
# the legs, jaw open, torso twisted. Degrees about the joint's (world-aligned) axes.
# About x: negative swings a limb forward (+z), positive bends a knee back or a jaw open.
STRIDE = {
    "pelvis": ((0, 1, 0), -5.0),
    "spine1": ((0, 1, 0), 5.0),
    "spine2": ((0, 1, 0), 7.0),
    "head": ((0, 1, 0), -5.0),
    "jaw": ((1, 0, 0), 20.0),
    "hip_l": ((1, 0, 0), -26.0),
    "knee_l": ((1, 0, 0), 10.0),
    "ankle_l": ((1, 0, 0), 8.0),
    "hip_r": ((1, 0, 0), 18.0),
    "knee_r": ((1, 0, 0), 45.0),
    "ankle_r": ((1, 0, 0), -15.0),
    "toes_r": ((1, 0, 0), -20.0),
    "shoulder_l": ((1, 0, 0), 18.0),
    "elbow_l": ((1, 0, 0), -10.0),
    "shoulder_r": ((1, 0, 0), -28.0),
    "elbow_r": ((1, 0, 0), -30.0),
    "fingers_l": ((1, 0, 0), -10.0),
    "fingers_r": ((1, 0, 0), -20.0),
}


def mirror_x(point) -> tuple:
    x, y, z = point
    return (-x, y, z)


def mirror_shape(shape):
    """The primitive mirrored across x = 0."""
    if isinstance(shape, Carve):
        return Carve(mirror_shape(shape.shape))
    if isinstance(shape, Capsule):
        return Capsule(mirror_x(shape.a), mirror_x(shape.b), shape.ra, shape.rb)
    return Ellipsoid(mirror_x(shape.centre), shape.radii)


def side_name(name: str, side: str) -> str:
    """'hip', 'l' -> 'hip_l'."""
    return f"{name}_{side}"


def skeleton() -> tuple[list[str], np.ndarray, np.ndarray, np.ndarray]:
    """Joint names, (J,) parents, (J, 3) rest positions and (J, 3) bone tails.

    Parents come before children: the centre joints, then each side's chains (_l, _r).
    """
    rows = [(n, p, pos, tail) for n, p, pos, tail in CENTRE_JOINTS]
    centre = {n for n, *_ in CENTRE_JOINTS}
    for side, flip in (("l", lambda q: q), ("r", mirror_x)):
        for name, parent, pos, tail in SIDE_JOINTS:
            parent = parent if parent in centre else side_name(parent, side)
            rows.append((side_name(name, side), parent, flip(pos), flip(tail)))
    names = [r[0] for r in rows]
    parents = np.array([-1 if r[1] is None else names.index(r[1]) for r in rows])
    positions = np.array([r[2] for r in rows], dtype=np.float64)
    tails = np.array([r[3] for r in rows], dtype=np.float64)
    return names, parents, positions, tails


def relative_offsets(parents: np.ndarray, positions: np.ndarray) -> np.ndarray:
    """(J, 3) offsets from each joint's parent (absolute for a root)."""
    return np.where((parents < 0)[:, None], positions, positions - positions[parents])


def shapes() -> list[tuple]:
    """(part, primitive, blend radius) rows; side parts are suffixed, e.g. 'arm_l'."""
    rows = [(part, shape, k) for part, shape, k in CENTRE_SHAPES]
    for part, shape, k in SIDE_SHAPES:
        rows.append((side_name(part, "l"), shape, k))
        rows.append((side_name(part, "r"), mirror_shape(shape), k))
    return rows


def part_joint_mask(parts: list[str], names: list[str]) -> np.ndarray:
    """(P, J) bool: which joints each part (by name, e.g. 'arm_l') may use."""
    mask = np.zeros((len(parts), len(names)), dtype=bool)
    for p, part in enumerate(parts):
        base, _, side = part.partition("_")
        for joint in PART_JOINTS[base]:
            mask[p, names.index(joint.format(s=side))] = True
    return mask


def body_field(points: np.ndarray, rows) -> tuple[np.ndarray, np.ndarray]:
    """(N, 3) -> (N,) the body's signed distance and (N,) index of the nearest primitive.

    A carved primitive (a socket) is never the nearest: its rim belongs to what it cuts.
    """
    fields = np.stack([shape.distance(points) for _part, shape, _k in rows])
    blends = np.array([k for _part, _shape, k in rows])
    carves = np.array([isinstance(shape, Carve) for _part, shape, _k in rows])
    nearest = np.argmin(np.where(carves[:, None], np.inf, fields), axis=0)
    return blend(fields, blends, carves), nearest


def ogre_mesh(rows) -> tuple[np.ndarray, np.ndarray]:
    """(V, 3) smoothed, rounded vertices and (F, 3) outward faces of one closed surface."""
    lower = np.array([-0.9, -0.05, -0.5])
    upper = np.array([0.9, 2.0, 0.6])
    vertices, faces = polygonize(lambda p: body_field(p, rows)[0], lower, upper, SPACING)
    vertices, faces = largest_component(vertices, faces)
    vertices = taubin_smooth(vertices, faces, SMOOTHING)
    return np.round(vertices, POSITION_DECIMALS), faces


def ogre_weights(vertices, faces, rows, names, positions, tails) -> np.ndarray:
    """(V, J) weights: each vertex drawn to the joints of the part it lies on."""
    parts = sorted({part for part, _shape, _k in rows})
    part_index = np.array([parts.index(part) for part, _shape, _k in rows])
    vertex_part = part_index[body_field(vertices, rows)[1]]
    allowed = part_joint_mask(parts, names)[vertex_part] & own_side(vertices, names)
    return part_weights(vertices, faces, positions, tails, allowed)


def own_side(vertices: np.ndarray, names: list[str]) -> np.ndarray:
    """(V, J) bool: a left joint may drive only vertices with x >= 0, a right one x <= 0.

    Centre parts (the hips, say) may use both sides' joints, each on its own half.
    """
    left = np.array([n.endswith("_l") for n in names])
    right = np.array([n.endswith("_r") for n in names])
    x = vertices[:, :1]
    return ~((left & (x < 0)) | (right & (x > 0)))


def mirror_partner(names: list[str]) -> np.ndarray:
    """(J,) index of each joint's mirror twin (itself for centre joints)."""
    swap = {"_l": "_r", "_r": "_l"}
    return np.array([names.index(n[:-2] + swap[n[-2:]]) if n[-2:] in swap else j
                     for j, n in enumerate(names)])


def mirror_pose(rotations: np.ndarray, names: list[str]) -> np.ndarray:
    """(J, 4) -> (J, 4) the pose reflected across x = 0: twins swapped, (w, x, -y, -z)."""
    return rotations[mirror_partner(names)] * np.array([1.0, 1.0, -1.0, -1.0])


def stride_pose(names: list[str]) -> np.ndarray:
    """(J, 4) pose 2 from the STRIDE table (identity elsewhere), rounded."""
    pose = np.tile([1.0, 0.0, 0.0, 0.0], (len(names), 1))
    for joint, (axis, degrees) in STRIDE.items():
        pose[names.index(joint)] = axis_angle_to_quaternion(np.array(axis, float),
                                                            np.radians(degrees))
    return np.round(pose, POSE_DECIMALS)


def ogre_poses(names: list[str]) -> np.ndarray:
    """(3, J, 4): rest, mid-stride, and the mid-stride mirrored."""
    rest = np.tile([1.0, 0.0, 0.0, 0.0], (len(names), 1))
    stride = stride_pose(names)
    return np.stack([rest, stride, mirror_pose(stride, names)])


def colors(vertices: np.ndarray, faces: np.ndarray, rows) -> np.ndarray:
    """(V, 3) sRGB vertex colours from the primitive each vertex lies on."""
    from .ogre_colors import ogre_colors

    named = dict(mirror=mirror_shape, muzzle=MUZZLE, jaw=JAW, chin=CHIN, brow=BROW,
                 eyeball=EYEBALL, tusk=TUSK, fingertips=FINGERTIPS, thumb_tip=THUMB_TIP)
    return ogre_colors(vertices, faces, rows, body_field(vertices, rows)[1], named)


def build_ogre(folder) -> None:
    rows = shapes()
    names, parents, positions, tails = skeleton()
    vertices, faces = ogre_mesh(rows)
    write_model_folder(folder, vertices=vertices, faces=faces, parents=parents,
                       offsets=relative_offsets(parents, positions),
                       weights=ogre_weights(vertices, faces, rows, names, positions, tails),
                       poses=ogre_poses(names), joint_names=names,
                       header="skinrender ogre, written by skinrender.build.ogre",
                       colors=colors(vertices, faces, rows))
