"""PNG output: numbered frame sequences, published whole or not at all, and single
images."""

from __future__ import annotations

import contextlib
import os
import re
import shutil
import stat
from pathlib import Path

import numpy as np

from .. import stopping
from ..errors import SkinrenderError
from .atomic import atomic_path, cannot_write, temporary_folder_beside

FRAME_PATTERN = re.compile(r"%(0\d+)?d")   # %d or %0Nd: the frame number in a file name
EARLIER = "earlier"                        # in the staging folder: the frames replaced


class PngWriter:
    """Numbered PNG frames: ``folder/frame_0000.png`` or a pattern such as ``walk_%03d.png``.

    Frames go to a hidden temporary folder beside them. At close every final name is
    checked first (no folder in the way, the folder writable); then each earlier file
    under a name of this run, and each frame of an earlier, longer run under the same
    pattern, is moved aside into the staging folder and the new frames moved in. If a
    rename still fails, every move is undone: the folder holds the earlier sequence or
    the new one, never a mix. A folder that does not exist yet (its parent does) is
    staged whole and renamed into place.
    """

    def __init__(self, pattern: str | os.PathLike):
        pattern = Path(pattern)
        self.folder, self.name_pattern = pattern.parent, pattern.name
        self.new_folder = not self.folder.is_dir()
        self._staging = (temporary_folder_beside(self.folder, private=False) if self.new_folder
                         else temporary_folder_beside(pattern))
        self._names: list[str] = []

    @classmethod
    def for_target(cls, target: str | os.PathLike) -> "PngWriter":
        return cls(sequence_pattern(target))

    def append(self, frame: np.ndarray) -> None:
        """Stage one (H, W, 3) uint8 frame; a folder in the way of its name fails now."""
        from PIL import Image

        name = self.name_pattern % len(self._names)
        check_replaceable(self.folder / name)
        try:
            Image.fromarray(frame).save(self._staging / name, format="PNG", compress_level=1)
        except OSError as e:
            raise cannot_write(self.folder / name, e) from None
        self._names.append(name)

    def close(self) -> None:
        """Publish the staged frames in place of the earlier sequence."""
        if self.new_folder:
            self._staging = place_folder(self._staging, self.folder)
            return
        stale = self._earlier_frames()
        for name in self._names:
            check_replaceable(self.folder / name)
        if not os.access(self.folder, os.W_OK | os.X_OK):
            raise cannot_write(self.folder, PermissionError(13, os.strerror(13)))
        moves = SequenceMoves(self.folder, self._staging)
        # The whole sequence is one output: refused if a stop came first, and once the
        # first file moves, finished whatever signal comes.
        with stopping.publishing():
            stopping.mark_written()
            try:
                moves.move_in(self._names, stale)
            except OSError as e:
                self._undo(moves, e)
        shutil.rmtree(self._staging, ignore_errors=True)

    def abort(self) -> None:
        if self._staging is not None:
            shutil.rmtree(self._staging, ignore_errors=True)

    def _undo(self, moves: "SequenceMoves", error: OSError):
        failed = moves.undo()
        message = f"{self.folder / moves.current}: cannot write: {error.strerror or error}"
        if not failed:
            shutil.rmtree(self._staging, ignore_errors=True)
            raise SkinrenderError(f"{message} (the earlier frames are back in place)") from None
        kept, self._staging = keep_staging(self._staging), None   # abort() must not remove it now
        raise SkinrenderError(f"{message}; could not restore {', '.join(failed)}: the "
                              f"earlier files are in {kept / EARLIER}") from None

    def _earlier_frames(self) -> list[Path]:
        return earlier_files(self.folder, self.name_pattern, len(self._names))


def sequence_pattern(target: str | os.PathLike) -> Path:
    """The file names of a PNG sequence: ``frame_%04d.png`` in a folder (one there, or a
    new one), or the ``%d`` pattern given."""
    target = Path(target)
    if target.is_dir() or not FRAME_PATTERN.search(target.name):
        return target / "frame_%04d.png"
    return target


def place_folder(staging: Path, folder: Path) -> None:
    """Publish a staged folder as the new ``folder`` in one rename; the staging is gone
    after, whether the rename succeeded or not."""
    with stopping.publishing():
        stopping.mark_written()
        try:
            os.rename(staging, folder)
        except OSError as e:
            shutil.rmtree(staging, ignore_errors=True)
            raise cannot_write(folder, e) from None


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


class SequenceMoves:
    """The renames that publish a sequence, recorded so that they can be undone."""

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
        """Replace the earlier sequence by ``names``, removing the ``earlier`` frames past
        it; the first name last, so that where it is in place the whole sequence is (a
        batch's resume looks at it)."""
        for name in names[1:]:
            self.replace(name)
        for path in earlier:
            self.remove(path.name)
        if names:
            self.replace(names[0])

    def remove(self, name: str) -> None:
        """Move an earlier frame past this run's last aside (deleted with the staging)."""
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


def check_replaceable(path: Path) -> None:
    """A frame may replace a file or a link, not a folder."""
    with contextlib.suppress(FileNotFoundError):
        if stat.S_ISDIR(os.lstat(path).st_mode):
            raise cannot_write(path, IsADirectoryError(21, os.strerror(21)))


def write_png(path: str | os.PathLike, image: np.ndarray) -> None:
    """One (H, W, 3) uint8 image as PNG, atomically."""
    from PIL import Image

    with atomic_path(path) as tmp:
        Image.fromarray(image).save(tmp, format="PNG")
