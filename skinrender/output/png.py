"""PNG output: numbered frame sequences, published whole or not at all
(:class:`.sequence.StagedSequence`), and single images."""

from __future__ import annotations

import os

import numpy as np

from .atomic import atomic_path
from .sequence import FRAME_PATTERN, StagedSequence, sequence_pattern

__all__ = ["FRAME_PATTERN", "PngWriter", "save_png", "sequence_pattern", "write_png"]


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
    """An image as a PNG file, quickly (zlib level 1: frames are many, and large)."""
    from PIL import Image

    Image.fromarray(image).save(path, format="PNG", compress_level=1)


def write_png(path: str | os.PathLike, image: np.ndarray) -> None:
    """One (H, W, 3) uint8 image as PNG, atomically."""
    from PIL import Image

    with atomic_path(path) as tmp:
        Image.fromarray(image).save(tmp, format="PNG")
