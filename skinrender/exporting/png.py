"""PNG bytes for the textures of a glTF file, the same on every machine.

Written here rather than by Pillow, whose encoder (and the zlib it bundles) changes
between releases, so that the same pixels give the same file everywhere (a bundled
model, ``assets/fish.glb``, must rebuild byte for byte): 8-bit RGB, or RGBA where some
pixel is not opaque; every row "Sub"-filtered; deflated by Python's zlib at level 6.
"""

from __future__ import annotations

import struct
import zlib

import numpy as np

LEVEL = 6             # zlib's default: level 9 is 5 % smaller and 7 times slower
SIGNATURE = b"\x89PNG\r\n\x1a\n"
COLOUR_TYPES = {3: 2, 4: 6}     # channels -> PNG colour type (truecolour, with alpha)


def png_bytes(image: np.ndarray) -> bytes:
    """(H, W, 4) uint8 RGBA as PNG bytes: RGB where every pixel is opaque."""
    pixels = np.asarray(image, dtype=np.uint8)
    if np.all(pixels[..., 3] == 255):
        pixels = pixels[..., :3]
    return encode(pixels)


def encode(pixels: np.ndarray) -> bytes:
    """(H, W, 3) or (H, W, 4) uint8 -> an 8-bit RGB or RGBA PNG."""
    height, width, channels = pixels.shape
    wide = pixels.astype(np.int16)
    sub = wide.copy()
    sub[:, 1:] -= wide[:, :-1]                  # each byte less the pixel's to its left
    rows = np.concatenate([np.ones((height, 1), np.uint8),          # filter type 1: Sub
                           (sub % 256).astype(np.uint8).reshape(height, -1)], axis=1)
    header = struct.pack(">IIBBBBB", width, height, 8, COLOUR_TYPES[channels], 0, 0, 0)
    return (SIGNATURE + _chunk(b"IHDR", header)
            + _chunk(b"IDAT", zlib.compress(rows.tobytes(), LEVEL)) + _chunk(b"IEND", b""))


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + \
        struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
