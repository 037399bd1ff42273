"""Reading files from strangers: regular files only, of a bounded size, every failure a
one-line FormatError."""

from __future__ import annotations

import os
import stat

from .errors import FormatError

# Real meshes are hundreds of MB at most; this bounds what a stranger's file (or a link
# to /dev/zero) can make skinrender read.
MAX_FILE_BYTES = 2 ** 31


def read_bytes(path: str | os.PathLike) -> bytes:
    """The contents of a regular file of at most MAX_FILE_BYTES; anything else raises
    FormatError: a missing or unreadable file, a folder, a device, FIFO or socket (refused
    without reading, and without waiting for a FIFO's writer), a larger file."""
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
        _check_size(path, info.st_size)
        with os.fdopen(fd, "rb", closefd=False) as f:
            data = _read_at_most(f, MAX_FILE_BYTES + 1, first=info.st_size + 1)
    except OSError as e:
        raise FormatError(path, f"cannot read: {e.strerror or e}") from None
    finally:
        os.close(fd)
    _check_size(path, len(data))
    return data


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
