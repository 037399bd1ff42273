"""Numbered files published whole or not at all: what a PNG sequence and a dataset share.

A sequence is a name pattern with one frame number (``frame_%04d.png``) and its
companions (``frame_%04d_depth.npy``, ...), in one folder or in a ``view<i>/`` folder per
view. Files are staged in a hidden folder beside them. At close every final name is
checked first (no folder in the way, the folder writable); then each earlier file under a
name of this run, and each file of an earlier, longer run under the same patterns, is
moved aside into the staging folder and the new files moved in, view 0's last, and frame
0 last of each view (where frame 0 is in place the whole sequence is: a batch's resume
looks at it). A folder that does not exist yet (its parent does) is staged whole and
renamed into place, and so is a view folder that does not exist yet. If a rename still
fails, every move is undone: the folder holds the earlier sequence or the new one, never
a mix; should an earlier file itself not go back, the message says where it was kept.
"""

from __future__ import annotations

import contextlib
import os
import re
import shutil
import stat
from pathlib import Path

from .. import stopping
from ..errors import SkinrenderError
from .atomic import cannot_write, temporary_folder_beside
from .background import Worker

FRAME_PATTERN = re.compile(r"%(0\d+)?d")   # %d or %0Nd: the frame number in a file name
EARLIER = "earlier"                        # in the staging folder: the files replaced


def sequence_pattern(target: str | os.PathLike) -> Path:
    """The file names of a PNG sequence: ``frame_%04d.png`` in a folder (one there, or a
    new one), or the ``%d`` pattern given."""
    target = Path(target)
    if target.is_dir() or not FRAME_PATTERN.search(target.name):
        return target / "frame_%04d.png"
    return target


def write_staged(job) -> None:
    """Write one frame's staged files: (writer, staged path, final path) each; a failure
    is named as it would be, in the final folder."""
    for write, staged, final in job:
        try:
            write(staged)
        except OSError as e:
            raise cannot_write(final, e) from None


def companion(name_pattern: str, suffix: str) -> str:
    """The pattern of a frame's companion file: ``frame_%04d.png`` -> ``frame_%04d`` +
    ``suffix``."""
    return name_pattern[:-len(".png")] + suffix


class StagedSequence:
    """A sequence's files staged and published whole (see the module docstring).

    target: a folder (``frame_%04d.png`` in it) or a ``%d`` pattern ending ``.png``;
    companions: suffixes of the files beside each frame (``_depth.npy``); by_view: view
    i's files in ``view<i>/``. Subclasses stage files with :meth:`stage` and may publish
    more files after the sequence (``_last``: the JSON files of a dataset).
    """

    WHAT = "files"       # what the message says is back in place after a failed publish

    def __init__(self, target: str | os.PathLike, companions=(), by_view: bool = False):
        pattern = sequence_pattern(target)
        self.folder, self.name_pattern = pattern.parent, pattern.name
        self.new_folder = not self.folder.is_dir()     # staged whole, placed by one rename
        self.by_view = by_view
        self.patterns = [self.name_pattern, *(companion(self.name_pattern, suffix)
                                              for suffix in companions)]
        self._views: list[ViewFiles] = []
        self._worker = None
        self._staging = (temporary_folder_beside(self.folder, private=False) if self.new_folder
                         else temporary_folder_beside(pattern))

    def stage(self, view: int, writers) -> list[str]:
        """Stage the next frame of ``view``: ``writers``, one per pattern, each called with
        the staged path to write, in a background thread (encoding and writing overlap
        the next frame's rendering; a short queue keeps memory flat). Returns the frame's
        names; a folder in the way of one fails now, a failed write (one line) at the
        next frame or at close."""
        if self._worker is not None:
            self._worker.raise_failure()
        files = self._view(view if self.by_view else 0)
        names = files.next_names()
        if self._worker is None:
            self._worker = Worker(write_staged, f"{type(self).__name__}-staging",
                                  self.QUEUE_FRAMES)
        self._worker.put([(write, files.staging / name, files.folder / name)
                          for write, name in zip(writers, names)])
        files.added(names)
        return names

    QUEUE_FRAMES = 3

    def _view(self, v: int) -> "ViewFiles":
        while len(self._views) <= v:
            i = len(self._views)
            if self.by_view:
                files = ViewFiles(self.folder / f"view{i}", self._staging / f"view{i}",
                                  self.patterns)
            else:
                files = ViewFiles(self.folder, self._staging, self.patterns)
            self._views.append(files)
        return self._views[v]

    def _last(self) -> list:
        """The files that go in place after the sequence, each with ``path``, ``publish()``
        (an OSError is undone with the rest) and ``discard()`` (drop its temporary)."""
        return []

    def _discard_last(self) -> None:
        for file in self._last():
            file.discard()

    def _before_publishing(self) -> None:
        """Complete what goes in place last (the files staged are all written by now)."""

    def close(self) -> None:
        """Publish everything in place of the earlier sequence."""
        if self._worker is not None:
            self._worker.finish()
        self._before_publishing()
        stale = [files.check() for files in self._views]
        done, current = [], None
        with stopping.publishing():       # one output: all in place, or none of it
            stopping.mark_written()
            try:
                if self.new_folder:
                    current = self.folder
                    done.append(PlacedFolder(self._staging, self.folder))
                views = [] if self.new_folder else reversed(list(zip(self._views, stale)))
                for files, earlier in views:
                    current = files.folder
                    if not files.folder.is_dir():
                        done.append(PlacedFolder(files.staging, files.folder))
                        continue
                    moves = SequenceMoves(files.folder, files.staging)
                    done.append(moves)
                    moves.move_in(files.names, earlier)
                for file in self._last():
                    current = file.path
                    file.publish()
            except OSError as e:
                self._undo(done, current, e)
        shutil.rmtree(self._staging, ignore_errors=True)

    def abort(self) -> None:
        if self._worker is not None:
            self._worker.abort()
        self._discard_last()
        if self._staging is not None:
            shutil.rmtree(self._staging, ignore_errors=True)

    def _undo(self, done: list, current: Path, error: OSError):
        where = current
        if done and isinstance(done[-1], SequenceMoves) and current == done[-1].folder:
            where = current / done[-1].current
        message = f"{where}: cannot write: {error.strerror or error}"
        failed = [(step, step.undo()) for step in reversed(done)]
        failed = [(step, names) for step, names in failed if names]
        self._discard_last()
        if not failed:
            shutil.rmtree(self._staging, ignore_errors=True)
            raise SkinrenderError(f"{message} (the earlier {self.WHAT} are back in "
                                  "place)") from None
        staging = self._staging
        kept, self._staging = keep_staging(staging), None      # abort() must not remove it
        lost = ", ".join(os.path.relpath(step.folder / name, self.folder)
                         for step, names in failed for name in names)
        places = sorted({str(kept / step.earlier.relative_to(staging)) for step, _ in failed
                         if isinstance(step, SequenceMoves)} or {str(kept)})
        raise SkinrenderError(f"{message}; could not restore {lost}: the earlier files are "
                              f"in {', '.join(places)}") from None


class ViewFiles:
    """One view's numbered files: final folder, staging folder, name patterns, and the
    names staged so far."""

    def __init__(self, folder: Path, staging: Path, patterns: list[str]):
        self.folder, self.staging, self.patterns = folder, staging, patterns
        self.count = 0
        self.names: list[str] = []
        if os.path.lexists(folder) and not folder.is_dir():
            raise cannot_write(folder, NotADirectoryError(20, os.strerror(20)))
        try:
            staging.mkdir(exist_ok=True)
        except OSError as e:
            raise cannot_write(folder, e) from None

    def next_names(self) -> list[str]:
        """The next frame's names, one per pattern; a folder in the way fails now."""
        names = [pattern % self.count for pattern in self.patterns]
        if self.folder.is_dir():
            for name in names:
                check_replaceable(self.folder / name)
        return names

    def added(self, names: list[str]) -> None:
        self.names += names
        self.count += 1

    def check(self) -> list[Path]:
        """Before publishing: every final name replaceable and the folder writable (or,
        for a new view folder, nothing in its way); returns the earlier files to remove."""
        if not self.folder.is_dir():
            if os.path.lexists(self.folder):
                raise cannot_write(self.folder, NotADirectoryError(20, os.strerror(20)))
            return []
        for name in self.names:
            check_replaceable(self.folder / name)
        if not os.access(self.folder, os.W_OK | os.X_OK):
            raise cannot_write(self.folder, PermissionError(13, os.strerror(13)))
        return [path for pattern in self.patterns
                for path in earlier_files(self.folder, pattern, self.count)]


class PlacedFolder:
    """A new folder moved in whole, so that it can be moved back."""

    def __init__(self, staging: Path, folder: Path):
        self.staging, self.folder, self.current = staging, folder, folder.name
        os.rename(staging, folder)

    def undo(self) -> list[str]:
        try:
            os.rename(self.folder, self.staging)
        except OSError:
            return [self.folder.name]
        return []


class SequenceMoves:
    """The renames that publish one folder's files, recorded so that they can be undone."""

    def __init__(self, folder: Path, staging: Path):
        self.folder, self.staging = folder, staging
        self.earlier = staging / EARLIER
        self.current = ""
        self._done: list[tuple[str, bool, bool]] = []   # (name, moved aside, new placed)

    def replace(self, name: str) -> None:
        """Move the earlier ``name`` (if any) aside, then the staged one into place."""
        self.current = name
        aside = self._move_aside(name)
        self._done.append((name, aside, False))
        os.rename(self.staging / name, self.folder / name)
        self._done[-1] = (name, aside, True)

    def move_in(self, names: list[str], earlier: list[Path]) -> None:
        """Replace the earlier sequence by ``names``, removing the ``earlier`` files past
        it; the first name (frame 0) last, so that where it is in place the whole
        sequence is."""
        for name in names[1:]:
            self.replace(name)
        for path in earlier:
            self.remove(path.name)
        if names:
            self.replace(names[0])

    def remove(self, name: str) -> None:
        """Move an earlier file past this run's last aside (deleted with the staging)."""
        self.current = name
        self._done.append((name, self._move_aside(name), False))

    def undo(self) -> list[str]:
        """Put every earlier file back and take the new ones out; the names that failed."""
        failed = []
        for name, aside, placed in reversed(self._done):
            try:
                if aside:
                    os.rename(self.earlier / name, self.folder / name)
                elif placed:
                    os.unlink(self.folder / name)
            except OSError:
                failed.append(name)
        return failed

    def _move_aside(self, name: str) -> bool:
        if not os.path.lexists(self.folder / name):
            return False
        self.earlier.mkdir(exist_ok=True)
        os.rename(self.folder / name, self.earlier / name)
        return True


def keep_staging(staging: Path) -> Path:
    """Rename a staging folder that holds earlier files which could not go back, out of
    reach of stale-file cleanup (``.kept`` for ``.tmp``); its name after that."""
    with contextlib.suppress(OSError):
        staging = staging.rename(staging.with_name(staging.name[:-len(".tmp")] + ".kept"))
    return staging


def earlier_files(folder: Path, name_pattern: str, count: int) -> list[Path]:
    """Files in ``folder`` that ``name_pattern`` names with a frame number of ``count`` or
    more (those of an earlier, longer run)."""
    head, tail = FRAME_PATTERN.split(name_pattern, maxsplit=1)[::2]
    width = FRAME_PATTERN.search(name_pattern)[1]
    # What "%0Nd" % k can give: N digits, or more without a leading zero.
    digits = rf"\d{{{int(width)}}}|[1-9]\d{{{int(width)},}}" if width else r"0|[1-9]\d*"
    numbered = re.compile(re.escape(head) + f"({digits})" + re.escape(tail))
    found = []
    for path in folder.iterdir():
        match = numbered.fullmatch(path.name)
        if match and int(match[1]) >= count and path.is_file():
            found.append(path)
    return found


def check_replaceable(path: Path) -> None:
    """A frame may replace a file or a link, not a folder."""
    with contextlib.suppress(FileNotFoundError):
        if stat.S_ISDIR(os.lstat(path).st_mode):
            raise cannot_write(path, IsADirectoryError(21, os.strerror(21)))
