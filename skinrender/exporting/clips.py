"""Animations: a folder model's walk and key poses, or a glTF source's own clips.

The walk clip ``walk`` has N + 1 keys at k / F seconds (k = 0..N): key k < N holds the
local rotations of frame k of ``skinrender walk --frames N --cycles C`` (clip time
2·C·k/N of the 2-second walk), key N the rotations of key 0, so the clip loops, N / F
seconds long. Rotation channels only, LINEAR, for every joint that the walk moves.
Quaternion signs are made continuous from key to key (q and -q are one rotation), so
that an engine interpolating component-wise (Blender does) takes the short way too.

Each key pose P becomes a single-key clip ``poseP`` with the rotation of every joint that
some key pose moves; skinrender's glTF loader reads them back as the model's key poses.

A glTF source's clips are copied key for key: same times, interpolation and values (back
to x, y, z, w for rotations), morph weights channels pointed at the node now holding the
mesh.
"""

from __future__ import annotations

import numpy as np

from ..animation import Timeline
from ..model import Model
from .scene import wxyz_to_xyzw


class Animations:
    """Adds animations to a builder; key times shared by several channels are written once."""

    def __init__(self, builder):
        self.builder = builder
        self.times_accessors: dict[bytes, int] = {}

    def times(self, times: np.ndarray) -> int:
        """The accessor of these (K,) key times (float32), made once per distinct array."""
        stored = np.asarray(times, dtype=np.float32)
        key = stored.tobytes()
        if key not in self.times_accessors:
            self.times_accessors[key] = self.builder.add_accessor(stored, min_max=True)
        return self.times_accessors[key]

    def new(self) -> "Samplers":
        return Samplers(self)


class Samplers:
    """One animation's samplers and channels."""

    def __init__(self, animations: Animations):
        self.animations = animations
        self.builder = animations.builder
        self.samplers: list[dict] = []
        self.channels: list[dict] = []

    def add(self, node: int, path: str, times: np.ndarray, values: np.ndarray,
            interpolation: str = "LINEAR") -> None:
        """A channel: (K,) times, values as the accessor holds them ((K·n, C) or (K·n,))."""
        output = self.builder.add_accessor(np.asarray(values, dtype=np.float32))
        self.samplers.append({"input": self.animations.times(times), "output": output,
                              "interpolation": interpolation})
        self.channels.append({"sampler": len(self.samplers) - 1,
                              "target": {"node": int(node), "path": path}})

    def finish(self, name: str) -> None:
        """Add the animation (unless it has no channels, which glTF does not allow)."""
        if not self.channels:
            return
        entry = {"samplers": self.samplers, "channels": self.channels}
        if name:
            entry["name"] = name
        self.builder.add("animations", entry)


def moving_nodes(poses: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """Indices of the nodes whose rotation in some of (P, N, 4) ``poses`` differs from
    (N, 4) ``reference``; every node when none does (an animation needs a channel)."""
    moving = np.flatnonzero(np.any(poses != reference, axis=(0, 2)))
    return moving if moving.size else np.arange(poses.shape[1])


def continuous_signs(rotations: np.ndarray) -> np.ndarray:
    """(K, M, 4) quaternions with each key's sign flipped where needed so that it lies in
    the hemisphere of the key before it (the same rotations)."""
    dots = np.einsum("kmc,kmc->km", rotations[1:], rotations[:-1])
    signs = np.cumprod(np.where(dots < 0, -1.0, 1.0), axis=0)
    out = rotations.copy()
    out[1:] *= signs[..., None]
    return out


def walk_rotations(model: Model, frames: int, fps: float, cycles: float,
                   nodes: np.ndarray) -> np.ndarray:
    """(N + 1, M, 4) rotations (w, x, y, z) of ``nodes`` at the walk's frames 0..N-1,
    then frame 0 again."""
    from ..scene.single import walk_clip

    clip = walk_clip(model)
    timeline = Timeline.walk(clip, frames, cycles, fps)
    rotations = np.concatenate([clip.sample(model.skeleton, timeline.times(chunk)).rotations
                                [:, nodes] for chunk in timeline.chunks()])
    keys = continuous_signs(np.concatenate([rotations, rotations[:1]]))
    # The last key is the first, in the sign that continues from the key before it.
    keys[-1] = rotations[0] * np.where(np.sum(keys[-2] * rotations[0], axis=-1) < 0,
                                       -1.0, 1.0)[:, None]
    return keys


def add_walk_clip(animations: Animations, model: Model, frames: int, fps: float,
                  cycles: float) -> None:
    """The clip ``walk``: see the module docstring."""
    poses = model.key_poses
    nodes = moving_nodes(poses[1:3], poses[0])
    keys = walk_rotations(model, frames, fps, cycles, nodes)
    times = np.arange(frames + 1) / fps
    clip = animations.new()
    quaternions = wxyz_to_xyzw(keys)
    for m, node in enumerate(nodes):
        clip.add(node, "rotation", times, quaternions[:, m])
    clip.finish("walk")


def add_key_pose_clips(animations: Animations, model: Model) -> None:
    """``pose1`` .. ``poseP``: one key at time 0 per clip, every joint some pose moves."""
    poses = model.key_poses
    nodes = moving_nodes(poses, poses[0])
    quaternions = wxyz_to_xyzw(poses[:, nodes])
    for p in range(len(poses)):
        clip = animations.new()
        for m, node in enumerate(nodes):
            clip.add(node, "rotation", np.zeros(1), quaternions[p, m][None])
        clip.finish(f"pose{p + 1}")


def add_source_clips(animations: Animations, model: Model,
                     morph_nodes: dict[int, list[int]], clips=None) -> None:
    """Every keyframe clip of a glTF source (or ``clips``), key for key."""
    for source in model.clips if clips is None else clips:
        clip = animations.new()
        for channel in getattr(source, "channels", ()):
            values = np.asarray(channel.values, dtype=np.float64)
            if channel.path == "rotation":
                values = wxyz_to_xyzw(values)
            if channel.interpolation == "CUBICSPLINE":   # (K, 3, C): in, value, out per key
                values = values.reshape(-1, values.shape[-1])
            if channel.path == "weights":
                for node in morph_nodes.get(channel.node, ()):
                    clip.add(node, "weights", channel.times, values.reshape(-1),
                             channel.interpolation)
                continue
            clip.add(channel.node, channel.path, channel.times, values, channel.interpolation)
        clip.finish(source.name)
