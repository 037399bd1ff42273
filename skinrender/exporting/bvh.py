"""A model's clip as a BVH file: the joints' world motion, re-expressed as BVH joints.

BVH joints have no rest rotation: each joint's frame is the world's at rest, and its
OFFSET is its rest position less its parent's. So each joint j's BVH rotation in a frame
is D(j) = R(j) · R_rest(j)^T, the turn of its world rotation since the rest pose, and its
local rotation D(p)^T · D(j) and translation D(p)^T · (P(j) - P(p)) (p its parent joint,
P the world positions; a root's are D(j) and P(j)). That keeps every joint's world
position exactly (to the digits written), whatever the model's rest rotations, scales or
nodes between the joints. Rotations are written as ``Zrotation Yrotation Xrotation``
(R = Rz · Ry · Rx, degrees, unwrapped from frame to frame); position channels go on the
roots and on the joints whose translation departs from their OFFSET. A model's End Sites
(a BVH source's) are kept.

The joints are the model's joints (the nodes its skins use; every node without skins),
each under its nearest ancestor among them.
"""

from __future__ import annotations

import os

import numpy as np

from ..model import nearest_joint_parents
from ..euler import matrix_to_euler_zyx, unwrap_degrees
from ..formats.bvh import Bvh
from ..formats.bvh_write import preorder, write_bvh
from ..model import Model
from ..rig import local_transforms, rest_world, world_transforms

DEFAULT_FPS = 30.0
CHUNK_FRAMES = 1024
# A translation within this share of the skeleton's size of the OFFSET in every frame
# gets no position channels.
STILL = 1e-9
ROTATION_CHANNELS = ("Zrotation", "Yrotation", "Xrotation")
POSITION_CHANNELS = ("Xposition", "Yposition", "Zposition")


def export_bvh(model: Model, path: str | os.PathLike, clip=None,
               fps: float | None = None) -> None:
    """Write ``clip`` (the model's first clip by default; the rest pose, one frame, for a
    model without clips) to ``path`` as BVH, atomically (see :func:`bvh_from_model`); the
    caller refuses a path that is one of the model's files (``api.export`` does)."""
    write_bvh(path, bvh_from_model(model, clip, fps))


def bvh_from_model(model: Model, clip=None, fps: float | None = None) -> Bvh:
    """The BVH of a model's clip. Frames: with ``fps``, at k / fps from 0 to the clip's
    end (round(duration · fps) + 1 frames); without it, the clip's own keys where every
    channel has the same evenly spaced keys from 0 (a BVH source's rows), else at
    DEFAULT_FPS."""
    if clip is None and model.clips:
        clip = model.clips[0]
    skeleton = model.skeleton
    joints, parents = file_order(model)
    times, frame_time = frame_times(clip, fps)
    rest = rest_world(skeleton)[joints]     # (J, 4, 4)
    rest_rotation = orthonormal(rest[:, :3, :3])
    rest_position = rest[:, :3, 3]
    offsets = rest_position - np.where(parents[:, None] >= 0, rest_position[parents], 0.0)
    translations, rotations = [], []
    for start in range(0, len(times), CHUNK_FRAMES):
        world = joint_world(model, clip, times[start:start + CHUNK_FRAMES])[:, joints]
        turn = orthonormal(world[..., :3, :3]) @ np.swapaxes(rest_rotation, -1, -2)
        position = world[..., :3, 3]
        parent_turn = np.where((parents >= 0)[:, None, None], turn[:, parents], np.eye(3))
        parent_position = np.where((parents >= 0)[:, None], position[:, parents], 0.0)
        transpose = np.swapaxes(parent_turn, -1, -2)
        translations.append(np.einsum("fjab,fjb->fja", transpose, position - parent_position))
        rotations.append(matrix_to_euler_zyx(transpose @ turn))
    translation = np.concatenate(translations)
    angles = unwrap_degrees(np.concatenate(rotations), axis=0)
    size = max(float(np.ptp(rest_position, axis=0).max()) if len(joints) else 0.0, 1e-300)
    moves = (parents < 0) | (np.abs(translation - offsets).max(axis=(0, 2)) > STILL * size)
    columns, channels = [], []
    for j in range(len(joints)):
        names = ROTATION_CHANNELS
        if moves[j]:
            names = POSITION_CHANNELS + names
            columns.append(translation[:, j])
        columns.append(angles[:, j])
        channels.append(names)
    index = {int(n): i for i, n in enumerate(joints)}
    rest_nodes = rest_world(skeleton)
    end_sites = tuple((index[int(n)], tuple(end_site_offset(rest_nodes[n], offset)
                                           - rest_position[index[int(n)]]))
                      for n, offset in model.end_sites if int(n) in index)
    return Bvh(names=tuple(skeleton.names[n] for n in joints), parents=parents,
               offsets=offsets, channels=tuple(channels), end_sites=end_sites,
               frame_time=frame_time, motion=np.concatenate(columns, axis=1))


def file_order(model: Model) -> tuple[np.ndarray, np.ndarray]:
    """(J,) the joints as the BVH file lists them (depth first) and (J,) each one's parent
    among them (-1 for a root)."""
    joints = model.joints if model.joint_count else np.arange(len(model.skeleton))
    order = preorder(nearest_joint_parents(model.skeleton.parents, joints))
    joints = joints[order]
    return joints, nearest_joint_parents(model.skeleton.parents, joints)


def frame_times(clip, fps: float | None) -> tuple[np.ndarray, float]:
    """(F,) the times of the frames, and the frame time (see :func:`bvh_from_model`)."""
    if fps is None:
        keys = _shared_even_keys(clip)
        if keys is not None:
            return keys
        fps = DEFAULT_FPS
    duration = 0.0 if clip is None else float(clip.duration)
    count = int(round(duration * fps)) + 1
    return np.arange(count, dtype=np.float64) / fps, 1.0 / fps


def _shared_even_keys(clip):
    channels = getattr(clip, "channels", None)
    if not channels:
        return None
    keys = channels[0].times
    if len(keys) < 2 or keys[0] != 0 or any(
            len(c.times) != len(keys) or not np.array_equal(c.times, keys) for c in channels):
        return None
    step = float(keys[1] - keys[0])
    if step <= 0 or not np.allclose(np.diff(keys), step, rtol=1e-9, atol=0):
        return None
    return keys, step


def joint_world(model: Model, clip, times: np.ndarray) -> np.ndarray:
    """(F, N, 4, 4) every node's world transform at ``times`` (the rest pose without a
    clip)."""
    from ..animation import LocalPose

    skeleton = model.skeleton
    pose = LocalPose.rest(skeleton, len(times)) if clip is None else clip.sample(skeleton, times)
    return world_transforms(skeleton, local_transforms(skeleton, pose))


def orthonormal(m: np.ndarray) -> np.ndarray:
    """(..., 3, 3) -> the nearest rotations (polar decomposition: scale and shear
    dropped; a mirroring matrix gives the rotation nearest its unmirrored self)."""
    u, _, vt = np.linalg.svd(m)
    flip = np.linalg.det(u @ vt) < 0
    u[flip, :, 2] *= -1
    return u @ vt


def end_site_offset(world: np.ndarray, offset) -> np.ndarray:
    """An End Site's rest position in model space from its node's (4, 4) rest transform."""
    return world[:3, :3] @ np.asarray(offset, dtype=np.float64) + world[:3, 3]
