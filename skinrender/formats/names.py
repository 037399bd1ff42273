"""Plain name lists such as ``joints.txt``: one name per line, blank lines skipped."""

from __future__ import annotations

import os

from ._text import read_text, write_atomic_text


def read_names(path: str | os.PathLike) -> list[str]:
    """The stripped, non-empty lines of a text file."""
    return [line.strip() for line in read_text(path).splitlines() if line.strip()]


def write_names(path: str | os.PathLike, names: list[str]) -> None:
    write_atomic_text(path, "".join(f"{name}\n" for name in names))
