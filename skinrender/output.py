"""Where frames go: a looping GIF streamed frame by frame, or numbered PNG files.

Every writer puts its files under temporary names in the target folder and renames them
only when the whole run succeeded, so a failed or interrupted run leaves nothing behind.
"""

from __future__ import annotations

import contextlib
import io
import os
import re
import shutil
import tempfile
from pathlib import Path

import numpy as np

from .errors import SkinrenderError

FRAME_PATTERN = re.compile(r"%0?\d*d")


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike):
    """Yield a temporary path beside ``path``; rename it to ``path`` if the block succeeds."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent or ".")
    os.close(fd)
    os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes it private; give it a normal file's mode
    try:
        yield Path(tmp)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


class GifWriter:
    """A looping GIF written as frames arrive: memory stays flat in the number of frames.

    Pillow quantizes and LZW-compresses each frame alone; its image block is spliced into
    one file with its own palette and a delay, so frame k lasts round(100(k+1)/fps) -
    round(100k/fps) centiseconds (the total stays true to fps).
    """

    def __init__(self, path: str | os.PathLike, fps: float):
        self.path = Path(path)
        self.fps = fps
        self._atomic = atomic_path(self.path)
        self._tmp = self._atomic.__enter__()
        self._file = open(self._tmp, "wb")
        self._count = 0

    def append(self, frame: np.ndarray) -> None:
        """Add one (H, W, 3) uint8 frame."""
        from PIL import Image

        image = Image.fromarray(frame).quantize(colors=256, method=Image.Quantize.MEDIANCUT,
                                               dither=Image.Dither.NONE)
        buffer = io.BytesIO()
        image.save(buffer, format="GIF")
        screen, block = split_gif(buffer.getvalue())
        if self._count == 0:
            self._file.write(b"GIF89a" + screen)
            # NETSCAPE2.0 application extension: loop forever.
            self._file.write(b"\x21\xff\x0bNETSCAPE2.0\x03\x01\x00\x00\x00")
        delay = round(100 * (self._count + 1) / self.fps) - round(100 * self._count / self.fps)
        self._file.write(b"\x21\xf9\x04\x00" + max(delay, 1).to_bytes(2, "little") + b"\x00\x00")
        self._file.write(block)
        self._count += 1

    def close(self) -> None:
        """Finish the file and move it to its final name."""
        self._file.write(b"\x3b")
        self._file.close()
        self._atomic.__exit__(None, None, None)

    def abort(self) -> None:
        """Drop the temporary file."""
        self._file.close()
        with contextlib.suppress(BaseException):
            self._atomic.__exit__(SkinrenderError, SkinrenderError("aborted"), None)
        with contextlib.suppress(FileNotFoundError):
            os.unlink(self._tmp)


def split_gif(data: bytes) -> tuple[bytes, bytes]:
    """Split a one-frame GIF into its logical screen descriptor (without a global colour
    table) and one image block that carries that table as its local colour table."""
    if data[:6] not in (b"GIF87a", b"GIF89a"):
        raise ValueError("not a GIF")
    screen = bytearray(data[6:13])
    flags = screen[4]
    pos = 13
    table = b""
    if flags & 0x80:
        size = 3 << ((flags & 0x07) + 1)
        table = data[pos:pos + size]
        pos += size
    screen[4] = flags & 0x70            # keep the colour resolution, drop the global table
    while data[pos] == 0x21:            # skip extensions Pillow wrote
        pos += 2
        while data[pos]:
            pos += data[pos] + 1
        pos += 1
    if data[pos] != 0x2C:
        raise ValueError("no image descriptor")
    descriptor = bytearray(data[pos:pos + 10])
    pos += 10
    if descriptor[9] & 0x80:            # already a local table: keep it as it is
        size = 3 << ((descriptor[9] & 0x07) + 1)
        table, pos = data[pos:pos + size], pos + size
    elif table:
        descriptor[9] = (descriptor[9] & 0x40) | 0x80 | (flags & 0x07)
    end = len(data) - 1 if data[-1] == 0x3B else len(data)
    return bytes(screen), bytes(descriptor) + table + data[pos:end]


class PngWriter:
    """Numbered PNG frames: ``folder/frame_0000.png`` or a pattern such as ``walk_%03d.png``.

    Frames go to a hidden temporary folder beside them and are moved into place at close.
    """

    def __init__(self, pattern: str | os.PathLike):
        pattern = Path(pattern)
        self.folder, self.name_pattern = pattern.parent, pattern.name
        self._staging = Path(tempfile.mkdtemp(prefix=".skinrender-", dir=self.folder))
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
        Image.fromarray(frame).save(self._staging / name, format="PNG", compress_level=1)
        self._names.append(name)

    def close(self) -> None:
        for name in self._names:
            os.replace(self._staging / name, self.folder / name)
        shutil.rmtree(self._staging, ignore_errors=True)

    def abort(self) -> None:
        shutil.rmtree(self._staging, ignore_errors=True)


def write_png(path: str | os.PathLike, image: np.ndarray) -> None:
    """One (H, W, 3) uint8 image as PNG, atomically."""
    from PIL import Image

    with atomic_path(path) as tmp:
        Image.fromarray(image).save(tmp, format="PNG")


def open_frame_writer(target: str | os.PathLike, fps: float):
    """A GifWriter for ``*.gif``, else a PngWriter for a folder or a ``%d`` pattern."""
    target = Path(target)
    if target.suffix.lower() == ".gif":
        return GifWriter(target, fps)
    return PngWriter.for_target(target)
