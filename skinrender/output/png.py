"""PNG output: numbered frame sequences and single images."""

from __future__ import annotations

import os
import re
import shutil
import tempfile
from pathlib import Path

import numpy as np

from .atomic import atomic_path, cannot_write, publish

FRAME_PATTERN = re.compile(r"%(0\d+)?d")   # %d or %0Nd: the frame number in a file name


class PngWriter:
    """Numbered PNG frames: ``folder/frame_0000.png`` or a pattern such as ``walk_%03d.png``.

    Frames go to a hidden temporary folder beside them and are moved into place at close;
    frames of an earlier, longer run under the same pattern are removed then, so the
    folder holds one sequence.
    """

    def __init__(self, pattern: str | os.PathLike):
        pattern = Path(pattern)
        self.folder, self.name_pattern = pattern.parent, pattern.name
        try:
            self._staging = Path(tempfile.mkdtemp(prefix=".skinrender-", dir=self.folder))
        except OSError as e:
            raise cannot_write(pattern, e) from None
        self._names: list[str] = []

    @classmethod
    def for_target(cls, target: str | os.PathLike) -> "PngWriter":
        target = Path(target)
        if target.is_dir():
            return cls(target / "frame_%04d.png")
        return cls(target)

    def append(self, frame: np.ndarray) -> None:
        from PIL import Image

        name = self.name_pattern % len(self._names)
        try:
            Image.fromarray(frame).save(self._staging / name, format="PNG", compress_level=1)
        except OSError as e:
            raise cannot_write(self.folder / name, e) from None
        self._names.append(name)

    def close(self) -> None:
        for name in self._names:
            publish(self._staging / name, self.folder / name)
        for stale in self._earlier_frames():
            stale.unlink()
        shutil.rmtree(self._staging, ignore_errors=True)

    def abort(self) -> None:
        shutil.rmtree(self._staging, ignore_errors=True)

    def _earlier_frames(self) -> list[Path]:
        """Files in the folder that the pattern names with a frame number past this run's."""
        head, tail = FRAME_PATTERN.split(self.name_pattern, maxsplit=1)[::2]
        width = FRAME_PATTERN.search(self.name_pattern)[1]
        # What "%0Nd" % k can give: N digits, or more without a leading zero.
        digits = rf"\d{{{int(width)}}}|[1-9]\d{{{int(width)},}}" if width else r"0|[1-9]\d*"
        numbered = re.compile(re.escape(head) + f"({digits})" + re.escape(tail))
        found = []
        for path in self.folder.iterdir():
            match = numbered.fullmatch(path.name)
            if match and int(match[1]) >= len(self._names) and path.is_file():
                found.append(path)
        return found


def write_png(path: str | os.PathLike, image: np.ndarray) -> None:
    """One (H, W, 3) uint8 image as PNG, atomically."""
    from PIL import Image

    with atomic_path(path) as tmp:
        Image.fromarray(image).save(tmp, format="PNG")
