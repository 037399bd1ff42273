"""The homework's bone-forest file, ``skeleton.bf``.

One joint per line: ``jointID parentID dx dy dz`` (further columns ignored). The offset is
relative to the parent joint, absolute for a root (parent -1). Joint IDs count 0, 1, 2, ...
in file order, and every parent precedes its children (p(j) < j), which lets forward
kinematics run in one pass. Blank lines and ``#`` comments are skipped. Numbers are decimal
with ASCII digits; offsets, and the sum of the offsets' lengths down each chain, are at most
1e12 (so that no posed joint can stand farther from the origin).
"""

from __future__ import annotations

import os

import numpy as np

from ..errors import FormatError
from ._text import MAX_COORDINATE, parse_float, parse_int, read_text, write_atomic_text


def read_bf(path: str | os.PathLike) -> tuple[np.ndarray, np.ndarray]:
    """Read a skeleton.

    Returns:
        parents: (J,) int64, -1 for roots, else a smaller joint index.
        offsets: (J, 3) float64, each joint's offset from its parent (absolute for roots).
    """
    text = read_text(path)
    rows: list[tuple[int, int, int, float, float, float]] = []
    for number, raw in enumerate(text.splitlines(), start=1):
        words = raw.split("#", 1)[0].split()
        if not words:
            continue
        if len(words) < 5:
            raise FormatError(path, "expected 'jointID parentID dx dy dz', got "
                              f"{len(words)} values", line=number)
        joint = parse_int(path, words[0], number, "joint ID")
        parent = parse_int(path, words[1], number, "parent ID")
        offset = [parse_float(path, w, number, "offset", limit=MAX_COORDINATE)
                  for w in words[2:5]]
        rows.append((number, joint, parent, *offset))
    if not rows:
        raise FormatError(path, "no joints")
    count = len(rows)
    for expected, (number, joint, parent, *_ignored) in enumerate(rows):
        if joint != expected:
            raise FormatError(path, f"joint ID {joint} where {expected} was expected "
                              "(IDs count 0, 1, 2, ... in file order)", line=number)
        if parent == joint:
            raise FormatError(path, f"joint {joint} is its own parent", line=number)
        if parent < -1 or parent >= count:
            raise FormatError(path, f"parent {parent} of joint {joint} is out of range "
                              f"(-1 for a root, else 0..{count - 1})", line=number)
        if parent > joint:
            raise FormatError(path, f"parent {parent} of joint {joint} comes after it "
                              "(parents must precede their children)", line=number)
    parents = np.array([r[2] for r in rows], dtype=np.int64)
    offsets = np.array([r[3:] for r in rows], dtype=np.float64)
    _check_reach(path, parents, offsets, [r[0] for r in rows])
    return parents, offsets


def _check_reach(path, parents: np.ndarray, offsets: np.ndarray, lines: list[int]) -> None:
    """Refuse a skeleton whose joints can stand beyond MAX_COORDINATE once posed.

    Rotations keep lengths, so posed, joint j lies within reach(j), the sum of the offset
    lengths from its root down to it, of the origin, and so does its rest position; the
    skinned vertices then stay within |v| + 2 max reach. parents: (J,); offsets: (J, 3).
    """
    reach = np.sqrt(np.einsum("ji,ji->j", offsets, offsets))   # each offset <= 1e12: no overflow
    for j, parent in enumerate(parents.tolist()):   # a pass over joints, parents first
        if parent >= 0:
            reach[j] += reach[parent]
    beyond = np.flatnonzero(reach > MAX_COORDINATE)
    if beyond.size:
        j = int(beyond[0])
        raise FormatError(path, f"joint {j} can stand {reach[j]:.3g} from the origin (the "
                          "lengths of the offsets down its chain add up to that), beyond the "
                          f"limit of {MAX_COORDINATE:g}", line=lines[j])


def format_bf(parents: np.ndarray, offsets: np.ndarray) -> str:
    return "".join(f"{j} {int(p)} {x!r} {y!r} {z!r}\n"
                   for j, (p, (x, y, z)) in enumerate(zip(parents, np.asarray(offsets, float).tolist())))


def write_bf(path: str | os.PathLike, parents: np.ndarray, offsets: np.ndarray) -> None:
    """Write (J,) parents and (J, 3) offsets as a skeleton file, atomically."""
    write_atomic_text(path, format_bf(parents, offsets))
