"""A BVH file's HIERARCHY: its tokens, each with its line, parsed into joints and End
Sites with an explicit stack (no recursion, however deep), every error at its line.

The grammar: ``HIERARCHY``, then one or more ``ROOT NAME { OFFSET x y z CHANNELS n
c1 .. cn <JOINT NAME {...} | End Site {...}>* }``; an End Site holds an OFFSET only. A
name is the rest of its line, exactly as written (any punctuation); a ``{`` may end that
line or stand on the next. OFFSET and CHANNELS take their values on their own line, in
that order, before any child; channel names are read in any case, each at most once.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from ..errors import FormatError
from ._text import MAX_COORDINATE, is_decimal, shown

CHANNELS = ("Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation")
CANONICAL = {name.lower(): name for name in CHANNELS}
CHANNEL_LIST = ", ".join(CHANNELS)
MAX_CHANNELS = 6
# Deeper nesting is no skeleton; forward kinematics takes one step per level.
MAX_DEPTH = 1000
TOKEN = re.compile(r"[^ \t\n\v\f\r]+")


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
            what = "End Site" if kind == "end" else repr(self.joints[j].name)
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
