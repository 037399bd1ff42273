"""Shared helpers for the text formats: reading (through :mod:`..files`), decoding, and
the formats' number syntax."""

from __future__ import annotations

import math
import os

from ..errors import FormatError
from ..files import read_bytes  # noqa: F401  (the formats read through it)

# Vertices and joint offsets beyond this are refused: their squares, products and the
# camera's distances must stay far from overflow (models from 1e-3 to 1e6 units work).
MAX_COORDINATE = 1e12
BOM = "\ufeff"


def printable(text: str) -> str:
    """``text`` with control characters and lone surrogates escaped, so that a message
    built from a stranger's keys and strings stays one printable line."""
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def shown(token: str, longest: int = 40) -> str:
    """``repr(token)``, cut short: one line of an error message, not a megabyte."""
    return repr(token if len(token) <= longest else token[:longest] + "...")


def read_text(path: str | os.PathLike) -> str:
    """The file's contents as text, a leading byte-order mark dropped; unreadable or
    non-UTF-8 files raise FormatError."""
    return decode_text(path, read_bytes(path))


def decode_text(path: str | os.PathLike, data: bytes) -> str:
    try:
        return data.decode("utf-8").removeprefix(BOM)
    except UnicodeDecodeError as e:
        line = data.count(b"\n", 0, e.start) + 1
        raise FormatError(path, "not a text file (invalid UTF-8)", line=line) from None


def is_decimal(token: str) -> bool:
    """Whether float() and int() read ``token`` as the formats do (C's strtod and strtol,
    decimal): beyond that syntax they also take underscores (``1_0`` is 10) and non-ASCII
    digits, and nothing else but inf and nan, which callers refuse as not finite."""
    return token.isascii() and "_" not in token


def parse_float(path, token: str, line: int, what: str, limit: float | None = None) -> float:
    """A finite float (of magnitude at most ``limit``), or a FormatError naming the line
    and the offending token."""
    try:
        if not is_decimal(token):
            raise ValueError
        value = float(token)
    except ValueError:
        raise FormatError(path, f"{what}: expected a number, got {shown(token)}",
                          line=line) from None
    if not math.isfinite(value):
        raise FormatError(path, f"{what}: {shown(token)} is not a finite number", line=line)
    if limit is not None and abs(value) > limit:
        raise FormatError(path, f"{what}: {shown(token)} is beyond the limit of {limit:g} "
                          "in magnitude", line=line)
    return value


def parse_int(path, token: str, line: int, what: str) -> int:
    try:
        if not is_decimal(token):
            raise ValueError
        return int(token)
    except ValueError:
        raise FormatError(path, f"{what}: expected an integer, got {shown(token)}",
                          line=line) from None


def write_atomic_text(path: str | os.PathLike, text: str) -> None:
    write_atomic_bytes(path, text.encode("utf-8"))


def write_atomic_bytes(path: str | os.PathLike, data: bytes) -> None:
    """Write to a temporary name beside ``path``, then rename: no half-written files."""
    from ..output import atomic_path

    with atomic_path(path) as tmp:
        with open(tmp, "wb") as f:
            f.write(data)
