"""PNG output: numbered frame sequences, published whole or not at all
(:class:`.sequence.StagedSequence`), and single images."""

from __future__ import annotations

import os
import struct
import zlib

import numpy as np
from isal import isal_zlib

from .atomic import atomic_path
from .png16 import LEVEL, SIGNATURE, chunk
from .sequence import FRAME_PATTERN, StagedSequence, sequence_pattern

__all__ = ["FRAME_PATTERN", "PngWriter", "save_png", "sequence_pattern", "write_png"]

UP = 2                          # the PNG filter type of every row
COLOUR_TYPES = {1: 0, 2: 4, 3: 2, 4: 6}   # channels -> PNG colour type (grey, grey and
#                                           alpha, truecolour, truecolour and alpha)


class PngWriter(StagedSequence):
    """Numbered PNG frames: ``folder/frame_0000.png`` or a pattern such as
    ``walk_%03d.png``, staged and published whole (see :mod:`.sequence`)."""

    WHAT = "frames"

    @classmethod
    def for_target(cls, target: str | os.PathLike) -> "PngWriter":
        return cls(target)

    def append(self, frame: np.ndarray) -> None:
        """Stage one (H, W, 3) uint8 frame; a folder in the way of its name fails now."""
        self.stage(0, [lambda path: save_png(path, frame)])


def save_png(path: str | os.PathLike, image: np.ndarray) -> None:
    """An image, (H, W) grey or (H, W, C) with C = 2 (grey and alpha), 3 (RGB) or 4 (RGBA),
    uint8 or uint16, as a PNG file, quickly: frames are many and large (:func:`png_bytes`).
    An array of another shape or type is a ValueError before the file is opened."""
    pieces = png_pieces(image)
    with open(path, "wb") as f:
        for piece in pieces:
            f.write(piece)


def png_bytes(image: np.ndarray) -> bytes:
    """The PNG file of an image (as :func:`save_png` takes it): every row
    "Up"-filtered (each byte less the byte above it, as PNG defines it) and deflated by
    ISA-L at level 1, one stream: about a tenth of the CPU time of Pillow's encoder at
    zlib's level 1 for an 800x600 frame, and no larger (docs/speed.md, ``make bench``)."""
    return b"".join(png_pieces(image))


def png_pieces(image: np.ndarray) -> list[bytes]:
    """:func:`png_bytes` in pieces, in order (written one by one: no copy of the whole)."""
    image = np.asarray(image)
    channels = 1 if image.ndim == 2 else image.shape[-1]
    if image.dtype.kind != "u" or image.dtype.itemsize not in (1, 2) or \
            image.ndim not in (2, 3) or channels not in COLOUR_TYPES or 0 in image.shape[:2]:
        raise ValueError(f"a PNG image is (H, W) or (H, W, 2, 3 or 4) uint8 or uint16, not "
                         f"{image.dtype.name} {image.shape}")
    height, width = image.shape[:2]
    bits = 8 * image.dtype.itemsize
    raw = np.ascontiguousarray(image, dtype=f">u{image.dtype.itemsize}") \
        .view(np.uint8).reshape(height, -1)
    lines = np.empty((height, 1 + raw.shape[1]), np.uint8)
    lines[:, 0] = UP
    lines[0, 1:] = raw[0]
    np.subtract(raw[1:], raw[:-1], out=lines[1:, 1:])      # wraps mod 256, as PNG's Up
    data = isal_zlib.compress(lines, LEVEL)
    header = struct.pack(">IIBBBBB", width, height, bits, COLOUR_TYPES[channels], 0, 0, 0)
    return [SIGNATURE, chunk(b"IHDR", header),
            struct.pack(">I", len(data)) + b"IDAT", data,
            struct.pack(">I", zlib.crc32(data, zlib.crc32(b"IDAT")) & 0xFFFFFFFF),
            chunk(b"IEND", b"")]


def write_png(path: str | os.PathLike, image: np.ndarray) -> None:
    """One (H, W, 3) uint8 image as PNG, atomically."""
    from PIL import Image

    with atomic_path(path) as tmp:
        Image.fromarray(image).save(tmp, format="PNG")
