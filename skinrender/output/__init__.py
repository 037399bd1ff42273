"""Where frames go, one module per format: a looping GIF (:mod:`.gif`), numbered PNG
files (:mod:`.png`); every file written atomically (:mod:`.atomic`)."""

from __future__ import annotations

import os
from pathlib import Path

from .atomic import atomic_path, cannot_write, discard, publish, temporary_beside
from .gif import GifFrameEncoder, GifWriter, colour_keys, split_gif
from .png import FRAME_PATTERN, PngWriter, write_png

__all__ = ["atomic_path", "cannot_write", "discard", "publish", "temporary_beside",
           "GifFrameEncoder", "GifWriter", "colour_keys", "split_gif", "FRAME_PATTERN",
           "PngWriter", "write_png", "open_frame_writer"]


def open_frame_writer(target: str | os.PathLike, fps: float):
    """A GifWriter for ``*.gif``, else a PngWriter for a folder or a ``%d`` pattern."""
    target = Path(target)
    if target.suffix.lower() == ".gif":
        return GifWriter(target, fps)
    return PngWriter.for_target(target)
