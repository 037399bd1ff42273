"""Dataset output: PNG frames with, beside each, its depth (``frame_0000_depth.npy``) and
silhouette mask (``frame_0000_mask.png``), in one folder or in ``view0/``, ``view1/``, ...
for several views, and the annotations JSON (:mod:`.annotations`), all published as one
output.

Everything is staged first: the files in a hidden folder beside the frames, the JSON
under a temporary name beside its own. At close every final name is checked; then each
view's files move into place as a PNG sequence does (:class:`.png.PngWriter`: earlier
files under this run's names moved aside, those of an earlier, longer run removed), a
view folder that did not exist yet moves in whole, and the JSON goes last. If a rename
fails, every move is undone: the earlier dataset, or the new one, never a mix.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import numpy as np

from .. import stopping
from ..errors import SkinrenderError
from .annotations import AnnotationFile
from .atomic import cannot_write, temporary_folder_beside
from .png import (SequenceMoves, check_replaceable, earlier_files, keep_staging,
                  sequence_pattern)

DEPTH_SUFFIX = "_depth.npy"
MASK_SUFFIX = "_mask.png"


def companion(name_pattern: str, suffix: str) -> str:
    """The pattern of a frame's companion file: ``frame_%04d.png`` -> ``frame_%04d`` +
    ``suffix``."""
    return name_pattern[:-len(".png")] + suffix


def mask_of(depth: np.ndarray) -> np.ndarray:
    """(H, W) depth -> (H, W) uint8 mask: 255 where a surface is (depth > 0), else 0."""
    return np.where(depth > 0, 255, 0).astype(np.uint8)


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
    """A new view folder moved in whole, so that it can be moved back."""

    def __init__(self, staging: Path, folder: Path):
        self.staging, self.folder, self.current = staging, folder, folder.name
        os.rename(staging, folder)

    def undo(self) -> list[str]:
        try:
            os.rename(self.folder, self.staging)
        except OSError:
            return [self.folder.name]
        return []


class DatasetWriter:
    """Frames (:class:`..frames.Frame`) and what comes with them, for every view.

    target: a folder (``frame_%04d.png`` in it) or a ``%d`` pattern ending ``.png``;
    by_view: put view i's files in ``view<i>/`` under the pattern's folder; depth, mask:
    write them beside each frame; annotations: the JSON's path, or None; size: (width,
    height); joint_names: the model's, in the joints' order.
    """

    def __init__(self, target: str | os.PathLike, *, by_view: bool, depth: bool, mask: bool,
                 annotations: str | os.PathLike | None, size: tuple[int, int], joint_names):
        pattern = sequence_pattern(target)
        self.folder, self.name_pattern = pattern.parent, pattern.name
        self.new_folder = not self.folder.is_dir()     # staged whole, placed by one rename
        self.by_view, self.depth, self.mask = by_view, depth, mask
        self.patterns = [self.name_pattern]
        self.patterns += [companion(self.name_pattern, DEPTH_SUFFIX)] if depth else []
        self.patterns += [companion(self.name_pattern, MASK_SUFFIX)] if mask else []
        self._views: list[ViewFiles] = []
        self._annotations = None
        self._staging = (temporary_folder_beside(self.folder, private=False) if self.new_folder
                         else temporary_folder_beside(pattern))
        try:
            if annotations is not None:
                self._annotations = AnnotationFile(annotations, size, joint_names)
        except BaseException:
            self.abort()
            raise

    def _view(self, v: int) -> ViewFiles:
        while len(self._views) <= v:
            i = len(self._views)
            if self.by_view:
                files = ViewFiles(self.folder / f"view{i}", self._staging / f"view{i}",
                                  self.patterns)
            else:
                files = ViewFiles(self.folder, self._staging, self.patterns)
            self._views.append(files)
        return self._views[v]

    def append(self, frame) -> None:
        """Stage one Frame's image, depth and mask, and add its annotations."""
        files = self._view(frame.view if self.by_view else 0)
        names = files.next_names()
        writes = [lambda path: _write_png(path, frame.image)]
        writes += [lambda path: path.write_bytes(npy_bytes(frame.depth))] if self.depth else []
        writes += [lambda path: _write_png(path, mask_of(frame.depth))] if self.mask else []
        for name, write in zip(names, writes):
            try:
                write(files.staging / name)
            except OSError as e:          # named as it would be, in the final folder
                raise cannot_write(files.folder / name, e) from None
        files.added(names)
        if self._annotations is not None:
            file = names[0] if not self.by_view else f"view{frame.view}/{names[0]}"
            self._annotations.add(frame, file)

    def close(self) -> None:
        """Publish everything in place of the earlier dataset (see the module docstring)."""
        if self._annotations is not None:
            self._annotations.finish()
        stale = [files.check() for files in self._views]
        if self._annotations is not None and self._annotations.path.is_dir():
            raise cannot_write(self._annotations.path, IsADirectoryError(21, os.strerror(21)))
        done, current = [], None
        with stopping.publishing():       # one output: all in place, or none of it
            stopping.mark_written()
            try:
                # A new folder is the staging renamed; an earlier one gets each view's files,
                # view 0's last (see SequenceMoves.move_in).
                views = [] if self.new_folder else reversed(list(zip(self._views, stale)))
                if self.new_folder:
                    current = self.folder
                    done.append(PlacedFolder(self._staging, self.folder))
                for files, earlier in views:
                    current = files.folder
                    if not files.folder.is_dir():
                        done.append(PlacedFolder(files.staging, files.folder))
                        continue
                    moves = SequenceMoves(files.folder, files.staging)
                    done.append(moves)
                    moves.move_in(files.names, earlier)
                if self._annotations is not None:
                    current = self._annotations.path
                    self._annotations.publish()
            except OSError as e:
                self._undo(done, current, e)
        shutil.rmtree(self._staging, ignore_errors=True)

    def abort(self) -> None:
        if self._annotations is not None:
            self._annotations.discard()
        if self._staging is not None:
            shutil.rmtree(self._staging, ignore_errors=True)

    def _undo(self, done: list, current: Path, error: OSError):
        where = current
        if done and isinstance(done[-1], SequenceMoves) and current == done[-1].folder:
            where = current / done[-1].current
        message = f"{where}: cannot write: {error.strerror or error}"
        failed = [(step, step.undo()) for step in reversed(done)]
        failed = [(step, names) for step, names in failed if names]
        if self._annotations is not None:
            self._annotations.discard()
        if not failed:
            shutil.rmtree(self._staging, ignore_errors=True)
            raise SkinrenderError(f"{message} (the earlier files are back in place)") from None
        staging = self._staging
        kept, self._staging = keep_staging(staging), None      # abort() must not remove it
        lost = ", ".join(str(step.folder / name) for step, names in failed for name in names)
        places = sorted({str(kept / step.earlier.relative_to(staging)) for step, _ in failed
                         if isinstance(step, SequenceMoves)} or {str(kept)})
        raise SkinrenderError(f"{message}; could not restore {lost}: the earlier files are "
                              f"in {', '.join(places)}") from None


def npy_bytes(depth: np.ndarray) -> bytes:
    """(H, W) depth as the bytes of a float32 .npy file. Made in memory and written by
    Python: numpy's own writing to a file reports a short write without its errno (a
    full disk as "3072 requested and 992 written")."""
    import io

    buffer = io.BytesIO()
    np.save(buffer, np.ascontiguousarray(depth, dtype=np.float32))
    return buffer.getvalue()


def _write_png(path: Path, image: np.ndarray) -> None:
    from PIL import Image

    Image.fromarray(image).save(path, format="PNG", compress_level=1)

