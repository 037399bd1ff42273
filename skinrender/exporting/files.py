"""Writing the document: a .glb, or a .gltf with its buffer in a .bin beside it, all or
nothing.

Every file is first written in full under a hidden temporary name in its folder; then
the .bin is renamed into place, then the .gltf that names it. Should a rename still fail,
the files already renamed are undone: an existing one is restored from a hard link kept
aside, a new one removed, so that a failed export leaves neither file and any earlier
export as it was.

The renames are one output to the stop state (:mod:`..stopping`): a stop that was asked
for before them (also one only recorded, having landed in a library's code) refuses them
all, and once the first rename is done a signal is only recorded, so both files go in.
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path
from urllib.parse import quote

from .. import stopping
from ..output.atomic import cannot_write, discard, temporary_beside


def bin_path(path: str | os.PathLike) -> Path:
    """The .bin written beside a .gltf: the same name with the suffix .bin."""
    return Path(path).with_suffix(".bin")


def gltf_files(builder, path: str | os.PathLike) -> list[tuple[Path, bytes]]:
    """(path, bytes) of each file to write, in the order to publish them."""
    path = Path(path)
    if path.suffix.lower() == ".glb":
        return [(path, builder.to_glb())]
    buffer = bin_path(path)
    text, data = builder.to_gltf(quote(buffer.name))
    if not data:                    # no buffer at all (a model with no mesh or skin)
        return [(path, text.encode("utf-8"))]
    return [(buffer, data), (path, text.encode("utf-8"))]


def write_files(files: list[tuple[Path, bytes]]) -> None:
    """Write every (path, bytes) atomically, together (see the module docstring)."""
    temporaries: list[tuple[Path, Path]] = []
    try:
        for path, data in files:
            tmp = temporary_beside(path)
            temporaries.append((tmp, path))
            try:
                tmp.write_bytes(data)
            except OSError as e:
                raise cannot_write(path, e) from None
        with stopping.publishing():     # KeyboardInterrupt here if a stop came
            _publish_all(temporaries)
    finally:
        for tmp, _ in temporaries:
            discard(tmp)


def _publish_all(temporaries: list[tuple[Path, Path]]) -> None:
    undo: list[tuple[Path, Path | str | None]] = []   # (published path, its old file kept)
    try:
        for tmp, path in temporaries:
            kept = _keep_aside(path)
            try:
                os.replace(tmp, path)
            except BaseException as e:
                _discard_kept(kept)          # the old file is still in place
                if isinstance(e, OSError):
                    raise cannot_write(path, e) from None
                raise
            undo.append((path, kept))
        stopping.mark_written()
    except BaseException:
        for path, kept in reversed(undo):
            _restore(path, kept)
        raise
    for _, kept in undo:
        _discard_kept(kept)


_MISSING = "missing"    # there was no file at the path


def _keep_aside(path: Path) -> Path | str | None:
    """A hard link to the file now at ``path`` (to restore it), _MISSING when there is
    none, None when it cannot be kept (then it cannot be restored either)."""
    if not os.path.lexists(path):
        return _MISSING
    keep = temporary_beside(path)
    try:
        os.unlink(keep)
        os.link(path, keep, follow_symlinks=False)
    except OSError:
        discard(keep)
        return None
    return keep


def _discard_kept(kept: Path | str | None) -> None:
    if isinstance(kept, Path):
        discard(kept)


def _restore(path: Path, kept: Path | str | None) -> None:
    with contextlib.suppress(OSError):
        if kept == _MISSING:
            os.unlink(path)
        elif isinstance(kept, Path):
            os.replace(kept, path)
