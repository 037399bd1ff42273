"""Shared helpers for the text formats."""

from __future__ import annotations

import math
import os

from ..errors import FormatError


def read_bytes(path: str | os.PathLike) -> bytes:
    """The file's contents; a missing or unreadable file raises FormatError."""
    try:
        with open(path, "rb") as f:
            return f.read()
    except FileNotFoundError:
        raise FormatError(path, "file not found") from None
    except IsADirectoryError:
        raise FormatError(path, "is a directory, not a file") from None
    except OSError as e:
        raise FormatError(path, f"cannot read: {e.strerror or e}") from None


def read_text(path: str | os.PathLike) -> str:
    """The file's contents as text; unreadable or non-UTF-8 files raise FormatError."""
    return decode_text(path, read_bytes(path))


def decode_text(path: str | os.PathLike, data: bytes) -> str:
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data.count(b"\n", 0, e.start) + 1
        raise FormatError(path, "not a text file (invalid UTF-8)", line=line) from None


def parse_float(path, token: str, line: int, what: str) -> float:
    """A finite float, or a FormatError naming the line and the offending token."""
    try:
        value = float(token)
    except ValueError:
        raise FormatError(path, f"{what}: expected a number, got {token!r}", line=line) from None
    if not math.isfinite(value):
        raise FormatError(path, f"{what}: {token!r} is not a finite number", line=line)
    return value


def parse_int(path, token: str, line: int, what: str) -> int:
    try:
        return int(token)
    except ValueError:
        raise FormatError(path, f"{what}: expected an integer, got {token!r}", line=line) from None


def write_atomic_text(path: str | os.PathLike, text: str) -> None:
    write_atomic_bytes(path, text.encode("utf-8"))


def write_atomic_bytes(path: str | os.PathLike, data: bytes) -> None:
    """Write to a temporary name beside ``path``, then rename: no half-written files."""
    from ..output import atomic_path

    with atomic_path(path) as tmp:
        with open(tmp, "wb") as f:
            f.write(data)
