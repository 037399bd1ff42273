"""A BVH file as a model: its skeleton, drawn as bones, and its motion as clip 0.

The skeleton has one node per ROOT and JOINT, in file order, named exactly as in the
file, with the OFFSET as its rest translation and no rest rotation; End Sites are bone
tips (``Model.end_sites``), not nodes. The drawn part is the bones mesh
(:mod:`.bones`), rigidly skinned to the joints.

The motion is one KeyframeClip named after the file's stem, LINEAR, with a key per row
at k x Frame Time (so it lasts (Frames - 1) x Frame Time): a rotation channel for every
joint with rotation channels (R = R1 · R2 · R3 for the channels as listed, in degrees;
signs made continuous from frame to frame) and a translation channel for every joint
with position channels, which give its translation from its parent in place of its
OFFSET (a component without a channel is 0, as Blender's importer reads it). Units and
axes are the file's own.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..animation import Channel, KeyframeClip
from ..bones import skeleton_bones
from ..euler import NO_AXIS, continuous_signs, euler_to_quaternion
from .bvh import Bvh, joint_translations, read_bvh, translated_joints
from ..model import Model, Skeleton
from ..rig import compose


def load_bvh(path: str | os.PathLike) -> Model:
    """Read and build a BVH model (FormatError for a broken file)."""
    return model_from_bvh(read_bvh(path), os.fspath(path), Path(path).stem)


def model_from_bvh(bvh: Bvh, source: str = "", name: str = "motion") -> Model:
    count = len(bvh.names)
    rotations = np.tile([1.0, 0.0, 0.0, 0.0], (count, 1))
    ones = np.ones((count, 3))
    skeleton = Skeleton(names=bvh.names, parents=bvh.parents, translations=bvh.offsets,
                        rotations=rotations, scales=ones,
                        rest_local=compose(bvh.offsets, rotations, ones))
    skins, bones = skeleton_bones(skeleton, (), bvh.end_sites, source="bones")
    clips = (motion_clip(bvh, name),) if bvh.frame_count else ()
    return Model(skeleton=skeleton, skins=skins, parts=(bones,), clips=clips, name=name,
                 source=source, kind="bvh", info=describe_channels(bvh),
                 notices=bvh.notices, end_sites=bvh.end_sites)


def motion_clip(bvh: Bvh, name: str) -> KeyframeClip:
    """The motion as LINEAR channels keyed at k x Frame Time (see the module docstring)."""
    times = np.arange(bvh.frame_count, dtype=np.float64) * bvh.frame_time
    channels = []
    rotated, quaternions = joint_rotations(bvh)
    translated = translated_joints(bvh)
    translations = joint_translations(bvh, translated).transpose(1, 0, 2).copy()
    for j in range(len(bvh.names)):
        if j in translated:
            channels.append(Channel(j, "translation", times, translations[translated.index(j)]))
        if j in rotated:
            channels.append(Channel(j, "rotation", times, quaternions[rotated[j]]))
    return KeyframeClip(name=name, channels=tuple(channels))


def joint_rotations(bvh: Bvh) -> tuple[dict[int, int], np.ndarray]:
    """The joints with rotation channels (joint -> row) and (R, F, 4) their quaternions in
    every frame, each in the hemisphere of the frame before. Joints are taken together
    by rotation order, each order over all its joints and frames at once."""
    columns = bvh.columns
    orders: dict[tuple, list] = {}
    for j, channels in enumerate(bvh.channels):
        found = [(columns[j] + k, "XYZ".index(c[0])) for k, c in enumerate(channels)
                 if c.endswith("rotation")]
        if found:
            found += [(0, NO_AXIS)] * (3 - len(found))
            orders.setdefault(tuple(a for _, a in found), []).append(
                (j, [c for c, _ in found]))
    joints = [j for group in orders.values() for j, _ in group]
    result = np.empty((len(joints), bvh.frame_count, 4))
    row = 0
    for axes, group in orders.items():
        where = np.array([c for _, c in group])                   # (G, 3)
        angles = bvh.motion.T[where]                              # (G, 3, F)
        result[row:row + len(group)] = euler_to_quaternion(np.moveaxis(angles, 1, 2), axes)
        row += len(group)
    return ({j: r for r, j in enumerate(joints)},
            continuous_signs(result, axis=1) if len(joints) else result)


def describe_channels(bvh: Bvh) -> dict:
    """What ``skinrender info`` shows of the file beyond the model: each joint's channels,
    and the motion's frames and frame time."""
    frames = bvh.frame_count
    declared = "" if bvh.frames_declared == frames else \
        f" (the Frames line says {bvh.frames_declared})"
    rate = 1.0 / bvh.frame_time
    return {"channels": tuple(" ".join(c) for c in bvh.channels),
            "motion": (f"frames    {frames} rows{declared}",
                       f"frame time {bvh.frame_time:.10g} s ({rate:.6g} frames per second)",
                       f"duration  {max(frames - 1, 0) * bvh.frame_time:.6g} s ((frames - 1) x "
                       "frame time)")}
