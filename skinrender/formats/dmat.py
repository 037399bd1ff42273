"""libigl's DMAT dense-matrix format.

ASCII: a header line ``cols rows``, then ``rows*cols`` numbers in column-major order,
separated by any white space. Binary: a first line ``0 0``, then the header line
``cols rows``, then exactly ``rows*cols`` little-endian float64 values, column-major.

Sizes are 1 to 2**31 - 1 (libigl reads them as C ints; an empty matrix is refused), numbers
are decimal with ASCII digits (``1_0`` is not 10), and a leading byte-order mark is skipped.
"""

from __future__ import annotations

import os
import re

import numpy as np

from ..errors import FormatError
from ._text import decode_text, is_decimal, read_bytes, shown, write_atomic_bytes

# libigl reads "cols rows" as C ints: no DMAT file has a larger size.
MAX_DIMENSION = 2 ** 31 - 1
INTEGER = re.compile(rb"[+-]?[0-9]+")
BOM = "\ufeff".encode()


def read_dmat(path: str | os.PathLike) -> np.ndarray:
    """Read a DMAT file (ASCII or binary) into a float64 array of shape (rows, cols)."""
    return parse_dmat(path, read_bytes(path))


def parse_dmat(path: str | os.PathLike, data: bytes) -> np.ndarray:
    """Parse DMAT bytes; ``path`` only names the file in errors. Returns (rows, cols), at
    least (1, 1): an empty matrix is refused, as no model file holds one."""
    data = data.removeprefix(BOM)
    first_end = data.find(b"\n")
    first = data if first_end < 0 else data[:first_end]
    cols, rows = _parse_header(path, first, line=1)
    if cols == 0 and rows == 0 and first_end >= 0 and data[first_end + 1:].strip():
        return _parse_binary(path, data[first_end + 1:])
    _refuse_empty(path, cols, rows, line=1)
    return _parse_ascii(path, data, rows, cols)


def _parse_header(path, line_bytes: bytes, line: int) -> tuple[int, int]:
    """``cols rows``, each 0..MAX_DIMENSION."""
    words = line_bytes.split()
    if len(words) != 2:
        raise FormatError(path, "header must be two integers 'cols rows', got "
                          f"{shown(line_bytes.decode('utf-8', 'replace'))}", line=line)
    texts = [w.decode("utf-8", "replace") for w in words]
    for word, text in zip(words, texts):
        if not INTEGER.fullmatch(word):
            raise FormatError(path, "header must be two integers 'cols rows': "
                              f"{shown(text)} is not an integer", line=line)
    if any(text.startswith("-") and text.strip("-0") for text in texts):
        raise FormatError(path, f"header has a negative size ({texts[0]} {texts[1]})", line=line)
    for text, what in zip(texts, ("cols", "rows")):
        # Compared as text first: int() refuses thousands of digits.
        if len(text.lstrip("+-").lstrip("0")) > 10 or int(text) > MAX_DIMENSION:
            digits = text if len(text) <= 30 else text[:30] + "..."
            raise FormatError(path, f"header says {digits} {what}, more than any "
                              f"DMAT file holds (at most {MAX_DIMENSION}: libigl reads the "
                              "sizes as C ints)", line=line)
    return int(texts[0]), int(texts[1])


def _refuse_empty(path, cols: int, rows: int, line: int) -> None:
    if cols == 0 or rows == 0:
        raise FormatError(path, f"header says {cols} cols x {rows} rows: an empty matrix (a "
                          "model's matrices have at least one row and one column)", line=line)


def _parse_binary(path, rest: bytes) -> np.ndarray:
    header_end = rest.find(b"\n")
    if header_end < 0:
        raise FormatError(path, "binary DMAT: the 'cols rows' line after '0 0' is missing", line=2)
    cols, rows = _parse_header(path, rest[:header_end], line=2)
    _refuse_empty(path, cols, rows, line=2)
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
    body = text[body_start + 1:] if body_start >= 0 else ""
    tokens = body.split()
    expected = rows * cols
    if len(tokens) != expected:
        raise FormatError(path, f"header says {cols} cols x {rows} rows ({expected} values), "
                          f"but {len(tokens)} values follow")
    try:
        # numpy, like float(), reads "1_0" as 10; checked on the whole body first (fast).
        if not is_decimal(body) and not all(map(is_decimal, tokens)):
            raise ValueError
        values = np.array(tokens, dtype=np.float64)
    except ValueError:
        line, token = _first_bad_token(text)
        raise FormatError(path, f"expected a number, got {shown(token)}", line=line) from None
    _check_finite(path, values, rows, lines=text)
    return values.reshape(cols, rows).T.copy()


def _first_bad_token(text: str) -> tuple[int | None, str]:
    """Line and text of the first value numpy cannot read (numpy's parser decides)."""
    for number, line in enumerate(text.splitlines()[1:], start=2):
        for token in line.split():
            try:
                if not is_decimal(token):
                    raise ValueError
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
    if matrix.ndim != 2 or not matrix.size:
        raise ValueError(f"DMAT holds non-empty 2-D matrices here, got shape {matrix.shape}")
    rows, cols = matrix.shape
    column_major = matrix.T.reshape(-1)
    if binary:
        return b"0 0\n" + f"{cols} {rows}\n".encode() + column_major.astype("<f8").tobytes()
    lines = [f"{cols} {rows}"] + [repr(float(v)) for v in column_major]
    return ("\n".join(lines) + "\n").encode()


def write_dmat(path: str | os.PathLike, matrix: np.ndarray, binary: bool = False) -> None:
    """Write a (rows, cols) array as DMAT, atomically."""
    write_atomic_bytes(path, format_dmat(matrix, binary=binary))
