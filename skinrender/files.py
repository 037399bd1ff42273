"""Reading files from strangers: regular files only, of a bounded size, every failure a
one-line FormatError; and, while :func:`recording`, which files were read (a model's
inputs, which no output may overwrite)."""

from __future__ import annotations

import contextlib
import contextvars
import os
import stat
from typing import NamedTuple

from .errors import FormatError

# Real meshes are hundreds of MB at most; this bounds what a stranger's file (or a link
# to /dev/zero) can make skinrender read.
MAX_FILE_BYTES = 2 ** 31


def read_bytes(path: str | os.PathLike) -> bytes:
    """The contents of a regular file of at most MAX_FILE_BYTES; anything else raises
    FormatError: a missing or unreadable file, a folder, a device, FIFO or socket (refused
    without reading, and without waiting for a FIFO's writer), a larger file."""
    with _regular_file(path) as (f, info):
        _check_size(path, info.st_size)
        data = _read_at_most(f, MAX_FILE_BYTES + 1, first=info.st_size + 1)
    _check_size(path, len(data))
    _record(path, info)
    return data


def read_head(path: str | os.PathLike, count: int) -> bytes:
    """At most the first ``count`` bytes of a regular file (of any size), refused as
    :func:`read_bytes` refuses what is not one. Not recorded: a glance, not a load."""
    with _regular_file(path) as (f, info):
        return _read_at_most(f, min(count, MAX_FILE_BYTES), first=min(count, info.st_size + 1))


@contextlib.contextmanager
def _regular_file(path: str | os.PathLike):
    """(the open binary file, its fstat) of a regular file; every failure, also of the
    reading in the block, a FormatError."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        raise FormatError(path, "file not found") from None
    except IsADirectoryError:
        raise FormatError(path, "is a directory, not a file") from None
    except OSError as e:
        raise FormatError(path, f"cannot read: {e.strerror or e}") from None
    try:
        info = os.fstat(fd)
        if stat.S_ISDIR(info.st_mode):
            raise FormatError(path, "is a directory, not a file")
        if not stat.S_ISREG(info.st_mode):
            raise FormatError(path, "not a regular file (a device, FIFO or socket)")
        with os.fdopen(fd, "rb", closefd=False) as f:
            yield f, info
    except OSError as e:
        raise FormatError(path, f"cannot read: {e.strerror or e}") from None
    finally:
        os.close(fd)


class FileRead(NamedTuple):
    """A file that was read: its absolute path (links not resolved) and, from the open
    file as it was read, its device, inode, modification time (ns) and size. A path-like
    object: ``open(read)`` and ``Path(read)`` work."""

    path: str
    device: int
    inode: int
    mtime_ns: int
    size: int

    def __fspath__(self) -> str:
        return self.path


# The lists of the recording() blocks around this point (a context variable: each thread
# and task records its own reads).
_recorders: contextvars.ContextVar[tuple[list, ...]] = contextvars.ContextVar(
    "skinrender_file_reads", default=())


@contextlib.contextmanager
def recording():
    """Yield a list that gets a :class:`FileRead` for each file :func:`read_bytes` reads
    in the block, in the order first read, each once (a file read twice is one input)."""
    reads: list[FileRead] = []
    token = _recorders.set(_recorders.get() + (reads,))
    try:
        yield reads
    finally:
        _recorders.reset(token)


def _record(path, info: os.stat_result) -> None:
    recorders = _recorders.get()
    if not recorders:
        return
    read = FileRead(os.path.abspath(path), info.st_dev, info.st_ino, info.st_mtime_ns,
                    info.st_size)
    for reads in recorders:
        if not any((r.device, r.inode) == (read.device, read.inode) for r in reads):
            reads.append(read)


def _read_at_most(f, limit: int, first: int) -> bytes:
    """Up to ``limit`` bytes: ``first`` (the size stat gave, plus one) in one read, then
    what the file may have grown by. read(limit) would allocate the whole limit."""
    parts, total, size = [], 0, first
    while total < limit:
        chunk = f.read(min(size, limit - total))
        if not chunk:
            break
        parts.append(chunk)
        total += len(chunk)
        size = 1 << 20
    return b"".join(parts)


def _check_size(path, size: int) -> None:
    if size > MAX_FILE_BYTES:
        raise FormatError(path, f"{size} bytes, more than the {MAX_FILE_BYTES} bytes a model "
                          "file may have")
