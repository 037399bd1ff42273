"""Where frames go, one module per format: a looping GIF (:mod:`.gif`), numbered PNG
files (:mod:`.png`), an MP4 or WebM video (:mod:`.video`); every file written atomically
(:mod:`.atomic`). The streaming writers share append(frame), close(), abort()."""

from __future__ import annotations

import os
from pathlib import Path

from .atomic import (atomic_path, cannot_write, check_not_folder, discard, publish,
                     remove_stale, temporary_beside)
from .gif import GifFrameEncoder, GifWriter, colour_keys, split_gif
from .png import FRAME_PATTERN, PngWriter, write_png
from .video import VIDEO_FORMATS, VideoWriter, check_video_size, video_format

__all__ = ["atomic_path", "cannot_write", "check_not_folder", "discard", "publish",
           "remove_stale", "temporary_beside", "GifFrameEncoder", "GifWriter", "colour_keys",
           "split_gif", "FRAME_PATTERN", "PngWriter", "write_png", "VIDEO_FORMATS",
           "VideoWriter", "check_video_size", "video_format", "open_frame_writer"]


def open_frame_writer(target: str | os.PathLike, fps, crf: int | None = None):
    """By the suffix: a GifWriter for ``*.gif``, a VideoWriter for ``*.mp4`` and ``*.webm``
    (``crf``: its quality, None for the default), else a PngWriter for a folder or a
    ``%d`` pattern."""
    target = Path(target)
    if target.suffix.lower() == ".gif":
        return GifWriter(target, fps)
    if video_format(target) is not None:
        return VideoWriter(target, fps, crf)
    return PngWriter.for_target(target)
