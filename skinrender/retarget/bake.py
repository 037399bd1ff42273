"""Baking: any clip of a model sampled at given times into keyframes (LINEAR) on the
model's nodes, which export writes as a glTF animation."""

from __future__ import annotations

import numpy as np

from ..animation import Channel, KeyframeClip
from ..errors import SkinrenderError
from ..euler import continuous_signs
from .binding import BoundClip

CHUNK = 1024        # frames sampled at once


def bake(clip, model, times, name: str | None = None) -> KeyframeClip:
    """``clip`` on Model ``model`` as a KeyframeClip named ``name`` (default: the clip's).

    times: (K,) strictly increasing seconds, the keys (the source's key times: for a BVH,
    k x Frame Time, see :func:`.plan.key_times`). Every node the clip animates gets a
    LINEAR rotation channel with a key at each time (signs made continuous from key to
    key, so that engines interpolating component-wise take the short way too), and a
    translation channel where its translation moves (the hips); scales stay at rest.
    A clip bound by name (one rig in two files) already is keyframes on the model's nodes:
    its channels are kept as they are, with their own keys.
    """
    if isinstance(clip, BoundClip):
        return KeyframeClip(name or clip.name, clip.channels)
    times = np.asarray(times, dtype=np.float64)
    if times.ndim != 1 or not len(times) or not np.all(np.isfinite(times)) \
            or np.any(np.diff(times) <= 0):
        raise SkinrenderError("baking needs one or more finite, strictly increasing key times")
    skeleton = model.skeleton
    poses = [clip.sample(skeleton, times[k:k + CHUNK]) for k in range(0, len(times), CHUNK)]
    animated = np.flatnonzero(poses[0].animated)
    rotations = continuous_signs(np.concatenate([p.rotations[:, animated] for p in poses]))
    translations = np.concatenate([p.translations[:, animated] for p in poses])
    moved = np.any(translations != skeleton.translations[animated], axis=(0, 2))
    channels = []
    for m, node in enumerate(animated.tolist()):
        channels.append(Channel(node, "rotation", times, rotations[:, m]))
        if moved[m]:
            channels.append(Channel(node, "translation", times, translations[:, m]))
    return KeyframeClip(name or clip.name, tuple(channels))

