"""Images decoded to (H, W, 4) uint8 RGBA with Pillow.

The bytes are decoded for what they are (PNG, JPEG, or any format Pillow reads), whatever
the declared mimeType. Pixels are used as stored: no EXIF rotation, no colour management
(glTF 2.0, 3.8.3). 16-bit greys keep their high byte, as Pillow does for 16-bit colour.
Images over Pillow's decompression-bomb limit (about 89 million pixels) are refused.

A :class:`LazyImage` is one image of a document as the model's textures hold it: its size
from the header alone, its pixels decoded the first time a renderer asks, once for every
texture and part that uses it, and reduced once where the renderer can use fewer pixels:
Pillow's ``reduce`` by a whole factor, the mean of each block of factor x factor pixels
on the stored sRGB values (as OpenGL makes the mipmaps of a texture stored as RGBA8),
colours weighted by alpha (Pillow premultiplies RGBA: a transparent pixel lends its
block no colour).

A model goes to ``--jobs`` workers by pickling, and a Document holds memoryviews of its
buffers, which do not pickle: a pickled LazyImage takes along its image's encoded bytes
alone (an :class:`EncodedImage`, which decodes as the document would, with the same
errors), never the document nor pixels already decoded (each worker decodes its own).
"""

from __future__ import annotations

import io
import warnings

import numpy as np

from ..formats._pillow import pillow_reason


def decode_image(data: bytes, factor: int = 1) -> np.ndarray:
    """(H, W, 4) uint8 RGBA pixels of an encoded image, each side divided by ``factor``
    (rounded up: Pillow's reduce, block means); ValueError(reason) when it does not
    decode."""
    from PIL import Image

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", Image.DecompressionBombWarning)
            with Image.open(io.BytesIO(data)) as image:
                image.load()
                if factor == 1:
                    return _rgba(image)
                if image.mode.startswith("I"):
                    rgba = Image.fromarray(_rgba(image), "RGBA")
                elif image.mode == "RGBA":
                    rgba = image            # no copy of what may be hundreds of MB
                else:
                    rgba = image.convert("RGBA")
                return np.asarray(rgba.reduce(factor), dtype=np.uint8).copy()
    except Exception as e:  # Pillow's decoders raise many types for bad data
        raise ValueError(pillow_reason(e, Image.MAX_IMAGE_PIXELS)) from None


class LazyImage:
    """Image ``index`` of Document ``doc``: ``size`` from its header, ``pixels(longest)``
    decoded on first use and kept (read-only), at most ``longest`` pixels a side."""

    def __init__(self, doc, index: int):
        self.doc = doc
        self.index = index
        self.label = f"{doc.path}: /images/{index}"
        name = doc.json["images"][index].get("name")
        if name:
            self.label += f" ({name!r})"
        self._pixels: dict[int, np.ndarray] = {}

    @property
    def size(self) -> tuple[int, int]:
        """(width, height), from the header."""
        return self.doc.image_size(self.index)

    def factor(self, longest: int | None) -> int:
        """The smallest whole factor that brings the longer side to ``longest`` or less."""
        if longest is None:
            return 1
        return max(1, -(-max(self.size) // longest))

    def pixels(self, longest: int | None = None) -> np.ndarray:
        """(H, W, 4) uint8 RGBA, reduced by :meth:`factor` (decoded once per factor)."""
        factor = self.factor(longest)
        if factor not in self._pixels:
            if factor == 1:
                self._pixels[1] = self.doc.image(self.index)
            else:
                self._pixels[factor] = self.doc.image(self.index, factor)
        return self._pixels[factor]

    def __getstate__(self) -> dict:
        state = dict(self.__dict__, _pixels={})
        if not isinstance(self.doc, EncodedImage):
            state["doc"] = EncodedImage(self.doc, self.index)
        return state


class EncodedImage:
    """Image ``index`` of a Document as its encoded bytes, standing in for the document
    where it cannot go (see the module's docstring): the same ``image`` and
    ``image_size``, the same errors naming the file and ``/images/i``."""

    def __init__(self, doc, index: int):
        self.name = doc._name
        self.data = doc.image_bytes(index)

    def image(self, i: int, factor: int = 1) -> np.ndarray:
        try:
            pixels = decode_image(self.data, factor)
        except ValueError as e:
            raise self._error(i, e) from None
        pixels.flags.writeable = False
        return pixels

    def image_size(self, i: int) -> tuple[int, int]:
        try:
            return image_size(self.data)
        except ValueError as e:
            raise self._error(i, e) from None

    def _error(self, i: int, reason: ValueError):
        from ..errors import FormatError
        from ..formats._text import printable

        return FormatError(self.name, printable(f"does not decode as an image: {reason}"),
                           field=f"/images/{i}")


def image_size(data: bytes) -> tuple[int, int]:
    """(width, height) of an encoded image from its header alone; ValueError(reason)
    when it is not one."""
    from PIL import Image

    try:
        with warnings.catch_warnings():     # a size is only a size: decoding refuses it
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            with Image.open(io.BytesIO(data)) as image:
                return image.size
    except Exception as e:
        raise ValueError(pillow_reason(e, Image.MAX_IMAGE_PIXELS)) from None


def _rgba(image) -> np.ndarray:
    if image.mode in ("I", "I;16", "I;16B", "I;16L", "I;16N"):
        # Pillow would clip these to 0..255 rather than scale them.
        grey = (np.clip(np.asarray(image), 0, 65535).astype(np.uint32) >> 8).astype(np.uint8)
        out = np.empty(grey.shape + (4,), np.uint8)
        out[..., :3] = grey[..., None]
        out[..., 3] = 255
        return out
    return np.array(image.convert("RGBA"), dtype=np.uint8)
