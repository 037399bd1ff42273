"""What an output writes, as the filesystem sees it: whether two outputs can write one
file, and whether an output would write over a file that a model was read from.

An output is a tuple of entries: a :class:`File` (a GIF, a video, a .png or .obj, a
.glb, a .gltf and its .bin, an annotations JSON, a report) or a :class:`Sequence` (a
folder and a name pattern with one frame number, ``%d`` or ``%0Nd``: PNG frames and the
depth and mask files beside them, in one folder or in each view's). A sequence stands
for every name its pattern gives for any frame number, not only those of one run: a PNG
writer also removes the frames of an earlier, longer run under its pattern.

Where a file lands is its folder's real path (links followed) joined with its name; a
link in the file's own place is replaced by the output, not followed. Two outputs clash
when they can write a file at the same place: the same file twice, a file whose name one
of the other's patterns gives in the same folder, or two patterns of one folder that
give one name for some frame numbers (``frame_%04d.png`` and ``frame_%d.png`` both give
``frame_1000.png``). An output is a model's input when a file it writes, or (for a
sequence) a file in its folder that its pattern names, is the same file (device and
inode, links followed) as one the model was read from, or lands where one of them lies.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

from .sequence import FRAME_PATTERN, companion, sequence_pattern
from .stores import is_url

OUT = "OUT"                  # the parameter an entry comes from, for messages


@dataclass(frozen=True)
class File:
    """One file an output writes: its path as given, and the option that names it."""

    path: str
    option: str = OUT

    @cached_property
    def place(self) -> str:
        """Where it lands (see :func:`landing`), taken once."""
        return landing(self.path)


@dataclass(frozen=True)
class Sequence:
    """Numbered files: ``folder/name`` with one frame number in the name, as given, and
    the option that names it."""

    pattern: str
    option: str = OUT

    @property
    def folder(self) -> str:
        return os.path.dirname(self.pattern) or "."

    @property
    def name(self) -> str:
        return os.path.basename(self.pattern)

    @cached_property
    def place(self) -> str:
        """The real path of the folder, taken once (a URL's folder as it is)."""
        return self.folder if is_url(self.folder) else os.path.realpath(self.folder)


def landing(path: str | os.PathLike) -> str:
    """Where a file written at ``path`` lands: its folder's real path and its name (a URL:
    itself)."""
    if is_url(path):
        return path
    path = os.path.abspath(path)
    return os.path.join(os.path.realpath(os.path.dirname(path)), os.path.basename(path))


def file_writes(path: str | os.PathLike, option: str = OUT) -> tuple[File, ...]:
    return (File(os.fspath(path), option),)


def gltf_writes(path: str | os.PathLike) -> tuple[File, ...]:
    """A .glb, or a .gltf and the .bin beside it (:func:`..export.files.bin_path`)."""
    path = Path(path)
    if path.suffix.lower() != ".gltf":
        return file_writes(path)
    return file_writes(path) + file_writes(path.with_suffix(".bin"))


def frame_writes(target: str | os.PathLike, views: int | None = None, depth: bool = False,
                 mask: bool = False, annotations: str | os.PathLike | None = None,
                 companions=None, coco: str | os.PathLike | None = None
                 ) -> tuple[File | Sequence, ...]:
    """What walk and play write to ``target``: a GIF or video file, or PNG frames (a
    folder's ``frame_%04d.png`` or the pattern given) with their depth and mask files
    (or the ``companions`` suffixes given), in the pattern's folder or, with ``views``
    (--views K), in its view0/ .. view<K-1>/; and the annotations and COCO files."""
    from .dataset import DEPTH_SUFFIX, MASK_SUFFIX

    target = Path(target)
    if target.suffix.lower() in (".gif", ".mp4", ".webm"):
        return file_writes(target)
    pattern = sequence_pattern(target)
    if companions is None:
        companions = [DEPTH_SUFFIX] * depth + [MASK_SUFFIX] * mask
    names = [pattern.name, *(companion(pattern.name, suffix) for suffix in companions)]
    folders = [pattern.parent] if views is None else \
        [pattern.parent / f"view{i}" for i in range(views)]
    entries: list[File | Sequence] = [Sequence(os.fspath(folder / name))
                                      for folder in folders for name in names]
    if annotations is not None:
        entries += file_writes(annotations, "'--annotations'")
    if coco is not None:
        entries += file_writes(coco, "'--coco'")
    return tuple(entries)


# ---- clashes between outputs

def clash(first, second) -> tuple[object, object, str] | None:
    """(an entry of ``first``, one of ``second``, the path of a file both can write), or
    None when they write apart."""
    for a in first:
        for b in second:
            both = meeting(a, b)
            if both is not None:
                return a, b, both
    return None


def meeting(a: File | Sequence, b: File | Sequence) -> str | None:
    """A path that both entries can write, or None."""
    if isinstance(a, File) and isinstance(b, File):
        return a.place if a.place == b.place else None
    if isinstance(a, File) or isinstance(b, File):
        file, sequence = (a, b) if isinstance(a, File) else (b, a)
        folder, name = os.path.split(file.place)
        if folder == sequence.place and names_match(sequence.name, name):
            return file.place
        return None
    if a.place != b.place:
        return None
    name = common_name(a.name, b.name)
    return None if name is None else os.path.join(a.place, name)


class Outputs:
    """The outputs of many jobs, indexed by folder (and a folder's files by name):
    :meth:`add` says which earlier one a new output clashes with, as :func:`clash`
    would, without comparing every pair."""

    def __init__(self):
        self._files: dict[str, dict[str, tuple]] = {}      # folder -> name -> (entry, owner)
        self._sequences: dict[str, list[tuple]] = {}       # folder -> [(entry, owner)]

    def add(self, entries, owner) -> tuple[object, object, str, object] | None:
        """(the new entry, the earlier entry, the file both write, the earlier owner), or
        None, and then ``entries`` are added as ``owner``'s."""
        for entry in entries:
            found = self._meeting(entry)
            if found is not None:
                return (entry, *found)
        for entry in entries:
            if isinstance(entry, File):
                folder, name = os.path.split(entry.place)
                self._files.setdefault(folder, {}).setdefault(name, (entry, owner))
            else:
                self._sequences.setdefault(entry.place, []).append((entry, owner))
        return None

    def _meeting(self, entry) -> tuple[object, str, object] | None:
        if isinstance(entry, File):
            folder, name = os.path.split(entry.place)
            same = self._files.get(folder, {}).get(name)
            if same is not None:
                return same[0], entry.place, same[1]
            candidates = self._sequences.get(folder, ())
        else:
            candidates = [*self._files.get(entry.place, {}).values(),
                          *self._sequences.get(entry.place, ())]
        for earlier, who in candidates:
            both = meeting(entry, earlier)
            if both is not None:
                return earlier, both, who
        return None


# ---- frame-number patterns

def split_pattern(name_pattern: str) -> tuple[str, int, str]:
    """``walk_%03d.png`` -> ("walk_", 3, ".png"): the text before the frame number, its
    width (0 for %d) and the text after."""
    match = FRAME_PATTERN.search(name_pattern)
    width = int(match[1]) if match[1] else 0
    return name_pattern[:match.start()], width, name_pattern[match.end():]


def number_regex(width: int) -> str:
    """What ``"%0{width}d" % k`` gives for k >= 0: ``width`` digits, or more without a
    leading zero (for %d, a single digit or more without one)."""
    width = max(width, 1)
    return rf"[0-9]{{{width}}}|[1-9][0-9]{{{width},}}"


def names_match(name_pattern: str, name: str) -> bool:
    """Does ``name_pattern`` give ``name`` for some frame number?"""
    head, width, tail = split_pattern(name_pattern)
    return re.fullmatch(re.escape(head) + f"(?:{number_regex(width)})" + re.escape(tail),
                        name, re.DOTALL) is not None


def common_name(first: str, second: str) -> str | None:
    """A name that both patterns give for some frame numbers (the shortest), or None.

    Exact, by the length of the name: at each length each pattern fixes every position
    to its text's character, any digit, or a digit but 0 (a number's first, when it is
    wider than the pattern's width); the two meet when every position allows a common
    character. Past the patterns' texts and widths, a longer name only adds digits that
    both allow, so the lengths up to that bound decide.
    """
    a, b = split_pattern(first), split_pattern(second)
    shortest = max(_fixed(a), _fixed(b))
    bound = shortest + sum(len(p[0]) + len(p[2]) + p[1] for p in (a, b)) + 2
    for length in range(shortest, bound + 1):
        left, right = _positions(a, length), _positions(b, length)
        name = []
        for x, y in zip(left, right):
            c = _meet(x, y)
            if c is None:
                break
            name.append(c)
        else:
            return "".join(name)
    return None


DIGIT, NONZERO = "\0digit", "\0nonzero"       # position classes (no name holds a NUL)


def _fixed(pattern: tuple[str, int, str]) -> int:
    head, width, tail = pattern
    return len(head) + max(width, 1) + len(tail)


def _positions(pattern: tuple[str, int, str], length: int) -> list[str]:
    """Each position of a name of ``length`` characters: a character, DIGIT or NONZERO."""
    head, width, tail = pattern
    digits = length - len(head) - len(tail)
    width = max(width, 1)
    if digits == width:
        number = [DIGIT] * digits
    else:                                     # wider than the width: no leading zero
        number = [NONZERO] + [DIGIT] * (digits - 1)
    return [*head, *number, *tail]


def _meet(x: str, y: str) -> str | None:
    """A character both positions allow, or None."""
    classes = {DIGIT: "0123456789", NONZERO: "123456789"}
    allowed = set(classes.get(x, x)) & set(classes.get(y, y))
    return min(allowed) if allowed else None


# ---- outputs over inputs

def input_clash(entries, inputs) -> tuple[object, str, object] | None:
    """(the entry, the path it would write, the input) for the first file an output
    would write over that is one of ``inputs`` (paths of files read, such as a Model's
    ``inputs``), or None."""
    found = Inputs([(read, None) for read in inputs]).find(entries)
    return None if found is None else found[:3]


class Inputs:
    """Files that outputs must not write over, each with its owner (a job's line, say),
    indexed by identity (device and inode) and by place."""

    def __init__(self, owned):
        self._identities, self._places = {}, {}
        self._listings: dict[str, list[str]] = {}      # a folder's names, listed once
        for read, owner in owned:
            key = _identity(read)
            if key is not None:
                self._identities.setdefault(key, (read, owner))
            self._places.setdefault(landing(read), (read, owner))

    def find(self, entries) -> tuple[object, str, object, object] | None:
        """(the entry, the path it would write, the input, its owner), or None."""
        for entry in entries:
            for path in self._written_paths(entry):
                key = _identity(path)
                found = self._identities.get(key) if key is not None else None
                found = found or self._places.get(landing(path))
                if found is not None:
                    return entry, path, *found
        return None

    def _written_paths(self, entry) -> list[str]:
        """The paths an entry writes over now: a file's; for a sequence, the files in
        its folder that its pattern names (a frame replaces one, a longer earlier run's
        go)."""
        if isinstance(entry, File):
            return [entry.path]
        names = self._listings.get(entry.place)
        if names is None:
            try:
                names = sorted(os.listdir(entry.folder))
            except OSError:
                names = []             # a new folder: nothing in it to write over
            self._listings[entry.place] = names
        return [os.path.join(entry.folder, name) for name in names
                if names_match(entry.name, name)]


def _identity(path) -> tuple[int, int] | None:
    try:
        info = os.stat(path)
    except (OSError, ValueError):
        return None
    return info.st_dev, info.st_ino


