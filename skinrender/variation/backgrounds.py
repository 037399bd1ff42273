"""``--background PATH``: an image behind the model, or a folder of them, one drawn per
frame and view.

A folder's images are its files with an image suffix (IMAGE_SUFFIXES, any case; hidden
files and subfolders are left out), sorted by name; a folder without any is an error, and
so is a file among them that Pillow cannot identify or that is cut short: all before
anything renders (headers read, a PNG's chunks walked and their checksums verified, a
JPEG's end marker looked for; nothing decoded). Each image is decoded when first drawn, turned upright by its
EXIF orientation, taken as sRGB (an ICC profile is ignored, alpha dropped), and scaled to
cover the frame (:func:`..rendering.backdrop.cover`); the last few scaled images are
kept, so a single background is decoded once per run.
"""

from __future__ import annotations

import contextlib
import io
import os
from collections import OrderedDict
from pathlib import Path

import numpy as np

from ..errors import FormatError, SkinrenderError
from .seeds import BACKGROUND, generator

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".gif", ".tif", ".tiff", ".webp")
CACHED = 4          # scaled images kept (each W x H x 3 bytes at the render size)


def image_files(path: Path) -> list[Path]:
    """A file itself, or a folder's images sorted by name (see the module docstring)."""
    if path.is_dir():
        files = sorted((p for p in path.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES
                        and not p.name.startswith(".") and p.is_file()), key=lambda p: p.name)
        if not files:
            raise SkinrenderError(f"{path}: no images in this folder (files ending "
                                  f"{', '.join(IMAGE_SUFFIXES)})")
        return files
    if path.is_file():
        return [path]
    if os.path.lexists(path):            # a FIFO, a device (a link to /dev/zero), ...
        raise SkinrenderError(f"{path}: not a regular file or a folder")
    raise SkinrenderError(f"{path}: no such file or folder")


def open_image(path: Path):
    """The Pillow image of a file, its header read; a FormatError if it is none."""
    from PIL import Image

    from ..files import read_bytes
    from ..formats._pillow import image_problem

    try:
        with _large_images_allowed():
            return Image.open(io.BytesIO(read_bytes(path)))
    except (Image.UnidentifiedImageError, Image.DecompressionBombError, OSError,
            ValueError) as e:
        raise FormatError(path, image_problem(e, "not an image Pillow can read")) from None


JPEG_END = b"\xff\xd9"       # EOI: a JPEG cut short lacks it


def check_whole(path: Path) -> None:
    """A FormatError unless ``path`` is an image that is all there (see the module
    docstring): what would otherwise fail only when its first frame is drawn."""
    from ..formats._pillow import image_problem

    image = open_image(path)
    data = image.fp.getvalue()      # open_image reads the whole file into a BytesIO
    try:
        with _large_images_allowed():
            image.verify()
    except Exception as e:  # Pillow's verify raises many types for damaged data
        raise FormatError(path, image_problem(e, "the image is damaged")) from None
    finally:
        image.close()
    if image.format == "JPEG" and JPEG_END not in data[-64:]:
        raise FormatError(path, "the image is cut short (a JPEG without its end marker)")


def decode(path: Path) -> np.ndarray:
    """(h, w, 3) uint8 sRGB pixels of an image file, upright."""
    from PIL import Image, ImageOps

    from ..formats._pillow import image_problem

    image = open_image(path)
    try:
        with _large_images_allowed():
            image = ImageOps.exif_transpose(image)
            return np.asarray(image.convert("RGB"))
    except (OSError, ValueError, Image.DecompressionBombError) as e:
        raise FormatError(path, image_problem(e, "cannot decode the image")) from None


@contextlib.contextmanager
def _large_images_allowed():
    """Without Pillow's warning for images past its limit (a photo of 100 megapixels is
    one): a background is the user's own choice, and is reduced as it is scaled. Past
    twice the limit Pillow still refuses it."""
    import warnings

    from PIL import Image

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", Image.DecompressionBombWarning)
        yield


class BackgroundImages:
    """The background images of a run: ``path``, a file or a folder (see the module)."""

    def __init__(self, path: str | os.PathLike):
        self.path = Path(path)
        self.files = image_files(self.path)
        for file in self.files:
            check_whole(file)
        self._scaled: OrderedDict[tuple[Path, tuple[int, int]], np.ndarray] = OrderedDict()

    def choose(self, seed: int, frame: int, view: int) -> Path:
        """The image of frame ``frame`` in view ``view``: for a folder, one drawn
        uniformly from its images."""
        if len(self.files) == 1:
            return self.files[0]
        rng = generator(seed, BACKGROUND, frame, view)
        return self.files[int(rng.integers(len(self.files)))]

    def image(self, file: Path, size: tuple[int, int]) -> np.ndarray:
        """(H, W, 3) uint8 sRGB: ``file`` scaled to cover ``size`` (W, H)."""
        from ..rendering.backdrop import cover

        key = (file, tuple(size))
        if key in self._scaled:
            self._scaled.move_to_end(key)
            return self._scaled[key]
        scaled = cover(decode(file), size)
        scaled.setflags(write=False)
        self._scaled[key] = scaled
        while len(self._scaled) > CACHED:
            self._scaled.popitem(last=False)
        return scaled

    def name(self, file: Path) -> str:
        """How the annotations name ``file``: its path as given on the command line (the
        folder's, joined with the file's name)."""
        return os.fspath(file)
