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
magnitude. Everything else is a FormatError naming the line.

The HIERARCHY is tokenized with a line number kept for every token; the MOTION rows are
parsed in bulk by numpy, their row lengths counted from the token boundaries, and only
when a value is wrong does a slower pass look for the first bad token.
"""

from __future__ import annotations

import os
import re
import warnings
from dataclasses import dataclass, field

import numpy as np

from ..errors import FormatError
from ._text import MAX_COORDINATE, decode_text, is_decimal, read_bytes, shown, write_atomic_bytes

CHANNELS = ("Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation")
CANONICAL = {name.lower(): name for name in CHANNELS}
MAX_CHANNELS = 6
# Deeper nesting is no skeleton; forward kinematics takes one step per level.
MAX_DEPTH = 1000
# A frame lasting more than a day is no motion capture; it also keeps k x Frame Time finite.
MAX_FRAME_TIME = 86400.0
ASCII_SPACE = re.compile(r"[ \t\n\v\f\r]+")
TOKEN = re.compile(r"[^ \t\n\v\f\r]+")
MOTION_LINE = re.compile(rb"(?im)^[ \t\v\f]*motion(?=[ \t\v\f]|$)")
FRAMES_LINE = re.compile(r"(?i)frames\s*:\s*(\S*)\s*")
FRAME_TIME_LINE = re.compile(r"(?i)frame\s+time\s*:\s*(\S*)\s*")
CHANNEL_LIST = ", ".join(CHANNELS)


@dataclass(frozen=True)
class Bvh:
    """A BVH file's content.

    names: J joint names (every ROOT and JOINT, in file order, exactly as written);
    parents: (J,) int64, -1 for a root, each parent before its children; offsets: (J, 3);
    channels: per joint, its channel names in file order (each one of CHANNELS);
    end_sites: per End Site, (joint index, (x, y, z) offset); frame_time: seconds;
    motion: (F, C) float64, one row per frame, C the number of all channels, joint by
    joint in file order; frames_declared: the count on the ``Frames:`` line (None when
    written, not read); lines: each joint's line in the file, for messages.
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
    notices: tuple[str, ...] = field(default=())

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


@dataclass
class _Joint:
    name: str
    parent: int
    line: int
    offset: tuple | None = None
    channels: tuple | None = None
    children: int = 0


class Hierarchy:
    """The HIERARCHY's tokens, parsed with an explicit stack (no recursion, however deep)."""

    def __init__(self, path):
        self.path = path
        self.joints: list[_Joint] = []
        self.end_sites: list[tuple[int, tuple[float, float, float]]] = []

    def error(self, problem: str, line: int) -> FormatError:
        return FormatError(self.path, problem, line=line)

    def parse(self, text: str) -> "Hierarchy":
        lines = text.split("\n")
        tokens = [(m.group(), number, m.end(), lines[number - 1])
                  for number, line in enumerate(lines, start=1) for m in TOKEN.finditer(line)]
        if not tokens or tokens[0][0].upper() != "HIERARCHY":
            first = tokens[0] if tokens else ("", 1, 0, "")
            raise self.error("not a BVH file: it starts with "
                             f"{shown(first[0]) if first[0] else 'nothing'}, not HIERARCHY",
                             first[1])
        stack: list[tuple[str, int, int]] = []      # (kind, joint index or -1, line)
        i = 1
        while i < len(tokens):
            word, line, end, text_line = tokens[i]
            key = word.upper()
            same_line = self._rest_of_line(tokens, i)
            if key in ("ROOT", "JOINT"):
                i = self._open_joint(tokens, i, key, stack, text_line[end:])
                continue
            if key == "END":
                i = self._open_end_site(tokens, i, stack)
                continue
            if key == "OFFSET":
                self._offset(stack, line, tokens[i + 1:same_line])
            elif key == "CHANNELS":
                self._channels(stack, line, tokens[i + 1:same_line])
            elif word == "}":
                self._close(stack, line)
                same_line = i + 1
            elif word == "{":
                raise self.error("'{' without a ROOT, JOINT or End Site before it", line)
            elif key == "HIERARCHY":
                raise self.error("a second HIERARCHY", line)
            else:
                raise self.error(f"unexpected {shown(word)} (expected ROOT, JOINT, End Site, "
                                 "OFFSET, CHANNELS or '}')", line)
            i = same_line
        if stack:
            kind, j, line = stack[-1]
            what = "End Site" if kind == "end" else f"JOINT {self.joints[j].name!r}"
            missing = len(stack)
            raise self.error(f"{what} (line {line}) is not closed: {missing} '}}' "
                             f"missing before MOTION", len(lines))
        if not self.joints:
            raise self.error("no ROOT in the HIERARCHY", len(lines))
        return self

    @staticmethod
    def _rest_of_line(tokens, i: int) -> int:
        """The index of the first token after token i that is on another line."""
        line = tokens[i][1]
        j = i + 1
        while j < len(tokens) and tokens[j][1] == line:
            j += 1
        return j

    def _expect_brace(self, tokens, i: int, what: str, line: int) -> int:
        if i >= len(tokens) or tokens[i][0] != "{":
            got = f"got {shown(tokens[i][0])}" if i < len(tokens) else "got MOTION"
            raise self.error(f"expected '{{' after {what}, {got}",
                             tokens[i][1] if i < len(tokens) else line)
        return i + 1

    def _open_joint(self, tokens, i: int, key: str, stack, after_keyword: str) -> int:
        word, line = tokens[i][0], tokens[i][1]
        if key == "ROOT" and stack:
            raise self.error("ROOT inside another joint (a ROOT starts a skeleton at the top "
                             "level; use JOINT)", line)
        if key == "JOINT" and not stack:
            raise self.error("JOINT outside any ROOT", line)
        parent = self._parent_joint(stack, line, word)
        name = after_keyword.strip()
        last = self._rest_of_line(tokens, i)
        brace_on_line = last - 1 > i and tokens[last - 1][0] == "{"
        if brace_on_line:
            name = name[:-1].rstrip()
        if not name:
            raise self.error(f"{word} without a name", line)
        if len(stack) >= MAX_DEPTH:
            raise self.error(f"joints nested deeper than {MAX_DEPTH} levels", line)
        i = last if brace_on_line else self._expect_brace(tokens, last, f"{word} {name!r}", line)
        if parent >= 0:
            self.joints[parent].children += 1
        self.joints.append(_Joint(name, parent, line))
        stack.append(("joint", len(self.joints) - 1, line))
        return i

    def _parent_joint(self, stack, line: int, word: str) -> int:
        """The joint a new block opens in (-1 at the top level), which must have its OFFSET
        and CHANNELS before its children."""
        if not stack:
            return -1
        kind, j, _ = stack[-1]
        if kind == "end":
            raise self.error(f"{word} inside an End Site (an End Site is a bone's tip: it "
                             "holds an OFFSET only)", line)
        joint = self.joints[j]
        for part, value in (("OFFSET", joint.offset), ("CHANNELS", joint.channels)):
            if value is None:
                raise self.error(f"{word} before the {part} of {joint.name!r} (a joint's "
                                 "OFFSET and CHANNELS come before its children)", line)
        return j

    def _open_end_site(self, tokens, i: int, stack) -> int:
        line = tokens[i][1]
        if i + 1 >= len(tokens) or tokens[i + 1][0].upper() != "SITE" or tokens[i + 1][1] != line:
            raise self.error("'End' without 'Site' (an End Site block is 'End Site')", line)
        if not stack:
            raise self.error("End Site outside any joint", line)
        parent = self._parent_joint(stack, line, "End Site")
        last = self._rest_of_line(tokens, i)
        if last - 1 > i + 1 and tokens[last - 1][0] == "{":
            i = last                      # a name after End Site is ignored, as Blender does
        else:
            i = self._expect_brace(tokens, last, "End Site", line)
        self.joints[parent].children += 1
        self.end_sites.append((parent, None))
        stack.append(("end", len(self.end_sites) - 1, line))
        return i

    def _offset(self, stack, line: int, values) -> None:
        if not stack:
            raise self.error("OFFSET outside any joint", line)
        kind, j, _ = stack[-1]
        if len(values) != 3:
            raise self.error(f"OFFSET needs 3 numbers (x y z) on its line, got {len(values)}",
                             line)
        offset = tuple(self._number(token, line, "OFFSET") for token, *_ in values)
        if kind == "end":
            if self.end_sites[j][1] is not None:
                raise self.error("a second OFFSET in one End Site", line)
            self.end_sites[j] = (self.end_sites[j][0], offset)
            return
        joint = self.joints[j]
        if joint.offset is not None:
            raise self.error(f"a second OFFSET in {joint.name!r}", line)
        if joint.children:
            raise self.error(f"the OFFSET of {joint.name!r} after its children", line)
        joint.offset = offset

    def _channels(self, stack, line: int, values) -> None:
        if not stack:
            raise self.error("CHANNELS outside any joint", line)
        kind, j, _ = stack[-1]
        if kind == "end":
            raise self.error("CHANNELS in an End Site (an End Site has no motion)", line)
        joint = self.joints[j]
        if joint.channels is not None:
            raise self.error(f"a second CHANNELS in {joint.name!r}", line)
        if joint.offset is None:
            raise self.error(f"the CHANNELS of {joint.name!r} before its OFFSET", line)
        if not values:
            raise self.error("CHANNELS needs a count (0 to 6) and the channel names", line)
        count_text = values[0][0]
        if not (count_text.isascii() and count_text.isdigit()) or int(count_text) > MAX_CHANNELS:
            raise self.error(f"CHANNELS count {shown(count_text)} is not a whole number from 0 "
                             f"to {MAX_CHANNELS}", line)
        names = [token for token, *_ in values[1:]]
        if len(names) != int(count_text):
            raise self.error(f"CHANNELS {int(count_text)} lists {len(names)} channels on its "
                             "line", line)
        channels = []
        for name in names:
            canonical = CANONICAL.get(name.lower())
            if canonical is None:
                raise self.error(f"unknown channel {shown(name)} (BVH channels are "
                                 f"{CHANNEL_LIST})", line)
            if canonical in channels:
                raise self.error(f"channel {canonical} twice in {joint.name!r}", line)
            channels.append(canonical)
        joint.channels = tuple(channels)

    def _close(self, stack, line: int) -> None:
        if not stack:
            raise self.error("'}' without an open joint", line)
        kind, j, opened = stack.pop()
        if kind == "end":
            if self.end_sites[j][1] is None:
                raise self.error(f"End Site (line {opened}) ends without an OFFSET", line)
            return
        joint = self.joints[j]
        for part, value in (("OFFSET", joint.offset), ("CHANNELS", joint.channels)):
            if value is None:
                raise self.error(f"{joint.name!r} (line {opened}) ends without its {part}",
                                 line)

    def _number(self, token: str, line: int, what: str) -> float:
        try:
            if not is_decimal(token):
                raise ValueError
            value = float(token)
        except ValueError:
            raise self.error(f"{what}: {shown(token)} is not a number", line) from None
        if not np.isfinite(value) or abs(value) > MAX_COORDINATE:
            raise self.error(f"{what}: {shown(token)} is not a finite number of magnitude at "
                             f"most {MAX_COORDINATE:g}", line)
        return value


# --- the MOTION section --------------------------------------------------------------------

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
    motion, first_lines = parse_rows(path, data[start:], width, line)
    position_columns = _position_columns(joints)
    _check_magnitudes(path, motion, first_lines, position_columns)
    notices = []
    if frames_declared != len(motion):
        notices.append(f"the Frames line says {declared[:40]} but {len(motion)} rows follow; using "
                       f"the {len(motion)} rows")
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


def parse_rows(path, body: bytes, width: int, line: int) -> tuple[np.ndarray, np.ndarray]:
    """The motion rows: (F, width) values and (F,) the line of each row; ``body`` starts at
    line ``line``. Blank lines are skipped. Fast: numpy reads every number at once, and
    the row lengths come from the token boundaries; a bad value is looked for only when
    numpy stops."""
    u = np.frombuffer(body, dtype=np.uint8)
    space = (u == 32) | ((u >= 9) & (u <= 13))
    after_space = np.ones_like(space)
    after_space[1:] = space[:-1]
    starts = np.flatnonzero(~space & after_space)
    newlines = np.flatnonzero(u == 10)
    line_starts = np.concatenate([[0], newlines + 1])
    line_ends = np.concatenate([newlines, [len(u)]])
    first = np.searchsorted(starts, line_starts)
    counts = np.searchsorted(starts, line_ends) - first
    rows = np.flatnonzero(counts > 0)
    row_lines = line + rows
    wrong = np.flatnonzero(counts[rows] != width)
    if wrong.size:
        r = int(wrong[0])
        raise FormatError(path, f"row {r + 1} of MOTION has {int(counts[rows[r]])} values; the "
                          f"HIERARCHY's channels need {width}", line=int(row_lines[r]))
    values = _numbers(body, len(starts))
    if values is None:
        _first_bad_token(path, body, line)
        raise FormatError(path, "the MOTION rows could not be read as numbers", line=line)
    values = values.reshape(len(rows), width)
    bad = np.flatnonzero(~np.isfinite(values.reshape(-1)))
    if bad.size:
        r, c = divmod(int(bad[0]), width)
        token = _token_at(body, starts[first[rows[r]] + c])
        raise FormatError(path, f"{shown(token)} is not a finite number (row {r + 1} of MOTION, "
                          f"value {c + 1})", line=int(row_lines[r]))
    return values, row_lines


def _numbers(body: bytes, expected: int) -> np.ndarray | None:
    """All the numbers of ``body`` as strtod reads them, or None where numpy stops early
    or splits a token in two (``1-2``), or a token is not plain decimal (``1_0``)."""
    if b"_" in body:
        return None
    if not expected:
        return np.zeros(0)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            values = np.fromstring(body, dtype=np.float64, sep=" ")
    except (ValueError, DeprecationWarning):
        return None
    return values if len(values) == expected else None


def _first_bad_token(path, body: bytes, line: int) -> None:
    """Raise the error of the first token that is not a number (strtod's decimal syntax)."""
    for number, raw in enumerate(body.split(b"\n"), start=line):
        for token in raw.split():
            text = token.decode("utf-8", "replace")
            try:
                if not is_decimal(text):
                    raise ValueError
                float(text)
            except ValueError:
                raise FormatError(path, f"{shown(text)} is not a number", line=number) from None


def _token_at(body: bytes, start: int) -> str:
    match = re.compile(rb"[^ \t\n\v\f\r]+").match(body, int(start))
    return match.group().decode("utf-8", "replace")


def _position_columns(joints) -> np.ndarray:
    columns, base = [], 0
    for joint in joints:
        columns += [base + k for k, c in enumerate(joint.channels) if c.endswith("position")]
        base += len(joint.channels)
    return np.array(columns, dtype=np.int64)


def _check_magnitudes(path, motion: np.ndarray, lines: np.ndarray, positions) -> None:
    """Every value at most 1e12 in magnitude (positions and angles alike)."""
    if not motion.size:
        return
    beyond = np.abs(motion) > MAX_COORDINATE
    if beyond.any():
        r, c = (int(x[0]) for x in np.nonzero(beyond))
        raise FormatError(path, f"{motion[r, c]:g} is beyond the limit of {MAX_COORDINATE:g} "
                          f"in magnitude (row {r + 1} of MOTION, value {c + 1})",
                          line=int(lines[r]))


def joint_translations(bvh: Bvh) -> np.ndarray:
    """(F, J, 3) each joint's translation from its parent in every frame, as Blender reads
    it: a joint with position channels takes them in place of its OFFSET (a component
    without a channel is 0), the others their OFFSET."""
    frames, count = bvh.frame_count, len(bvh.names)
    result = np.broadcast_to(bvh.offsets, (frames, count, 3)).copy()
    columns = bvh.columns
    for j, channels in enumerate(bvh.channels):
        axes = [(k, "XYZ".index(c[0])) for k, c in enumerate(channels) if c.endswith("position")]
        if axes:
            result[:, j] = 0.0
            for k, axis in axes:
                result[:, j, axis] = bvh.motion[:, columns[j] + k]
    return result


def check_reach(path, bvh: Bvh) -> None:
    """Refuse joints that can stand beyond MAX_COORDINATE: the longest translation of each
    joint over the motion, added down its chain, must stay within it."""
    translations = joint_translations(bvh) if bvh.frame_count else bvh.offsets[None]
    longest = np.sqrt(np.einsum("fji,fji->fj", translations, translations)).max(axis=0)
    longest = np.maximum(longest, np.linalg.norm(bvh.offsets, axis=1))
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


# --- writing -------------------------------------------------------------------------------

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
