"""An AMASS motion as a clip: on a SMPL-family body exactly as human_body_prior's
BodyModel poses it (every joint's axis-angle as given, the hands' full poses with no hand
mean, the root's rotation and ``trans`` as given, the body shaped by the file's betas
and chosen by its gender); on any other model, retargeted like any other motion, from a
skeleton of SMPL's joint names (:func:`amass_model`).

A frame's rotations become quaternion keys at k / mocap_framerate seconds, the root's
translation key J_0 + trans(k); LINEAR keys (slerp) between frames.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..animation import Channel, KeyframeClip
from ..errors import SkinrenderError
from ..formats.amass import AmassMotion
from ..model import Model, Skeleton
from ..rig import compose
from .body import JOINT_NAMES

# A skeleton of SMPL's joints for retargeting onto other models: rest positions (metres,
# y up, facing +z, left at +x, T-pose) of a generic adult, skinrender's own numbers; only
# its bone directions and leg lengths matter to retargeting. Fingers follow.
GENERIC_BODY = {
    "pelvis": (0, -0.2, 0), "left_hip": (0.09, -0.28, 0), "right_hip": (-0.09, -0.28, 0),
    "spine1": (0, -0.1, -0.01), "left_knee": (0.1, -0.65, 0.01),
    "right_knee": (-0.1, -0.65, 0.01), "spine2": (0, 0.03, 0),
    "left_ankle": (0.1, -1.05, -0.03), "right_ankle": (-0.1, -1.05, -0.03),
    "spine3": (0, 0.09, 0.01), "left_foot": (0.11, -1.11, 0.1),
    "right_foot": (-0.11, -1.11, 0.1), "neck": (0, 0.32, -0.01),
    "left_collar": (0.07, 0.25, 0), "right_collar": (-0.07, 0.25, 0), "head": (0, 0.4, 0.03),
    "left_shoulder": (0.18, 0.28, -0.01), "right_shoulder": (-0.18, 0.28, -0.01),
    "left_elbow": (0.44, 0.28, -0.03), "right_elbow": (-0.44, 0.28, -0.03),
    "left_wrist": (0.69, 0.28, -0.02), "right_wrist": (-0.69, 0.28, -0.02),
    "jaw": (0, 0.37, 0.05), "left_eye_smplhf": (0.03, 0.47, 0.09),
    "right_eye_smplhf": (-0.03, 0.47, 0.09), "left_hand": (0.77, 0.28, -0.02),
    "right_hand": (-0.77, 0.28, -0.02),
}
FINGER_BASES = {"index": (0.78, 0.28, 0.03), "middle": (0.785, 0.28, 0.005),
                "ring": (0.775, 0.28, -0.02), "pinky": (0.76, 0.28, -0.04),
                "thumb": (0.72, 0.26, 0.04)}
FINGER_STEP = {"thumb": (0.025, 0.0, 0.02)}
for _finger, (_x, _y, _z) in FINGER_BASES.items():
    _dx, _dy, _dz = FINGER_STEP.get(_finger, (0.03, 0.0, 0.0))
    for _n in (1, 2, 3):
        _at = (_x + (_n - 1) * _dx, _y + (_n - 1) * _dy, _z + (_n - 1) * _dz)
        GENERIC_BODY[f"left_{_finger}{_n}"] = _at
        GENERIC_BODY[f"right_{_finger}{_n}"] = (-_at[0], _at[1], _at[2])
PARENTS = {  # the SMPL-H / SMPL-X kinematic tree, by name
    "left_hip": "pelvis", "right_hip": "pelvis", "spine1": "pelvis", "left_knee": "left_hip",
    "right_knee": "right_hip", "spine2": "spine1", "left_ankle": "left_knee",
    "right_ankle": "right_knee", "spine3": "spine2", "left_foot": "left_ankle",
    "right_foot": "right_ankle", "neck": "spine3", "left_collar": "spine3",
    "right_collar": "spine3", "head": "neck", "left_shoulder": "left_collar",
    "right_shoulder": "right_collar", "left_elbow": "left_shoulder",
    "right_elbow": "right_shoulder", "left_wrist": "left_elbow", "right_wrist": "right_elbow",
    "jaw": "head", "left_eye_smplhf": "head", "right_eye_smplhf": "head",
    "left_hand": "left_wrist", "right_hand": "right_wrist",
}
for _side in ("left", "right"):
    for _finger in FINGER_BASES:
        PARENTS[f"{_side}_{_finger}1"] = f"{_side}_wrist"
        PARENTS[f"{_side}_{_finger}2"] = f"{_side}_{_finger}1"
        PARENTS[f"{_side}_{_finger}3"] = f"{_side}_{_finger}2"


@dataclass(frozen=True)
class AmassClip(KeyframeClip):
    """A KeyframeClip made from an AMASS file, which keeps the file (``amass``) so that a
    SMPL-family model can take its shape, gender and poses as they are."""

    amass: AmassMotion | None = None


def axis_angle_to_quaternion(rotations: np.ndarray) -> np.ndarray:
    """(..., 3) axis-angle vectors -> (..., 4) unit quaternions (w, x, y, z)."""
    rotations = np.asarray(rotations, dtype=np.float64)
    angle = np.linalg.norm(rotations, axis=-1, keepdims=True)
    # sin(θ/2)/θ, continued to 1/2 at θ = 0.
    half = np.where(angle > 1e-12, np.sin(angle / 2) / np.where(angle > 0, angle, 1), 0.5)
    return np.concatenate([np.cos(angle / 2), rotations * half], axis=-1)


def generic_skeleton(layout: str) -> Skeleton:
    """SMPL's joints of ``layout`` ("smplh", "smplx") at GENERIC_BODY's rest positions."""
    names = JOINT_NAMES[layout]
    position = np.array([GENERIC_BODY[n] for n in names], dtype=np.float64)
    parents = np.array([-1] + [names.index(PARENTS[n]) for n in names[1:]], dtype=np.int64)
    offsets = position.copy()
    offsets[1:] -= position[parents[1:]]
    rotations = np.tile([1.0, 0.0, 0.0, 0.0], (len(names), 1))
    ones = np.ones((len(names), 3))
    return Skeleton(names=names, parents=parents, translations=offsets, rotations=rotations,
                    scales=ones, rest_local=compose(offsets, rotations, ones))


def amass_clip(motion: AmassMotion, skeleton: Skeleton, name: str = "") -> AmassClip:
    """The motion on ``skeleton``'s nodes of the same names (the others stay at rest):
    a rotation channel per joint, and the root's translation (its rest + trans)."""
    times = np.arange(motion.frames) / motion.fps
    nodes = {n: i for i, n in enumerate(skeleton.names)}
    quaternions = axis_angle_to_quaternion(motion.poses)           # (T, J, 4)
    channels = [Channel(nodes[joint], "rotation", times, quaternions[:, j])
                for j, joint in enumerate(JOINT_NAMES[motion.layout]) if joint in nodes]
    root = int(np.flatnonzero(skeleton.parents < 0)[0])
    channels.insert(0, Channel(root, "translation", times,
                               skeleton.translations[root] + motion.trans))
    return AmassClip(name or "amass", tuple(channels), amass=motion)


def amass_model(motion: AmassMotion) -> Model:
    """An AMASS file as a motion-only Model (kind "amass"): the generic skeleton of its
    layout, no mesh, its motion as clip 0."""
    import os

    skeleton = generic_skeleton(motion.layout)
    stem = os.path.splitext(os.path.basename(motion.source))[0]
    return Model(skeleton=skeleton, skins=(), parts=(),
                 clips=(amass_clip(motion, skeleton, stem),), name=stem,
                 source=motion.source, kind="amass", info={"motion": describe_amass(motion)})


def describe_amass(motion: AmassMotion) -> list[str]:
    """What ``info`` lists of an AMASS file: its layout, frames, rate, duration, gender."""
    lines = [f"layout    {motion.title} ({motion.poses.shape[1]} joints a frame)",
             f"frames    {motion.frames} at {motion.fps:g} fps",
             f"duration  {motion.duration:.6g} s",
             f"gender    {motion.gender or '(not given)'}",
             f"betas     {len(motion.betas)}"]
    if motion.dmpls is not None:
        lines.append(f"dmpls     {motion.dmpls.shape[1]} a frame (soft tissue: not applied)")
    return lines


def motion_on_body(model: Model, clip: AmassClip, amass_source: Model):
    """An AMASS clip on a SMPL-family ``model``: (the model shaped by the file's betas
    and of its gender where the model came from a folder of genders, unless the user
    chose the betas; the source Model, that body with the clip on its nodes)."""
    from .body import read_body
    from .body_model import body_model

    from ..files import recording

    motion, body = clip.amass, model.body
    notices, inputs = [], tuple(model.inputs)
    if body.folder is not None and motion.gender and motion.gender != body.gender:
        with recording() as reads:
            chosen = read_body(body.folder, motion.gender)
        inputs += tuple(reads)
        if chosen.gender != motion.gender:
            notices.append(f"no {motion.gender} body model in the folder; the "
                           f"{chosen.gender} one poses the motion")
        body = dataclasses.replace(chosen, betas=body.betas, betas_given=body.betas_given)
    if not body.betas_given and len(motion.betas):
        count = min(len(motion.betas), body.shapedirs.shape[-1])
        body = body.with_shape(motion.betas[:count], given=False)
    if body is not model.body:
        model = dataclasses.replace(body_model(body, tuple(notices)), inputs=inputs)
    source = dataclasses.replace(model, clips=(amass_clip(motion, model.skeleton, clip.name),),
                                 name=amass_source.name, source=amass_source.source,
                                 inputs=amass_source.inputs, kind="amass")
    if not source.clips[0].channels:
        raise SkinrenderError(f"{motion.source}: no joint of {model.name} in the motion")
    return model, source
