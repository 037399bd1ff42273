"""Biovision Hierarchy (BVH) motion capture, read and written as Blender's importer reads it.

A file is a HIERARCHY (joints: ``ROOT`` and ``JOINT`` blocks, each with an ``OFFSET`` from
its parent and the ``CHANNELS`` its motion rows hold, and ``End Site`` blocks, bone tips
with an OFFSET only) and a MOTION section (``Frames: N``, ``Frame Time: SECONDS``, then one
row of numbers per frame, the channels of every joint in file order). Several ROOTs are
allowed. Keywords and channel names are read in any case.

Reading tolerates what real files do: LF, CRLF, CR and mixed line endings, tabs, trailing
spaces, blank lines, ``Frame Time: .0083333``, names with any punctuation (a name is the
rest of its line, exactly as written), a ``Frames:`` count that disagrees with the rows
(the rows are used, with a notice), 0 to 6 channels on any joint in any order. Numbers
are decimal as C's strtod reads them (no ``1_0``, no nan or inf), at most 1e12 in
magnitude. Everything else is a FormatError naming the line. Writing: :mod:`.bvh_write`.

The HIERARCHY is tokenized with a line number kept for every token
(:mod:`.bvh_hierarchy`); the MOTION rows are parsed in bulk by numpy's C reader, and
only when it stops or a value is out of bounds does a slower pass look for the first bad
line.
"""

from __future__ import annotations

import io
import os
import re
import warnings
from dataclasses import dataclass

import numpy as np

from ..errors import FormatError
from ._text import MAX_COORDINATE, decode_text, is_decimal, read_bytes, shown
from .bvh_hierarchy import CHANNELS, Hierarchy

__all__ = ["CHANNELS", "Bvh", "read_bvh", "parse_bvh", "parse_rows", "translated_joints",
           "joint_translations", "check_reach"]

# A frame lasting more than a day is no motion capture; it also keeps k x Frame Time finite.
MAX_FRAME_TIME = 86400.0
MOTION_LINE = re.compile(rb"(?im)^[ \t\v\f]*motion(?=[ \t\v\f]|$)")
FRAMES_LINE = re.compile(r"(?i)frames\s*:\s*(\S*)\s*")
FRAME_TIME_LINE = re.compile(r"(?i)frame\s+time\s*:\s*(\S*)\s*")


@dataclass(frozen=True)
class Bvh:
    """A BVH file's content.

    names: J joint names (every ROOT and JOINT, in file order, exactly as written);
    parents: (J,) int64, -1 for a root, each parent before its children; offsets: (J, 3);
    channels: per joint, its channel names in file order (each one of CHANNELS);
    end_sites: per End Site, (joint index, (x, y, z) offset); frame_time: seconds;
    motion: (F, C) float64, one row per frame, C the number of all channels, joint by
    joint in file order; frames_declared: the count on the ``Frames:`` line (None when
    written, not read); lines: each joint's line in the file, for messages; notices: what
    the reader tolerated that the user should hear (a Frames count that disagrees).
    """

    names: tuple[str, ...]
    parents: np.ndarray
    offsets: np.ndarray
    channels: tuple[tuple[str, ...], ...]
    end_sites: tuple[tuple[int, tuple[float, float, float]], ...]
    frame_time: float
    motion: np.ndarray
    frames_declared: int | None = None
    lines: tuple[int, ...] = ()
    notices: tuple[str, ...] = ()

    @property
    def frame_count(self) -> int:
        return len(self.motion)

    @property
    def columns(self) -> np.ndarray:
        """(J,) the first motion column of each joint's channels."""
        counts = np.array([len(c) for c in self.channels], dtype=np.int64)
        return np.concatenate([[0], np.cumsum(counts)[:-1]]) if len(counts) else counts


# --- reading -------------------------------------------------------------------------------

def read_bvh(path: str | os.PathLike) -> Bvh:
    """Read a BVH file (a regular file, through the bounded reader)."""
    return parse_bvh(path, read_bytes(path))


def parse_bvh(path: str | os.PathLike, data: bytes) -> Bvh:
    """Parse BVH bytes; ``path`` only names the file in messages."""
    if b"\r" in data:
        data = data.replace(b"\r\n", b"\n").replace(b"\r", b"\n")
    motion = MOTION_LINE.search(data)
    if motion is None:
        raise FormatError(path, "no MOTION section (a BVH file is a HIERARCHY, then MOTION "
                          "with its rows)")
    head = decode_text(path, data[:motion.start()])
    hierarchy = Hierarchy(path).parse(head)
    motion_line = head.count("\n") + 1
    end = data.find(b"\n", motion.start())
    end = len(data) if end < 0 else end
    rest = _decode_line(path, data[motion.end():end], motion_line).strip()
    if rest:
        raise FormatError(path, f"unexpected {shown(rest)} after MOTION", line=motion_line)
    return _read_motion(path, hierarchy, data, end + 1, motion_line + 1)


# --- the MOTION section --------------------------------------------------------------------

def duplicate_names(joints) -> list[str]:
    """A notice for each name that several joints share (binding by name takes the
    first; a joint map cannot name one of them)."""
    lines: dict[str, list[int]] = {}
    for joint in joints:
        lines.setdefault(joint.name, []).append(joint.line)
    return [f"{len(at)} joints are named {shown(name)} (lines "
            f"{', '.join(map(str, at))}): a motion binds the first by name, and a joint "
            "map cannot name them" for name, at in lines.items() if len(at) > 1]


def _read_motion(path, hierarchy: Hierarchy, data: bytes, start: int, line: int) -> Bvh:
    """The Frames and Frame Time lines from byte ``start`` (line ``line``), then the rows."""
    declared, start, line = _header_line(path, data, start, line, FRAMES_LINE,
                                         "'Frames: N' after MOTION")
    if not (declared.isascii() and declared.isdigit()):
        raise FormatError(path, f"Frames: {shown(declared)} is not a whole number of frames",
                          line=line - 1)
    # Only compared with the rows: a huge count allocates nothing (int() of thousands of
    # digits would refuse, so those are capped).
    frames_declared = int(declared) if len(declared) <= 18 else 10 ** 18
    frame_time_text, start, line = _header_line(path, data, start, line, FRAME_TIME_LINE,
                                                "'Frame Time: SECONDS' after the Frames line")
    frame_time = _frame_time(path, frame_time_text, line - 1)
    joints = hierarchy.joints
    width = sum(len(j.channels) for j in joints)
    motion = parse_rows(path, data[start:], width, line)
    notices = []
    if frames_declared != len(motion):
        notices.append(f"the Frames line says {declared[:40]} but {len(motion)} rows follow; using "
                       f"the {len(motion)} rows")
    notices += duplicate_names(joints)
    bvh = Bvh(names=tuple(j.name for j in joints),
              parents=np.array([j.parent for j in joints], dtype=np.int64),
              offsets=np.array([j.offset for j in joints], dtype=np.float64).reshape(-1, 3),
              channels=tuple(j.channels for j in joints),
              end_sites=tuple(hierarchy.end_sites), frame_time=frame_time, motion=motion,
              frames_declared=frames_declared, lines=tuple(j.line for j in joints),
              notices=tuple(notices))
    check_reach(path, bvh)
    return bvh


def _header_line(path, data: bytes, start: int, line: int, pattern, what: str):
    """The value of the next non-blank line, which must match ``pattern``; returns it, the
    byte after that line and the number of the line after it."""
    while True:
        end = data.find(b"\n", start)
        end = len(data) if end < 0 else end
        text = _decode_line(path, data[start:end], line)
        if text.strip() or end >= len(data):
            break
        start, line = end + 1, line + 1
    match = pattern.fullmatch(text.strip())
    if match is None or not match[1]:
        got = shown(text.strip()) if text.strip() else "nothing"
        raise FormatError(path, f"expected {what}, got {got}", line=line)
    return match[1], end + 1, line + 1


def _decode_line(path, data: bytes, line: int) -> str:
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        raise FormatError(path, "not a text file (invalid UTF-8)", line=line) from None


def _frame_time(path, text: str, line: int) -> float:
    try:
        if not is_decimal(text):
            raise ValueError
        value = float(text)
    except ValueError:
        raise FormatError(path, f"Frame Time: {shown(text)} is not a number", line=line) from None
    if not (0 < value <= MAX_FRAME_TIME):
        raise FormatError(path, f"Frame Time: {shown(text)} must be above 0 seconds (and at most "
                          f"{MAX_FRAME_TIME:g})", line=line)
    return value


def parse_rows(path, body: bytes, width: int, line: int) -> np.ndarray:
    """The motion rows, (F, width) values; ``body`` starts at line ``line``; blank lines are
    skipped. Fast: numpy's C reader takes every row at once (and checks that the rows are
    of one length); only when it stops, or a value is out of bounds, does a slower pass
    go through the lines to name the first bad one."""
    values = _numbers(body)
    if values is None or values.shape[1] != width:
        values = _rows_one_by_one(path, body.split(b"\n"), width, line)
    bad = ~np.isfinite(values) | (np.abs(values) > MAX_COORDINATE)
    if bad.any():
        r, c = (int(x[0]) for x in np.nonzero(bad))
        number, tokens = _row_line(body.split(b"\n"), r, line)
        token = tokens[c].decode("ascii")
        problem = "is not a finite number" if not np.isfinite(values[r, c]) else \
            f"is beyond the limit of {MAX_COORDINATE:g} in magnitude"
        raise FormatError(path, f"{shown(token)} {problem} (row {r + 1} of MOTION, value "
                          f"{c + 1})", line=number)
    return values


def _numbers(body: bytes) -> np.ndarray | None:
    """(F, C) the rows' numbers as strtod reads them, or None where numpy's reader stops,
    where the rows differ in length, or where a byte is beyond ASCII or an underscore
    (numpy would split at a non-ASCII space and read ``1_0``: the slow pass refuses them).
    Read from the bytes as a file (a third faster than from a list of lines); it ends rows
    at LF and CRLF alike, and stops at a lone CR, as the slow pass refuses one."""
    if not body.isascii() or b"_" in body:
        return None
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)      # "input contained no data"
            values = np.loadtxt(io.BytesIO(body), dtype=np.float64, comments=None, ndmin=2)
    except ValueError:
        return None
    return values if len(values) else np.zeros((0, 0))


def _rows_one_by_one(path, lines: list[bytes], width: int, line: int) -> np.ndarray:
    """The rows read token by token (the slow pass): the first row of the wrong length or
    token that is not a number (strtod's decimal syntax) is an error at its line."""
    rows = []
    for number, raw in enumerate(lines, start=line):
        tokens = raw.split()
        if not tokens:
            continue
        if len(tokens) != width:
            raise FormatError(path, f"row {len(rows) + 1} of MOTION has {len(tokens)} values; "
                              f"the HIERARCHY's channels need {width}", line=number)
        row = []
        for token in tokens:
            text = token.decode("utf-8", "replace")
            try:
                if not is_decimal(text):
                    raise ValueError
                row.append(float(text))
            except ValueError:
                raise FormatError(path, f"{shown(text)} is not a number", line=number) from None
        rows.append(row)
    return np.array(rows, dtype=np.float64).reshape(len(rows), width)


def _row_line(lines: list[bytes], row: int, line: int) -> tuple[int, list[bytes]]:
    """The line number and the tokens of row ``row`` (0-based, blank lines skipped)."""
    seen = -1
    for number, raw in enumerate(lines, start=line):
        tokens = raw.split()
        if tokens:
            seen += 1
            if seen == row:
                return number, tokens
    raise IndexError(row)


def translated_joints(bvh: Bvh) -> list[int]:
    """The joints with position channels."""
    return [j for j, c in enumerate(bvh.channels) if any(n.endswith("position") for n in c)]


def joint_translations(bvh: Bvh, joints=None) -> np.ndarray:
    """(F, K, 3) the translation from its parent of each of ``joints`` (all by default) in
    every frame, as Blender reads it: a joint with position channels takes them in place
    of its OFFSET (a component without a channel is 0), the others their OFFSET."""
    joints = range(len(bvh.names)) if joints is None else joints
    result = np.empty((bvh.frame_count, len(joints), 3))
    columns = bvh.columns
    for k, j in enumerate(joints):
        channels = bvh.channels[j]
        axes = [(i, "XYZ".index(c[0])) for i, c in enumerate(channels) if c.endswith("position")]
        if not axes:
            result[:, k] = bvh.offsets[j]
            continue
        result[:, k] = 0.0
        for i, axis in axes:
            result[:, k, axis] = bvh.motion[:, columns[j] + i]
    return result


def check_reach(path, bvh: Bvh) -> None:
    """Refuse joints that can stand beyond MAX_COORDINATE: the longest translation of each
    joint over the motion, added down its chain, must stay within it."""
    longest = np.linalg.norm(bvh.offsets, axis=1)
    moved = translated_joints(bvh)
    if moved and bvh.frame_count:
        translations = joint_translations(bvh, moved)
        lengths = np.sqrt(np.einsum("fji,fji->fj", translations, translations)).max(axis=0)
        longest[moved] = np.maximum(longest[moved], lengths)
    reach = longest.copy()
    for j, parent in enumerate(bvh.parents):       # parents come first: one pass
        if parent >= 0:
            reach[j] += reach[parent]
    beyond = np.flatnonzero(reach > MAX_COORDINATE)
    if beyond.size:
        j = int(beyond[0])
        raise FormatError(path, f"joint {bvh.names[j]!r} can stand {reach[j]:.3g} from the "
                          "origin (its translations down the chain add up to that), beyond the "
                          f"limit of {MAX_COORDINATE:g}",
                          line=bvh.lines[j] if bvh.lines else None)
