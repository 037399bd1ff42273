"""A scene of one: the Shots that the commands render of a single model (a clip, the walk,
a glTF animation, or one held pose, sampled along a timeline), and a shot's first frame
as one posed mesh. :mod:`.frames` renders them as it renders a scene's, and
:mod:`..api` writes them."""

from __future__ import annotations

import numpy as np

from ..animation import LocalPose, Still, Timeline, WalkClip, blend_pose, pose_rotations
from ..animation.timeline import MAX_STILL_FRAMING
from ..errors import SkinrenderError
from ..looks import View
from ..model import Model
from .frames import Extras, Frame, Shot, render_frames, render_still

__all__ = ["Extras", "Frame", "Shot", "View", "render_frames", "render_still", "walk_clip",
           "walk_shot", "play_shot", "key_pose_shot", "walk_point_shot", "clip_instant_shot",
           "bind_pose_shot", "posed_mesh"]


def key_pose_walk(model: Model) -> WalkClip | None:
    """The walk between the model's key poses: a folder's walk clip, or one made from the
    key poses of a glTF file (clips pose1, pose2, ...); None with fewer than 2 poses."""
    for clip in model.clips:
        if clip.name == "walk" and hasattr(clip, "key_poses"):
            return clip
    return WalkClip(model.key_poses) if model.pose_count >= 2 else None


def walk_clip(model: Model):
    """The model's walk clip; an error naming the model when it has no step pose."""
    clip = key_pose_walk(model)
    if clip is not None:
        return clip
    where = f"{model.source}/pose.dmat" if model.kind == "folder" else model.source
    raise SkinrenderError(f"{where}: only the rest pose; the walk needs pose 2 (and pose 3 "
                          "for the back swing)" if model.kind == "folder" else
                          f"{where}: no key poses to walk between (play one of its clips "
                          "instead: skinrender play)")


def walk_shot(model: Model, frames: int, cycles: float, view: View, fps: float = 30.0) -> Shot:
    """The walk: ``cycles`` walk cycles in ``frames`` frames."""
    clip = walk_clip(model)
    return Shot(model, clip, Timeline.walk(clip, frames, cycles, fps), view)


def play_shot(model: Model, clip, view: View, fps: float = 30.0,
              frames: int | None = None) -> Shot:
    """A clip from its start to its end (see :meth:`.Timeline.play`)."""
    return Shot(model, clip, Timeline.play(clip, fps, frames), view)


def _framed_like_walk(model: Model, pose: LocalPose, view: View) -> Shot:
    """A held pose seen by the walk's camera (framing every key pose)."""
    clip = key_pose_walk(model)
    framing = None if clip is None else (clip, Timeline.walk(clip, 1))
    return Shot(model, Still(pose, framing), Timeline.still(), view)


def key_pose_shot(model: Model, pose_number: int, view: View) -> Shot:
    """Key pose ``pose_number`` (counted from 1) of a model with key poses."""
    rotations = pose_rotations(model.key_poses, pose_number)
    return _framed_like_walk(model, LocalPose.of_rotations(model.skeleton, rotations), view)


def walk_point_shot(model: Model, t: float, view: View) -> Shot:
    """The walk at parameter t in [-1, 1]."""
    walk_clip(model)
    rotations = blend_pose(model.key_poses, t)
    return _framed_like_walk(model, LocalPose.of_rotations(model.skeleton, rotations), view)


def clip_instant_shot(model: Model, clip, at: float, view: View, fps: float = 30.0) -> Shot:
    """The clip at ``at`` seconds, with the camera that ``play`` at ``fps`` uses."""
    pose = clip.sample(model.skeleton, np.array([at], dtype=np.float64))
    frames = Timeline.play_frames(clip, fps)
    framing = Timeline.play(clip, fps, min(frames, MAX_STILL_FRAMING))
    return Shot(model, Still(pose, (clip, framing)), Timeline.still(at), view)


def bind_pose_shot(model: Model, view: View) -> Shot:
    """The rest (bind) pose, no animation applied."""
    return Shot(model, Still(LocalPose.rest(model.skeleton)), Timeline.still(), view)


def posed_mesh(shot: Shot) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The shot's first frame as one mesh in world space: every part in draw order, each
    part's vertices in its own order, faces offset to match.

    Returns (V, 3) vertices, (F, 3) faces, (M, 3) unit normals and (F, 3) the normal of
    each face corner (vertex normals, or a flat part's face normal).
    """
    from ..posing import Poser

    poser = Poser(shot.model, shot.view.method, shot.view.up)
    pose = shot.clip.sample(shot.model.skeleton, shot.timeline.times([0]))
    world = poser.world(pose)
    poser.check_rigid(world)
    vertices, faces, normals, normal_faces = [], [], [], []
    vertex_base = normal_base = 0
    for posed in poser.pose_frame(world, pose, 0):
        vertices.append(posed.vertices)
        faces.append(posed.faces + vertex_base)
        if posed.normals is not None:
            normals.append(posed.normals)
            normal_faces.append(posed.faces + normal_base)
            normal_base += len(posed.normals)
        else:
            normals.append(posed.face_normals)
            count = len(posed.faces)
            normal_faces.append(np.repeat(np.arange(normal_base, normal_base + count), 3)
                                .reshape(count, 3))
            normal_base += count
        vertex_base += len(posed.vertices)
    return (np.concatenate(vertices), np.concatenate(faces), np.concatenate(normals),
            np.concatenate(normal_faces))
