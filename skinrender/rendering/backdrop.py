"""A background image behind the model: each frame drawn as if the image, not white, had
been the background the GPU blended the model's edges (and a BLEND material, and the
floor's fade) against.

The colour pass keeps its white clear colour, so that a frame without a background stays
the same to the byte. Its alpha channel carries, instead of pyrender's alpha, how much
of the background shows through each sample, the transmittance T: cleared to 1, set to
0 by an opaque fragment and multiplied by 1 - alpha by a blended one (the blend factors
of the alpha channel only, :func:`transmittance_blending`; the colour's are untouched).
Blending is linear, so a sample's colour is C = P + T · white, P what the layers in
front add; the background B shows as P + T · B = C - T · (white - B). Multisampling
averages C and T alike over a pixel's samples, so the same holds for the resolved pixel
(B being one colour across it); with supersampling it is applied to each sample before
the blocks are averaged in linear light. pyrender blends in sRGB-encoded values, so this
is done there too: the result is what the GPU would have drawn over B. The image itself
is scaled to the frame in linear light (:func:`cover`).
"""

from __future__ import annotations

import contextlib
import sys

import numpy as np

from ..srgb import srgb_decode, srgb_encode


@contextlib.contextmanager
def transmittance_blending(renderer_module):
    """While it lasts, pyrender's renderer (its module ``renderer_module``, whose
    ``glBlendFunc`` it calls per primitive) writes transmittance into the alpha channel
    (see the module docstring): replacing (dst factor ZERO) sets it to 0, anything else
    multiplies it by 1 - the source alpha."""
    gl = sys.modules["OpenGL.GL"]
    blend = renderer_module.glBlendFunc

    def separate(source, destination):
        alpha = gl.GL_ZERO if destination == gl.GL_ZERO else gl.GL_ONE_MINUS_SRC_ALPHA
        gl.glBlendFuncSeparate(source, destination, gl.GL_ZERO, alpha)

    renderer_module.glBlendFunc = separate
    try:
        yield
    finally:
        renderer_module.glBlendFunc = blend


def read_front_rgba(gl, width: int, height: int) -> np.ndarray:
    """(height, width, 4) uint8 of the default framebuffer's front buffer (OSMesa's),
    top row first."""
    gl.glBindFramebuffer(gl.GL_READ_FRAMEBUFFER, 0)
    gl.glReadBuffer(gl.GL_FRONT)
    gl.glPixelStorei(gl.GL_PACK_ALIGNMENT, 1)
    data = gl.glReadPixels(0, 0, width, height, gl.GL_RGBA, gl.GL_UNSIGNED_BYTE)
    return np.frombuffer(data, dtype=np.uint8).reshape(height, width, 4)[::-1].copy()


def composite(rgba: np.ndarray, background: np.ndarray) -> np.ndarray:
    """(H, W, 4) uint8: a frame's sRGB colour drawn over white and its transmittance (255:
    nothing in front) -> (H, W, 3) uint8 over the (H, W, 3) uint8 sRGB ``background``:
    C - round(T · (255 - B) / 255), all in integers (T · (255 - B) + 127 fits 16 bits)."""
    rgba = np.asarray(rgba)
    if rgba.shape[:2] != background.shape[:2]:
        raise ValueError(f"the background is {background.shape[1]}x{background.shape[0]}, "
                         f"the frame {rgba.shape[1]}x{rgba.shape[0]}")
    through = rgba[..., 3:4].astype(np.uint16)
    darker = through * (255 - background.astype(np.uint16))
    darker += 127
    darker //= 255
    colour = rgba[..., :3]
    return (colour - np.minimum(colour, darker.astype(np.uint8))).astype(np.uint8)


# sRGB byte -> linear light, float32 (srgb_decode's values, rounded once)
SRGB_TO_LINEAR = srgb_decode(np.arange(256) / 255.0).astype(np.float32)
BAND_BYTES = 64 << 20       # how much of a large image is in floats at once
REDUCED_PAST = 2            # an image this many times the size it needs is reduced first


def cover(image: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """(h, w, 3) uint8 sRGB image -> (H, W, 3) uint8 sRGB of ``size`` (W, H): scaled to
    cover the frame, keeping its aspect, and cut to it about its centre; the scaling is
    done in linear light (Lanczos, each channel as float32), so that a scaled-down
    pattern keeps its brightness. An image more than twice as large as it needs to be
    (a photo of tens of megapixels behind a small frame) is first reduced by a whole
    factor, block means in linear light, a band of rows at a time: memory stays near
    the image's own bytes, not 16 times them."""
    from PIL import Image

    width, height = size
    h, w = image.shape[:2]
    factor = int(min(w / width, h / height) / REDUCED_PAST)
    if factor >= 2:
        linear = linear_reduced(image, factor)
        h, w = linear.shape[:2]
    else:
        linear = SRGB_TO_LINEAR[image[..., :3]]
    scale = max(width / w, height / h)
    crop_w, crop_h = width / scale, height / scale
    box = ((w - crop_w) / 2, (h - crop_h) / 2, (w + crop_w) / 2, (h + crop_h) / 2)
    channels = [np.asarray(Image.fromarray(np.ascontiguousarray(linear[..., c]), "F")
                           .resize((width, height), Image.Resampling.LANCZOS, box=box))
                for c in range(3)]
    scaled = np.stack(channels, axis=-1)
    return np.round(srgb_encode(scaled) * 255.0).astype(np.uint8)


def linear_reduced(image: np.ndarray, factor: int) -> np.ndarray:
    """(h, w, 3) uint8 sRGB -> (h // factor, w // factor, 3) float32 linear light, each
    pixel the mean of a factor x factor block (the last rows and columns that do not
    fill a block are left out)."""
    rows, columns = image.shape[0] // factor, image.shape[1] // factor
    out = np.empty((rows, columns, 3), np.float32)
    band = max(1, BAND_BYTES // (columns * factor * factor * 3 * 4))     # output rows
    for top in range(0, rows, band):
        n = min(band, rows - top)
        block = image[top * factor:(top + n) * factor, :columns * factor, :3]
        out[top:top + n] = SRGB_TO_LINEAR[block].reshape(n, factor, columns, factor, 3) \
            .mean(axis=(1, 3), dtype=np.float32)
    return out
