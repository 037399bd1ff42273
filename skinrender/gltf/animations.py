"""glTF animations to KeyframeClips: every channel's keys and values, checked and in
skinrender's conventions (quaternions w, x, y, z; CUBICSPLINE values as (K, 3, C)).

Keyframe times out of order are sorted with their output rows (a CUBICSPLINE key's
in-tangent, value and out-tangent move together), as Blender reads them, with a notice
naming the sampler. Several keys at one time keep the last of them in file order: a
zero-length interval has nothing to interpolate, and a key set again at the same frame
replaces the earlier one in Blender too.
"""

from __future__ import annotations

import numpy as np

from ..animation import Channel, KeyframeClip
from ..quaternions import normalize_quaternions
from .limits import check_magnitude
from .nodes import xyzw_to_wxyz

WIDTHS = {"translation": 3, "rotation": 4, "scale": 3}


def load_clips(doc, morph_targets: dict[int, int],
               notices: list[str] | None = None) -> tuple[KeyframeClip, ...]:
    """Every animation of the document. morph_targets: node -> the number of morph
    targets of the mesh it instances (the width of its weights channels); notices gets
    a line per sampler whose keys were sorted."""
    notices = [] if notices is None else notices
    return tuple(load_clip(doc, a, morph_targets, notices)
                 for a in range(len(doc.json.get("animations", []))))


def load_clip(doc, a: int, morph_targets: dict[int, int],
              notices: list[str] | None = None) -> KeyframeClip:
    animation = doc.json["animations"][a]
    channels, told = [], set()
    for c, channel in enumerate(animation["channels"]):
        target = channel["target"]
        if "node" not in target:      # targets only an extension defines
            continue
        node, path = target["node"], target["path"]
        where = f"/animations/{a}/samplers/{channel['sampler']}"
        sampler = animation["samplers"][channel["sampler"]]
        interpolation = sampler.get("interpolation", "LINEAR")
        times, order, problem = keyframe_times(doc, sampler["input"], f"{where}/input")
        if problem and where not in told and notices is not None:
            notices.append(f"{where}: {problem}")
            told.add(where)
        if path == "weights":
            width = morph_targets.get(node)
            if not width:
                raise doc.error(f"/animations/{a}/channels/{c}/target", f"animates the morph "
                                f"weights of node {node}, which has no morph targets")
        else:
            width = WIDTHS[path]
        keys = doc.json["accessors"][sampler["input"]]["count"]
        values = keyframe_values(doc, sampler["output"], f"{where}/output", keys, width,
                                 interpolation)[order]
        if path in ("translation", "scale"):
            check_magnitude(doc, values, f"{where}/output", "key")
        if path == "rotation":
            values = xyzw_to_wxyz(values)
            if interpolation != "CUBICSPLINE":
                values = normalize_quaternions(_nonzero(doc, values, f"{where}/output"))
        channels.append(Channel(node=node, path=path, times=times, values=values,
                                interpolation=interpolation))
    return KeyframeClip(name=animation.get("name", ""), channels=tuple(channels))


def keyframe_times(doc, accessor: int, where: str) -> tuple[np.ndarray, np.ndarray, str]:
    """(the increasing key times, (K,) the file's keys they come from, a notice or '').

    Out of order: sorted, stably; at equal times only the last key in file order stays
    (see the module docstring)."""
    times = np.asarray(doc.accessor(accessor), dtype=np.float64).reshape(-1)
    if not len(times):
        raise doc.error(where, "has no keyframes")
    order = np.arange(len(times))
    if np.all(np.diff(times) > 0):
        return times, order, ""
    problem = []
    if np.any(np.diff(times) < 0):
        order = np.argsort(times, kind="stable")
        problem.append("keyframe times out of order; sorted (as Blender reads them)")
    ordered = times[order]
    last = np.append(ordered[1:] != ordered[:-1], True)    # the last key at each time
    if not last.all():
        dropped = int((~last).sum())
        problem.append(f"{dropped} key{'s' * (dropped > 1)} at a time that a later key has "
                       "too; the last one kept")
    return times[order[last]], order[last], "; ".join(problem)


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
