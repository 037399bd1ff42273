"""16-bit PNG files (grey or RGB), written here: Pillow cannot write 16-bit RGB, and a
dataset's ground truth must be written fast (a frame's KITTI flow file is 2.9 MB of
pixels at 800x600, and there are two a frame).

Most of a ground-truth image is background: rows of one value. So the caller gives the
band of rows the surface is in (``top``, ``band``) and the value of every other row
(``fill``), and only the band is filtered and deflated; the rows above and below it are
deflate segments made once per width, fill and power-of-two row count and kept. Each
segment ends with a sync flush (byte-aligned, not final, without references to the data
before it), so segments follow each other as one valid deflate stream, closed by an
empty final block; the zlib stream's Adler-32 is combined from the segments'. Every row
is "Sub"-filtered (each byte less the byte one pixel to its left, as PNG defines it).
The bytes depend only on the pixels and the band: a segment made afresh is the same as
the kept one.
"""

from __future__ import annotations

import os
import struct
import threading
import zlib

import numpy as np
from isal import isal_zlib

from .scratch import scratch

SIGNATURE = b"\x89PNG\r\n\x1a\n"
COLOUR_TYPES = {1: 0, 3: 2}        # channels -> PNG colour type (grey, truecolour)
# Deflated by ISA-L (isal), level 1: ten times as fast as zlib's level 1 on a frame's
# flow (1.5 ms against 13 for the Fox's 1.2 MB band of rows), and as small; the output is
# ordinary deflate, which every PNG reader inflates.
LEVEL = 1
ADLER_BASE = 65521
ZLIB_HEADER = b"\x78\x01"          # deflate, 32 KiB window, "fastest" (RFC 1950)
SUB = 1                            # the PNG filter type of every row
FINAL_BLOCK = b"\x03\x00"           # an empty fixed-Huffman block, marked last
MAX_SEGMENTS = 512                 # the fill segments kept (widths x fills x row counts)

_SEGMENTS: dict = {}               # (width, fill bytes, rows) -> (deflated, adler32)
_LOCK = threading.Lock()


def save_png16(path: str | os.PathLike, band: np.ndarray, height: int | None = None,
               top: int = 0, fill=None) -> None:
    """Write a 16-bit PNG: ``band``, (B, W) or (B, W, 3) uint16 rows (of either byte
    order; big-endian, PNG's, is written without a copy), is rows ``top`` to
    ``top + B`` of an image ``height`` rows high (default B) whose other rows are all
    ``fill`` (a value per channel; needed when the band is not the whole image)."""
    pieces = _pieces(band, height, top, fill)
    with open(path, "wb") as f:
        for piece in pieces:
            f.write(piece)


def png16_bytes(band: np.ndarray, height: int | None = None, top: int = 0,
                fill=None) -> bytes:
    """The PNG file's bytes (see :func:`save_png16`)."""
    return b"".join(_pieces(band, height, top, fill))


def _pieces(band, height, top, fill) -> list[bytes]:
    """The file in pieces, in order (written one by one: no copy of the whole)."""
    band = np.asarray(band)
    if band.dtype not in (np.dtype("<u2"), np.dtype(">u2")) or band.ndim not in (2, 3) or \
            (band.ndim == 3 and band.shape[2] != 3):
        raise ValueError(f"16-bit PNG pixels are (B, W) or (B, W, 3) uint16, not "
                         f"{band.dtype} {band.shape}")
    rows_in_band, width = band.shape[:2]
    top = int(top)
    channels = 1 if band.ndim == 2 else band.shape[2]
    height = rows_in_band if height is None else int(height)
    if not 0 <= top <= height - rows_in_band or (rows_in_band < height and fill is None):
        raise ValueError("the band is not inside the image, or the other rows have no fill")
    segments = []
    if top:
        segments += _fill_segments(width, channels, fill, top)
    if rows_in_band:
        segments.append(_segment(_scanlines(band.reshape(rows_in_band, width * channels),
                                            channels)))
    if height - top - rows_in_band:
        segments += _fill_segments(width, channels, fill, height - top - rows_in_band)
    adler = 1
    for _, (checksum, length) in segments:
        adler = adler32_combine(adler, checksum, length)
    stream = [ZLIB_HEADER, *(data for data, _ in segments), FINAL_BLOCK,
              struct.pack(">I", adler)]
    crc = zlib.crc32(b"IDAT")
    for piece in stream:
        crc = zlib.crc32(piece, crc)
    header = struct.pack(">IIBBBBB", width, height, 16, COLOUR_TYPES[channels], 0, 0, 0)
    return [SIGNATURE, chunk(b"IHDR", header),
            struct.pack(">I", sum(len(piece) for piece in stream)) + b"IDAT", *stream,
            struct.pack(">I", crc & 0xFFFFFFFF), chunk(b"IEND", b"")]


def _scanlines(values: np.ndarray, channels: int) -> np.ndarray:
    """(B, W*C) uint16 samples -> B PNG scanlines, (B, 1 + 2 W C) uint8: the filter byte
    (Sub), then each byte of the big-endian samples less the byte one pixel (2C bytes)
    to its left, in this thread's scratch memory. (Samples already big-endian, ``>u2``,
    are not copied.)"""
    rows, samples = values.shape
    bpp = 2 * channels
    raw = np.ascontiguousarray(values, dtype=">u2").view(np.uint8).reshape(rows, 2 * samples)
    lines = scratch("png16 lines", (rows, 1 + 2 * samples), np.uint8)
    lines[:, 0] = SUB
    lines[:, 1:1 + bpp] = raw[:, :bpp]
    np.subtract(raw[:, bpp:], raw[:, :-bpp], out=lines[:, 1 + bpp:])   # wraps mod 256
    return lines


def _segment(data) -> tuple[bytes, tuple[int, int]]:
    """Raw deflate of ``data`` (bytes, or a contiguous uint8 array) ending in a sync flush
    (byte-aligned, not final, free of references before it), with its (Adler-32,
    length)."""
    compressor = isal_zlib.compressobj(LEVEL, isal_zlib.DEFLATED, -15)
    deflated = compressor.compress(data) + compressor.flush(isal_zlib.Z_SYNC_FLUSH)
    return deflated, (isal_zlib.adler32(data), memoryview(data).nbytes)


def _fill_segments(width: int, channels: int, fill, rows: int) -> list:
    """Segments for ``rows`` rows of ``fill``: one per power of two in ``rows``, kept."""
    value = np.broadcast_to(np.asarray(fill, dtype=np.uint16).reshape(-1), (channels,))
    line = _scanlines(np.tile(value, width)[None], channels).tobytes()
    segments = []
    for bit in range(rows.bit_length()):
        count = 1 << bit
        if not rows & count:
            continue
        key = (width, channels, line[1:1 + 2 * channels], count)
        segment = _SEGMENTS.get(key)
        if segment is None:
            segment = _segment(line * count)
            with _LOCK:
                if len(_SEGMENTS) > MAX_SEGMENTS:
                    _SEGMENTS.clear()
                _SEGMENTS[key] = segment
        segments.append(segment)
    return segments


def surface_box(present: np.ndarray) -> tuple[int, int, int, int] | None:
    """(top, bottom, left, right), the rows and columns in which ``present`` (H, W) has
    a pixel, or None when it has none."""
    rows = np.flatnonzero(present.any(axis=1))
    if rows.size == 0:
        return None
    columns = np.flatnonzero(present[rows[0]:rows[-1] + 1].any(axis=0))
    return int(rows[0]), int(rows[-1]) + 1, int(columns[0]), int(columns[-1]) + 1


def fill_outside(pixels: np.ndarray, left: int, right: int, fill) -> None:
    """Set every pixel of ``pixels`` (B, W, ...) left of column ``left`` and from column
    ``right`` on to ``fill`` (one pixel's values, ``pixels.dtype``), as bytes copied
    from a row of fill (strided writes of a few bytes each are several times slower)."""
    rows, width = pixels.shape[:2]
    as_bytes = pixels.reshape(rows, -1).view(np.uint8)
    size = as_bytes.shape[1] // width
    row = np.frombuffer(np.full(pixels.shape[2:], fill, pixels.dtype).tobytes() * width,
                        np.uint8)
    as_bytes[:, :left * size] = row[:left * size]
    as_bytes[:, right * size:] = row[right * size:]


def adler32_combine(first: int, second: int, second_length: int) -> int:
    """The Adler-32 of two pieces of data one after the other, from each one's
    checksum and the second's length (zlib's adler32_combine)."""
    a1, b1 = first & 0xFFFF, first >> 16
    a2, b2 = second & 0xFFFF, second >> 16
    a = (a1 + a2 - 1) % ADLER_BASE
    b = (b1 + b2 + second_length * (a1 - 1)) % ADLER_BASE
    return (b << 16) | a


def chunk(kind: bytes, data: bytes) -> bytes:
    """A PNG chunk: its length, kind, data and CRC."""
    return struct.pack(">I", len(data)) + kind + data + \
        struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
