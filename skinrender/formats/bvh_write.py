"""Writing BVH: a :class:`.bvh.Bvh` as text, atomically, the same content as the same
bytes (LF line endings, tabs, numbers to 10 significant digits, the frame time exactly,
-0 written as 0)."""

from __future__ import annotations

import os
import re

import numpy as np

from ._text import write_atomic_bytes
from .bvh import MAX_FRAME_TIME, Bvh


def preorder(parents: np.ndarray) -> np.ndarray:
    """(J,) the joints in the order a BVH file lists them: depth first, each joint's
    children in index order, the roots in index order."""
    children: dict[int, list[int]] = {}
    for j, parent in enumerate(parents):
        children.setdefault(int(parent), []).append(j)
    order, stack = [], list(reversed(children.get(-1, [])))
    while stack:
        j = stack.pop()
        order.append(j)
        stack += reversed(children.get(j, []))
    return np.array(order, dtype=np.int64)


def format_bvh(bvh: Bvh) -> bytes:
    """The BVH text of ``bvh`` (LF line endings, tabs, numbers to 10 significant digits,
    the frame time exactly):
    the same content gives the same bytes. Its joints must be in file order (each
    joint's subtree right after it: see :func:`preorder`), as the motion's columns are."""
    if not np.array_equal(preorder(bvh.parents), np.arange(len(bvh.parents))):
        raise ValueError("BVH joints must be listed depth first (see preorder)")
    children: dict[int, list] = {}
    for j, parent in enumerate(bvh.parents):
        children.setdefault(int(parent), []).append(("joint", j))
    for site, (j, offset) in enumerate(bvh.end_sites):
        children.setdefault(int(j), []).append(("end", site))
    lines = ["HIERARCHY"]
    # (kind, index, depth, closing): an explicit stack, however deep the hierarchy.
    stack = [("joint", j, 0, False) for _, j in reversed(children.get(-1, []))]
    while stack:
        kind, index, depth, closing = stack.pop()
        tab = "\t" * depth
        if closing:
            lines.append(tab + "}")
            continue
        if kind == "end":
            lines += [tab + "End Site", tab + "{",
                      tab + "\tOFFSET " + _numbers_text(bvh.end_sites[index][1]), tab + "}"]
            continue
        keyword = "ROOT" if bvh.parents[index] < 0 else "JOINT"
        channels = bvh.channels[index]
        lines += [f"{tab}{keyword} {writable_name(bvh.names[index], index)}", tab + "{",
                  f"{tab}\tOFFSET {_numbers_text(bvh.offsets[index])}",
                  f"{tab}\tCHANNELS {len(channels)}" + "".join(" " + c for c in channels)]
        stack.append((kind, index, depth, True))
        stack += [(k, i, depth + 1, False) for k, i in reversed(children.get(index, []))]
    lines += ["MOTION", f"Frames: {bvh.frame_count}", f"Frame Time: {bvh.frame_time!r}"]
    width = bvh.motion.shape[1] if bvh.motion.ndim == 2 else 0
    if width:
        row = " ".join(["%.10g"] * width)
        # + 0.0 turns -0.0 into 0.0: the same pose, one spelling.
        lines += [row % tuple(values) for values in (bvh.motion + 0.0).tolist()]
    else:
        lines += [""] * bvh.frame_count
    return ("\n".join(lines) + "\n").encode("utf-8")


def _numbers_text(values) -> str:
    return " ".join("%.10g" % (float(v) + 0.0) for v in values)


def writable_name(name: str, index: int) -> str:
    """A joint name as one BVH line holds it: white space and braces become '_', and an
    empty name becomes ``joint<index>``."""
    name = re.sub(r"[\s{}]", "_", name)
    return name or f"joint{index}"


def write_bvh(path: str | os.PathLike, bvh: Bvh) -> None:
    """Write ``bvh`` to ``path`` atomically (nothing is left behind on a failure)."""
    motion = np.asarray(bvh.motion, dtype=np.float64)
    if not np.isfinite(motion).all() or not np.isfinite(bvh.offsets).all():
        raise ValueError("BVH values must be finite")
    if not (0 < bvh.frame_time <= MAX_FRAME_TIME):
        raise ValueError(f"a BVH frame time is above 0 and at most {MAX_FRAME_TIME:g} s")
    write_atomic_bytes(path, format_bvh(bvh))
