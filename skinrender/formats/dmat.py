"""libigl's DMAT dense-matrix format.

ASCII: a header line ``cols rows``, then ``rows*cols`` numbers in column-major order,
separated by any white space. Binary: a first line ``0 0``, then the header line
``cols rows``, then exactly ``rows*cols`` little-endian float64 values, column-major.
"""

from __future__ import annotations

import os

import numpy as np

from ..errors import FormatError
from ._text import decode_text, read_bytes, write_atomic_bytes


def read_dmat(path: str | os.PathLike) -> np.ndarray:
    """Read a DMAT file (ASCII or binary) into a float64 array of shape (rows, cols)."""
    return parse_dmat(path, read_bytes(path))


def parse_dmat(path: str | os.PathLike, data: bytes) -> np.ndarray:
    """Parse DMAT bytes; ``path`` only names the file in errors. Returns (rows, cols)."""
    first_end = data.find(b"\n")
    first = data if first_end < 0 else data[:first_end]
    cols, rows = _parse_header(path, first, line=1)
    if cols == 0 and rows == 0 and first_end >= 0 and data[first_end + 1:].strip():
        return _parse_binary(path, data[first_end + 1:])
    return _parse_ascii(path, data, rows, cols)


def _parse_header(path, line_bytes: bytes, line: int) -> tuple[int, int]:
    words = line_bytes.split()
    if len(words) != 2:
        raise FormatError(path, "header must be two integers 'cols rows', got "
                          f"{line_bytes[:40].decode('utf-8', 'replace')!r}", line=line)
    try:
        cols, rows = int(words[0]), int(words[1])
    except ValueError:
        raise FormatError(path, "header must be two integers 'cols rows', got "
                          f"{line_bytes[:40].decode('utf-8', 'replace')!r}", line=line) from None
    if cols < 0 or rows < 0:
        raise FormatError(path, f"header has a negative size ({cols} {rows})", line=line)
    return cols, rows


def _parse_binary(path, rest: bytes) -> np.ndarray:
    header_end = rest.find(b"\n")
    if header_end < 0:
        raise FormatError(path, "binary DMAT: the 'cols rows' line after '0 0' is missing", line=2)
    cols, rows = _parse_header(path, rest[:header_end], line=2)
    payload = rest[header_end + 1:]
    expected = rows * cols * 8
    if len(payload) != expected:
        raise FormatError(path, f"binary DMAT: header says {cols} cols x {rows} rows "
                          f"({expected} bytes of float64), but {len(payload)} bytes follow")
    values = np.frombuffer(payload, dtype="<f8")
    _check_finite(path, values, rows, lines=None)
    return values.reshape(cols, rows).T.astype(np.float64)


def _parse_ascii(path, data: bytes, rows: int, cols: int) -> np.ndarray:
    text = decode_text(path, data)
    body_start = text.find("\n")
    tokens = text[body_start + 1:].split() if body_start >= 0 else []
    expected = rows * cols
    if len(tokens) != expected:
        raise FormatError(path, f"header says {cols} cols x {rows} rows ({expected} values), "
                          f"but {len(tokens)} values follow")
    try:
        values = np.array(tokens, dtype=np.float64)
    except ValueError:
        line, token = _first_bad_token(text)
        raise FormatError(path, f"expected a number, got {token!r}", line=line) from None
    _check_finite(path, values, rows, lines=text)
    return values.reshape(cols, rows).T.copy()


def _first_bad_token(text: str) -> tuple[int | None, str]:
    """Line and text of the first value numpy cannot read (numpy's parser decides)."""
    for number, line in enumerate(text.splitlines()[1:], start=2):
        for token in line.split():
            try:
                np.array(token, dtype=np.float64)
            except ValueError:
                return number, token
    return None, "?"


def _check_finite(path, values: np.ndarray, rows: int, lines: str | None) -> None:
    bad = np.flatnonzero(~np.isfinite(values))
    if not bad.size:
        return
    index = int(bad[0])
    row, col = index % rows, index // rows
    where = f"row {row}, col {col}"
    line = None
    if lines is not None:
        # ASCII files written by libigl hold one value per line; find the token's line.
        seen = 0
        for number, text_line in enumerate(lines.splitlines()[1:], start=2):
            count = len(text_line.split())
            if seen + count > index:
                line = number
                break
            seen += count
    raise FormatError(path, f"{float(values[index])!r} at {where} is not a finite number",
                      line=line)


def format_dmat(matrix: np.ndarray, binary: bool = False) -> bytes:
    """DMAT bytes for a 2-D array of shape (rows, cols); ASCII values round-trip exactly."""
    matrix = np.asarray(matrix, dtype=np.float64)
    if matrix.ndim != 2:
        raise ValueError(f"DMAT holds 2-D matrices, got shape {matrix.shape}")
    rows, cols = matrix.shape
    column_major = matrix.T.reshape(-1)
    if binary:
        return b"0 0\n" + f"{cols} {rows}\n".encode() + column_major.astype("<f8").tobytes()
    lines = [f"{cols} {rows}"] + [repr(float(v)) for v in column_major]
    return ("\n".join(lines) + "\n").encode()


def write_dmat(path: str | os.PathLike, matrix: np.ndarray, binary: bool = False) -> None:
    """Write a (rows, cols) array as DMAT, atomically."""
    write_atomic_bytes(path, format_dmat(matrix, binary=binary))
