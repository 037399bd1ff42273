"""Humanoid rigs and motions built in code for the retargeting tests: any naming, any
number of spine joints, a T- or an A-pose, any proportions, joints whose rest frames are
the world's (as a BVH's) or turned along their bones with a roll (as a glTF export's).

A character stands along +y, faces +z, its left at +x. Positions are in the rig's own
units (``scale`` metres).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from skinrender.animation import Channel, KeyframeClip
from skinrender.model import Model, Skeleton, Skin
from skinrender.quaternions import (axis_angle_to_quaternion, matrix_to_quaternion,
                                    quaternion_multiply)
from skinrender.rig import compose, rest_world

MIXAMO = {"hips": "mixamorig:Hips", "spine": "mixamorig:Spine{i}", "neck": "mixamorig:Neck",
          "head": "mixamorig:Head", "head_end": "mixamorig:HeadTop_End",
          "shoulder": "mixamorig:{Side}Shoulder", "upper_arm": "mixamorig:{Side}Arm",
          "forearm": "mixamorig:{Side}ForeArm", "hand": "mixamorig:{Side}Hand",
          "fingers": "mixamorig:{Side}HandMiddle1",
          "thigh": "mixamorig:{Side}UpLeg", "shin": "mixamorig:{Side}Leg",
          "foot": "mixamorig:{Side}Foot", "toe": "mixamorig:{Side}ToeBase"}
UNREAL = {"root": "root", "hips": "pelvis", "spine": "spine_0{n}", "neck": "neck_01",
          "head": "head", "shoulder": "clavicle_{s}", "upper_arm": "upperarm_{s}",
          "forearm": "lowerarm_{s}", "hand": "hand_{s}", "fingers": "middle_01_{s}",
          "thigh": "thigh_{s}",
          "shin": "calf_{s}", "foot": "foot_{s}", "toe": "ball_{s}"}
VRM = {"hips": "hips", "spine": ("spine", "chest", "upperChest"), "neck": "neck",
       "head": "head", "shoulder": "{side}Shoulder", "upper_arm": "{side}UpperArm",
       "forearm": "{side}LowerArm", "hand": "{side}Hand", "fingers": "{side}MiddleProximal",
       "thigh": "{side}UpperLeg", "shin": "{side}LowerLeg", "foot": "{side}Foot",
       "toe": "{side}Toes"}
CMU_MB = {"hips": "Hips", "spine": ("LowerBack", "Spine", "Spine1"), "neck": "Neck",
          "head": "Head", "shoulder": "{Side}Shoulder", "upper_arm": "{Side}Arm",
          "forearm": "{Side}ForeArm", "hand": "{Side}Hand", "fingers": "{Side}FingerBase",
          "thigh": "{Side}UpLeg", "shin": "{Side}Leg", "foot": "{Side}Foot",
          "toe": "{Side}ToeBase"}
CMU_MAX = {"hips": "Hips", "spine": ("lowerback", "Chest", "Chest2"), "neck": "lowerneck",
           "head": "Head", "shoulder": "{Side}Collar", "upper_arm": "{Side}Shoulder",
           "forearm": "{Side}Elbow", "hand": "{Side}Wrist", "fingers": "{s}hand",
           "thigh": "{Side}Hip", "shin": "{Side}Knee", "foot": "{Side}Ankle", "toe": "{Side}Toe"}
CMU_DAZ = {"hips": "hip", "spine": ("abdomen", "chest"), "neck": "neck", "head": "head",
           "shoulder": "{s}Collar", "upper_arm": "{s}Shldr", "forearm": "{s}ForeArm",
           "hand": "{s}Hand", "fingers": "{s}Mid1", "thigh": "{s}Thigh", "shin": "{s}Shin",
           "foot": "{s}Foot", "toe": "{s}Toe"}
BANDAI = {"root": "joint_Root", "hips": "Hips", "spine": ("Spine", "Chest"), "neck": "Neck",
          "head": "Head", "shoulder": "Shoulder_{S}", "upper_arm": "UpperArm_{S}",
          "forearm": "LowerArm_{S}", "hand": "Hand_{S}", "thigh": "UpperLeg_{S}",
          "shin": "LowerLeg_{S}", "foot": "Foot_{S}", "toe": "Toes_{S}"}
SMPL = {"hips": "pelvis", "spine": ("spine1", "spine2", "spine3"), "neck": "neck",
        "head": "head", "shoulder": "{side}_collar", "upper_arm": "{side}_shoulder",
        "forearm": "{side}_elbow", "hand": "{side}_wrist", "fingers": "{side}_hand",
        "thigh": "{side}_hip", "shin": "{side}_knee", "foot": "{side}_ankle",
        "toe": "{side}_foot"}
KAYKIT = {"root": "root", "hips": "hips", "spine": ("spine", "chest"), "head": "head",
          "upper_arm": "upperarm.{s}", "forearm": "lowerarm.{s}", "hand": "wrist.{s}",
          "fingers": "hand.{s}", "thigh": "upperleg.{s}", "shin": "lowerleg.{s}",
          "foot": "foot.{s}", "toe": "toes.{s}"}
RIGIFY = {"hips": "DEF-spine", "spine": ("DEF-spine.001", "DEF-spine.002", "DEF-spine.003"),
          "neck": "DEF-spine.004", "head": "DEF-spine.006", "shoulder": "DEF-shoulder.{S}",
          "upper_arm": "DEF-upper_arm.{S}", "forearm": "DEF-forearm.{S}",
          "hand": "DEF-hand.{S}", "thigh": "DEF-thigh.{S}", "shin": "DEF-shin.{S}",
          "foot": "DEF-foot.{S}", "toe": "DEF-toe.{S}"}
NAMINGS = {"mixamo": MIXAMO, "unreal": UNREAL, "vrm": VRM, "cmu_mb": CMU_MB,
           "cmu_max": CMU_MAX, "cmu_daz": CMU_DAZ, "bandai": BANDAI, "smpl": SMPL,
           "kaykit": KAYKIT, "rigify": RIGIFY}


def joint_name(names: dict, role: str, side: str = "", index: int = 0) -> str:
    """A joint's name in a naming table: {Side} Left/Right, {side} left/right, {s} l/r,
    {S} L/R; a spine's {i} is '' for the first joint, then 1, 2, ...; {n} counts from 1
    (a tuple of names gives the spine joints' names instead)."""
    template = names[role]
    if isinstance(template, tuple):
        template = template[index]
    return template.format(Side=side.capitalize(), side=side, s=side[:1], S=side[:1].upper(),
                           i=str(index) if index else "", n=index + 1)


@dataclass(frozen=True)
class Rig:
    """A built rig: the Model (a skin over every joint, no mesh) and role -> node."""

    model: Model
    roles: dict


def humanoid(names: dict, spine: int | None = None, arms: str = "T", scale: float = 1.0,
             legs: float = 0.85, torso: float = 0.55, arm: float = 0.55, frames: str = "world",
             seed: int = 0, name: str = "rig") -> Rig:
    """A standing humanoid. spine: joints between the hips and the neck; arms: "T"
    (horizontal) or "A" (40 degrees down); legs, torso, arm: lengths (hip to ankle, hips
    to neck, shoulder to wrist) before ``scale``; frames: "world" (every rest rotation
    the identity, a BVH's) or "bones" (each joint's y axis along its bone, rolled at
    random: a glTF export's). Knees and elbows are bent by 4 degrees the anatomical way."""
    rng = np.random.default_rng(seed)
    if spine is None:
        spine = len(names["spine"]) if isinstance(names["spine"], tuple) else 3
    spec: list[tuple[str, str | None, np.ndarray, str]] = []     # name, parent, position, role

    def add(role, position, parent, side="", index=0):
        joint = joint_name(names, role, side, index)
        spec.append((joint, parent, np.asarray(position, dtype=float) * scale,
                     f"{side}_{role}" if side else (role if role != "spine" else f"spine{index}")))
        return joint

    hips_y = legs + 0.08
    top = None
    if "root" in names:
        top = add("root", (0, 0, 0), None)
    hips = add("hips", (0, hips_y, 0), top)
    parent = hips
    for i in range(spine):
        parent = add("spine", (0, hips_y + 0.06 + torso * i / spine, -0.01 * i), parent, index=i)
    chest = parent
    neck = add("neck", (0, hips_y + torso + 0.04, 0.01), chest) if "neck" in names else chest
    head = add("head", (0, hips_y + torso + 0.14, 0.02), neck)
    if "head_end" in names:
        add("head_end", (0, hips_y + torso + 0.34, 0.02), head)
    bend = np.radians(4.0)
    for side, x in (("left", 1.0), ("right", -1.0)):
        shoulder_y = hips_y + torso - 0.02
        clavicle = add("shoulder", (0.04 * x, shoulder_y, 0.02), chest, side) \
            if "shoulder" in names else chest
        if arms == "T":
            out = np.array([x, 0.0, 0.0])
        else:
            out = np.array([x * np.cos(np.radians(40)), -np.sin(np.radians(40)), 0.0])
        start = np.array([0.17 * x, shoulder_y, 0.0])
        upper = add("upper_arm", start, clavicle, side)
        # The elbow slightly behind the straight line, so the forearm bends forwards.
        elbow = start + out * arm * 0.5 + np.array([0, 0, -np.sin(bend) * arm * 0.25])
        fore = add("forearm", elbow, upper, side)
        wrist = add("hand", start + out * arm, fore, side)
        if "fingers" in names:
            add("fingers", start + out * (arm + 0.08), wrist, side)
        thigh = add("thigh", (0.1 * x, hips_y - 0.05, 0.0), hips, side)
        knee = np.array([0.1 * x, hips_y - 0.05 - legs / 2, np.sin(bend) * legs / 4])
        shin = add("shin", knee, thigh, side)
        foot = add("foot", (0.1 * x, hips_y - 0.05 - legs, 0.0), shin, side)
        add("toe", (0.1 * x, 0.02, 0.13), foot, side)
        del shin
    return build(spec, frames, rng, name)


def build(spec, frames: str, rng, name: str) -> Rig:
    """The Skeleton of (name, parent, world position, role) rows."""
    names = [row[0] for row in spec]
    index = {n: i for i, n in enumerate(names)}
    parents = np.array([-1 if row[1] is None else index[row[1]] for row in spec], dtype=np.int64)
    positions = np.array([row[2] for row in spec])
    world = np.tile(np.eye(3), (len(spec), 1, 1))
    if frames == "bones":
        for j in range(len(spec)):
            children = np.flatnonzero(parents == j)
            along = (positions[children].mean(axis=0) - positions[j]) if len(children) \
                else positions[j] - positions[parents[j]]
            world[j] = frame_along(along, rng.uniform(0, 2 * np.pi))
    local_rotations = np.array([world[j] if parents[j] < 0 else world[parents[j]].T @ world[j]
                                for j in range(len(spec))])
    offsets = np.array([positions[j] if parents[j] < 0
                        else world[parents[j]].T @ (positions[j] - positions[parents[j]])
                        for j in range(len(spec))])
    quaternions = matrix_to_quaternion(local_rotations)
    ones = np.ones((len(spec), 3))
    skeleton = Skeleton(tuple(names), parents, offsets, quaternions, ones,
                        compose(offsets, quaternions, ones))
    joints = np.arange(len(spec))
    skin = Skin(joints, np.linalg.inv(rest_world(skeleton)))
    model = Model(skeleton, (skin,), (), name=name, source=name, kind="built")
    return Rig(model, {row[3]: index[row[0]] for row in spec})


def frame_along(direction: np.ndarray, roll: float) -> np.ndarray:
    """(3, 3) a rotation whose y axis is ``direction``, rolled by ``roll`` about it."""
    y = direction / np.linalg.norm(direction)
    helper = np.array([1.0, 0, 0]) if abs(y[0]) < 0.9 else np.array([0, 0, 1.0])
    x = np.cross(y, helper)
    x /= np.linalg.norm(x)
    z = np.cross(x, y)
    c, s = np.cos(roll), np.sin(roll)
    return np.stack([c * x - s * z, y, s * x + c * z], axis=-1)


def rotation(axis, degrees) -> np.ndarray:
    """(F, 4) quaternions about a fixed axis by (F,) angles in degrees."""
    degrees = np.asarray(degrees, dtype=float)
    return axis_angle_to_quaternion(np.broadcast_to(np.asarray(axis, float), degrees.shape + (3,)),
                                    np.radians(degrees))


def dance(rig: Rig, seconds: float = 2.0, fps: float = 30.0, walk: float = 0.6) -> KeyframeClip:
    """A motion for a rig whose rest rotations are the identity (frames="world"), T-pose:
    the hips walk forwards (+z) at ``walk`` legs a second, bob and turn; the spine bends
    and twists; arms swing down and forwards, elbows and knees flex the anatomical way
    (elbows about the upper arm's -y on the left, knees about +x), wrists, ankles, head
    move a little. The first key is the rest pose. Returns a LINEAR KeyframeClip."""
    times = np.arange(int(round(seconds * fps)) + 1) / fps
    phase = 2 * np.pi * times / seconds
    ramp = np.minimum(times / 0.3, 1.0)                 # from the rest pose at time 0
    channels = []
    roles = rig.roles

    def turn(role, *parts):
        q = np.tile([1.0, 0, 0, 0], (len(times), 1))
        for axis, degrees in parts:
            q = quaternion_multiply(q, rotation(axis, ramp * degrees))
        channels.append(Channel(roles[role], "rotation", times, q))

    rest = rig.model.skeleton.translations
    hips = roles["hips"]
    legs = np.linalg.norm(rest[roles["left_shin"]]) + np.linalg.norm(rest[roles["left_foot"]])
    path = rest[hips] + np.stack([0.1 * legs * np.sin(phase),
                                  0.05 * legs * np.sin(2 * phase) * ramp,
                                  walk * legs * times], axis=-1)
    channels.append(Channel(hips, "translation", times, path))
    turn("hips", ([0, 1, 0], 25 * np.sin(phase)), ([1, 0, 0], 8 * np.sin(2 * phase)))
    for role in [r for r in roles if r.startswith("spine")]:
        turn(role, ([1, 0, 0], 12 * np.sin(phase + 0.5)), ([0, 0, 1], 6 * np.cos(phase)),
             ([0, 1, 0], 10 * np.sin(phase)))
    if "neck" in roles:
        turn("neck", ([1, 0, 0], 10 * np.sin(phase)))
    turn("head", ([0, 1, 0], 20 * np.sin(phase)), ([1, 0, 0], -8 * np.cos(phase)))
    for side, x in (("left", 1.0), ("right", -1.0)):
        if f"{side}_shoulder" in roles:
            turn(f"{side}_shoulder", ([0, 0, 1], x * 10 * np.sin(phase)))
        turn(f"{side}_upper_arm", ([0, 0, 1], -x * (50 + 25 * np.sin(phase))),
             ([0, 1, 0], -x * 30 * np.cos(phase)), ([1, 0, 0], 20 * np.sin(2 * phase)))
        turn(f"{side}_forearm", ([0, -x, 0], 60 + 40 * np.sin(phase + x)))
        turn(f"{side}_hand", ([1, 0, 0], 30 * np.sin(2 * phase)), ([0, 0, 1], 15 * np.cos(phase)))
        if f"{side}_fingers" in roles:
            turn(f"{side}_fingers", ([0, 0, 1], x * 20 * np.sin(phase)))
        turn(f"{side}_thigh", ([1, 0, 0], -35 * np.sin(phase + (x > 0) * np.pi)),
             ([0, 0, 1], x * 8 * np.sin(phase)))
        turn(f"{side}_shin", ([1, 0, 0], 35 + 30 * np.sin(phase + x)))
        turn(f"{side}_foot", ([1, 0, 0], 15 * np.sin(phase)), ([0, 1, 0], 10 * np.cos(phase)))
        turn(f"{side}_toe", ([1, 0, 0], 20 * np.sin(2 * phase)))
    return KeyframeClip("dance", tuple(channels))


def with_clip(rig: Rig, clip) -> Model:
    import dataclasses

    return dataclasses.replace(rig.model, clips=(clip,))


def turned_rest(rig: Rig, clip: KeyframeClip, torso_turn: np.ndarray, seed: int = 1):
    """The same motion on a rig whose zero rotations are no pose at all (as Bandai Namco's
    BVH): each joint's rest frame turned by a constant C_j: one C for the joints without a
    bending axis (hips, spine, neck, head, clavicles, and the leaves: fingers, toes), a
    random one for each joint of the arms and legs. Offsets become C_p^T times the world
    offset; each key's world rotation W_j becomes W_j C_j. Returns (Model with the clip,
    the clip)."""
    from skinrender.rig import local_transforms, world_transforms

    rng = np.random.default_rng(seed)
    skeleton = rig.model.skeleton
    n = len(skeleton)
    torso = {v for k, v in rig.roles.items() if k in ("hips", "neck", "head")
             or k.startswith("spine") or k.endswith(("_shoulder", "_toe", "_fingers"))}
    turns = np.array([torso_turn if j in torso else random_rotation(rng) for j in range(n)])
    positions = rest_world(skeleton)[:, :3, 3]
    offsets = np.array([positions[j] if p < 0 else turns[p].T @ (positions[j] - positions[p])
                        for j, p in enumerate(skeleton.parents)])
    identity = np.tile([1.0, 0, 0, 0], (n, 1))
    ones = np.ones((n, 3))
    turned = Skeleton(skeleton.names, skeleton.parents, offsets, identity, ones,
                      compose(offsets, identity, ones))
    times = clip.channels[0].times
    world = world_transforms(skeleton, local_transforms(skeleton, clip.sample(skeleton, times)))
    rotations = world[..., :3, :3] @ turns                                      # W_j C_j
    local = np.array(rotations)
    for j, p in enumerate(skeleton.parents):
        if p >= 0:
            local[:, j] = np.swapaxes(rotations[:, p], -1, -2) @ rotations[:, j]
    quaternions = matrix_to_quaternion(local)
    channels = [Channel(j, "rotation", times, quaternions[:, j]) for j in range(n)]
    hips = rig.roles["hips"]
    channels.append(Channel(hips, "translation", times, world[:, hips, :3, 3]))
    model = Model(turned, (Skin(np.arange(n), np.linalg.inv(rest_world(turned))),), (),
                  name="turned", source="turned", kind="built")
    moved = KeyframeClip("dance", tuple(channels))
    import dataclasses

    return dataclasses.replace(model, clips=(moved,)), moved


def random_rotation(rng) -> np.ndarray:
    q = rng.normal(size=4)
    from skinrender.quaternions import quaternion_to_matrix

    return quaternion_to_matrix(q / np.linalg.norm(q))


def resized_legs(model: Model, nodes, factor: float) -> Model:
    """A shorter or taller person: ``model`` with the rest offsets of ``nodes`` (the
    shins and feet: knee and ankle from the joint above) times ``factor``. Only the
    skeleton changes (a test of joints, not of the skinned mesh)."""
    import dataclasses

    skeleton = model.skeleton
    nodes = np.asarray(list(nodes), dtype=np.int64)
    translations = skeleton.translations.copy()
    translations[nodes] *= factor
    rest = skeleton.rest_local.copy()
    rest[nodes] = compose(translations[nodes], skeleton.rotations[nodes], skeleton.scales[nodes])
    return dataclasses.replace(model, skeleton=dataclasses.replace(
        skeleton, translations=translations, rest_local=rest))
