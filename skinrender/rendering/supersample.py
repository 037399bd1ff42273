"""Supersampling (SSAA): a frame rendered at N times the output size, each N x N block of
pixels averaged into one, in linear light.

Averaging the sRGB codes themselves would darken every edge against the white background
(the mean of black and white codes is a darker grey than the mean of their light), so
each sample is decoded to linear light, the block is summed, and the mean is encoded
again. Both steps are table lookups in integers: a frame at 1600x1200 takes about 13 ms
on the development machine (float arithmetic took 45 ms).
"""

from __future__ import annotations

import sys

import numpy as np

from ..srgb import srgb_decode, srgb_encode

FACTORS = (1, 2, 3)       # --ssaa: 1 is off


class Downsampler:
    """(N·H, N·W, 3) uint8 sRGB -> (H, W, 3) uint8: each N x N block's mean in linear light.

    Linear light is held as integers scaled so that a block's sum of N² samples fits in
    16 bits (16383 per sample for N = 2, 7281 for N = 3): the sum indexes the encoding
    table directly. A block of one colour comes out as that colour, for every code (the
    tables are checked for it), and any block within one code of the exact mean.
    """

    def __init__(self, factor: int):
        if factor not in FACTORS:
            raise ValueError(f"supersampling factor {factor} (supported: {FACTORS})")
        self.factor = factor
        if factor == 1:
            return                  # __call__ passes the image through: no tables
        count = factor * factor
        scale = 65535 // count
        decoded = np.round(srgb_decode(np.arange(256) / 255.0) * scale).astype(np.uint32)
        # Two samples at a time: a pair of bytes read as one uint16 indexes their two
        # decoded values packed in a uint32, halving the lookups (little-endian order).
        pairs = np.arange(65536)
        packed = decoded[pairs & 255] | (decoded[pairs >> 8] << 16)
        self._pairs = packed.astype("<u4")
        self._encode = np.round(255 * srgb_encode(np.arange(scale * count + 1)
                                                  / (scale * count))).astype(np.uint8)
        assert np.array_equal(self._encode[count * decoded], np.arange(256))

    def __call__(self, image: np.ndarray) -> np.ndarray:
        n = self.factor
        if n == 1:
            return image
        rows, cols = image.shape[0] // n, image.shape[1] // n
        flat = np.ascontiguousarray(image[:rows * n, :cols * n]).reshape(-1)
        if len(flat) % 2:
            flat = np.append(flat, np.uint8(0))
        linear = np.take(self._pairs, flat.view("<u2")).view("<u2")[:rows * n * cols * n * 3]
        # Sum the block's rows (contiguous runs), then its columns.
        strips = linear.reshape(rows, n, cols * n * 3)
        summed = strips[:, 0].copy()
        for k in range(1, n):
            summed += strips[:, k]
        blocks = summed.reshape(rows, cols, n, 3)
        total = blocks[:, :, 0].copy()
        for k in range(1, n):
            total += blocks[:, :, k]
        return np.take(self._encode, total)


def single_sampled(inner) -> None:
    """Make pyrender's Renderer ``inner`` set up its offscreen framebuffer with
    single-sampled storage instead of 4x multisampling: under supersampling the average
    smooths the edges, as OSMesa's are (on llvmpipe 4x MSAA at the supersampled size
    nearly doubled a frame's cost), and EGL then gives OSMesa's pixels."""
    module = sys.modules[type(inner).__module__]
    configure = inner._configure_main_framebuffer

    def configure_single_sampled() -> None:
        multisampled = module.glRenderbufferStorageMultisample

        def storage(target, _samples, internal_format, width, height):
            return multisampled(target, 0, internal_format, width, height)

        module.glRenderbufferStorageMultisample = storage
        try:
            configure()
        finally:
            module.glRenderbufferStorageMultisample = multisampled

    inner._configure_main_framebuffer = configure_single_sampled
