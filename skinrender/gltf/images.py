"""Images decoded to (H, W, 4) uint8 RGBA with Pillow.

The bytes are decoded for what they are (PNG, JPEG, or any format Pillow reads), whatever
the declared mimeType. Pixels are used as stored: no EXIF rotation, no colour management
(glTF 2.0, 3.8.3). 16-bit greys keep their high byte, as Pillow does for 16-bit colour.
Images over Pillow's decompression-bomb limit (about 89 million pixels) are refused.
"""

from __future__ import annotations

import io
import warnings

import numpy as np


def decode_image(data: bytes) -> np.ndarray:
    """(H, W, 4) uint8 RGBA pixels of an encoded image; ValueError(reason) when it does not
    decode."""
    from PIL import Image

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", Image.DecompressionBombWarning)
            with Image.open(io.BytesIO(data)) as image:
                image.load()
                return _rgba(image)
    except Exception as e:  # Pillow's decoders raise many types for bad data
        raise ValueError(_reason(e)) from None


def image_size(data: bytes) -> tuple[int, int]:
    """(width, height) of an encoded image from its header alone; ValueError(reason)
    when it is not one."""
    from PIL import Image

    try:
        with Image.open(io.BytesIO(data)) as image:
            return image.size
    except Exception as e:
        raise ValueError(_reason(e)) from None


def _rgba(image) -> np.ndarray:
    if image.mode in ("I", "I;16", "I;16B", "I;16L", "I;16N"):
        # Pillow would clip these to 0..255 rather than scale them.
        grey = (np.clip(np.asarray(image), 0, 65535).astype(np.uint32) >> 8).astype(np.uint8)
        out = np.empty(grey.shape + (4,), np.uint8)
        out[..., :3] = grey[..., None]
        out[..., 3] = 255
        return out
    return np.array(image.convert("RGBA"), dtype=np.uint8)


def _reason(e: Exception) -> str:
    text = str(e).splitlines()[0] if str(e) else type(e).__name__
    return text if len(text) <= 100 else text[:97] + "..."
