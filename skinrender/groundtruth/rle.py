"""COCO's run-length encoding of masks, byte for byte as pycocotools writes it, without
pycocotools (a test compares the two).

A mask is read column by column (Fortran order: down the first column, then the next);
the counts alternate runs of 0 and 1, starting with 0 (a count of 0 first when the top
left pixel is set). The string form (maskApi.c's rleToString) writes each count, less
the count two before it from the fourth count on, as a little-endian sequence of 5-bit
groups, 6 bits a character (bit 0x20: more follow; the last group's bit 0x10 is the
sign), each character offset by 48.
"""

from __future__ import annotations

import numpy as np

GROUPS = 7          # a count of up to 2^32 and its sign fit seven 5-bit groups


def run_lengths(mask: np.ndarray) -> np.ndarray:
    """(H, W) bool -> (M,) int64 run lengths in column order, zeros first (rleEncode)."""
    flat = np.asarray(mask, dtype=bool).T.reshape(-1)
    if not len(flat):
        return np.zeros(1, dtype=np.int64)
    changes = np.flatnonzero(flat[1:] != flat[:-1]) + 1
    edges = np.concatenate([[0], changes, [len(flat)]])
    counts = np.diff(edges)
    return np.concatenate([[0], counts]) if flat[0] else counts


def counts_string(counts: np.ndarray) -> str:
    """(M,) run lengths -> pycocotools' compressed string (see the module docstring)."""
    x = np.asarray(counts, dtype=np.int64).copy()
    x[3:] -= np.asarray(counts, dtype=np.int64)[1:-2]
    shifts = 5 * np.arange(GROUPS)
    groups = (x[:, None] >> shifts) & 0x1F                          # (M, G)
    rest = x[:, None] >> (shifts + 5)                               # what is left after each
    more = np.where(groups & 0x10, rest != -1, rest != 0)           # (M, G)
    # A value takes groups up to and including the first that needs no more after it.
    length = np.argmin(more, axis=1) + 1
    used = np.arange(GROUPS) < length[:, None]
    chars = groups | np.where(np.arange(GROUPS) < (length - 1)[:, None], 0x20, 0)
    return (chars[used] + 48).astype(np.uint8).tobytes().decode("ascii")


def encode(mask: np.ndarray) -> dict:
    """(H, W) bool -> COCO's compressed RLE: {"size": [H, W], "counts": str}."""
    height, width = np.shape(mask)
    return {"size": [int(height), int(width)], "counts": counts_string(run_lengths(mask))}


def decode(rle: dict) -> np.ndarray:
    """COCO's compressed RLE -> (H, W) bool (the inverse of :func:`encode`)."""
    height, width = rle["size"]
    data = np.frombuffer(rle["counts"].encode("ascii"), dtype=np.uint8).astype(np.int64) - 48
    ends = np.flatnonzero((data & 0x20) == 0)
    starts = np.concatenate([[0], ends[:-1] + 1])
    position = np.arange(len(data)) - np.repeat(starts, ends - starts + 1)
    values = np.zeros(len(ends), dtype=np.int64)
    np.add.at(values, np.repeat(np.arange(len(ends)), ends - starts + 1),
              (data & 0x1F) << (5 * position))
    negative = (data[ends] & 0x10) != 0
    values[negative] -= np.int64(1) << (5 * (ends - starts + 1))[negative]
    for parity in (0, 1):        # undo the delta from the fourth count on, per parity
        tail = values[3 + parity::2] if len(values) > 3 + parity else values[:0]
        if len(tail):
            values[3 + parity::2] = np.cumsum(tail) + values[1 + parity]
    flat = np.repeat(np.arange(len(values)) % 2 == 1, values)
    return flat.reshape(width, height).T


def box(mask: np.ndarray) -> list[float]:
    """The mask's tight box [x, y, w, h] as pycocotools' toBbox gives it: x, y the first
    column and row, w, h the number of columns and rows spanned; [0, 0, 0, 0] if empty."""
    mask = np.asarray(mask, dtype=bool)
    columns = np.flatnonzero(mask.any(axis=0))
    rows = np.flatnonzero(mask.any(axis=1))
    if not len(columns):
        return [0.0, 0.0, 0.0, 0.0]
    return [float(columns[0]), float(rows[0]), float(columns[-1] - columns[0] + 1),
            float(rows[-1] - rows[0] + 1)]
