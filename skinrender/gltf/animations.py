"""glTF animations to KeyframeClips: every channel's keys and values, checked and in
skinrender's conventions (quaternions w, x, y, z; CUBICSPLINE values as (K, 3, C))."""

from __future__ import annotations

import numpy as np

from ..animation import Channel, KeyframeClip
from ..quaternions import normalize_quaternions
from .nodes import xyzw_to_wxyz

WIDTHS = {"translation": 3, "rotation": 4, "scale": 3}


def load_clips(doc, morph_targets: dict[int, int]) -> tuple[KeyframeClip, ...]:
    """Every animation of the document. morph_targets: node -> the number of morph
    targets of the mesh it instances (the width of its weights channels)."""
    return tuple(load_clip(doc, a, morph_targets)
                 for a in range(len(doc.json.get("animations", []))))


def load_clip(doc, a: int, morph_targets: dict[int, int]) -> KeyframeClip:
    animation = doc.json["animations"][a]
    channels = []
    for c, channel in enumerate(animation["channels"]):
        target = channel["target"]
        if "node" not in target:      # targets only an extension defines
            continue
        node, path = target["node"], target["path"]
        where = f"/animations/{a}/samplers/{channel['sampler']}"
        sampler = animation["samplers"][channel["sampler"]]
        interpolation = sampler.get("interpolation", "LINEAR")
        times = keyframe_times(doc, sampler["input"], f"{where}/input")
        if path == "weights":
            width = morph_targets.get(node)
            if not width:
                raise doc.error(f"/animations/{a}/channels/{c}/target", f"animates the morph "
                                f"weights of node {node}, which has no morph targets")
        else:
            width = WIDTHS[path]
        values = keyframe_values(doc, sampler["output"], f"{where}/output", len(times), width,
                                 interpolation)
        if path == "rotation":
            values = xyzw_to_wxyz(values)
            if interpolation != "CUBICSPLINE":
                values = normalize_quaternions(_nonzero(doc, values, f"{where}/output"))
        channels.append(Channel(node=node, path=path, times=times, values=values,
                                interpolation=interpolation))
    return KeyframeClip(name=animation.get("name", ""), channels=tuple(channels))


def keyframe_times(doc, accessor: int, where: str) -> np.ndarray:
    times = np.asarray(doc.accessor(accessor), dtype=np.float64).reshape(-1)
    if not len(times):
        raise doc.error(where, "has no keyframes")
    steps = np.flatnonzero(np.diff(times) <= 0)
    if steps.size:
        k = int(steps[0])
        raise doc.error(where, f"keyframe times must increase: key {k + 1} at {times[k + 1]:g} "
                        f"s follows {times[k]:g} s")
    return times


def keyframe_values(doc, accessor: int, where: str, keys: int, width: int,
                    interpolation: str) -> np.ndarray:
    """The output accessor as (K, C), or (K, 3, C) for CUBICSPLINE."""
    values = np.asarray(doc.accessor(accessor), dtype=np.float64).reshape(-1)
    per_key = 3 * width if interpolation == "CUBICSPLINE" else width
    if len(values) != keys * per_key:
        needed = keys * per_key // width
        raise doc.error(where, f"{len(values) // width} elements of {width} values, but "
                        f"{keys} keyframes need {needed}"
                        + (" (in-tangent, value and out-tangent for each)"
                           if interpolation == "CUBICSPLINE" else ""))
    if interpolation == "CUBICSPLINE":
        if keys < 2:
            raise doc.error(where, "CUBICSPLINE needs at least 2 keyframes")
        return values.reshape(keys, 3, width)
    return values.reshape(keys, width)


def _nonzero(doc, quaternions: np.ndarray, where: str) -> np.ndarray:
    zero = np.flatnonzero(~np.any(quaternions, axis=-1))
    if zero.size:
        raise doc.error(where, f"keyframe {int(zero[0])} is the zero quaternion, no rotation")
    return quaternions
