"""A looping GIF streamed frame by frame, exact for frames of at most 256 colours."""

from __future__ import annotations

import contextlib
import io
import os

import numpy as np

from .atomic import cannot_write, check_not_folder, discard, publish, temporary_beside
from .background import BackgroundWriter


class GifWriter(BackgroundWriter):
    """A looping GIF written as frames arrive: memory stays flat in the number of frames.

    Each frame becomes one image block with its own colour table and a delay, so frame k
    lasts round(100(k+1)/fps) - round(100k/fps) centiseconds (the total stays true to fps).
    Encoding runs in a background thread (see :class:`.BackgroundWriter`); see
    :class:`GifFrameEncoder` for what it does.
    """

    def __init__(self, path: str | os.PathLike, fps: float, background: bool = True):
        check_not_folder(path)
        self.fps = fps
        self._tmp = temporary_beside(path)
        try:
            self._file = open(self._tmp, "wb")
        except OSError as e:
            discard(self._tmp)
            raise cannot_write(path, e) from None
        self._encoder = GifFrameEncoder()
        self._count = 0
        super().__init__(path, background)

    def _finish(self) -> None:
        try:
            self._file.write(b"\x3b")
            self._file.close()
        except OSError as e:
            self._discard()
            raise cannot_write(self.path, e) from None
        publish(self._tmp, self.path)

    def _discard(self) -> None:
        with contextlib.suppress(OSError):
            self._file.close()
        discard(self._tmp)

    def _write_frame(self, frame: np.ndarray) -> None:
        screen, block = self._encoder.encode(frame)
        if self._count == 0:
            self._file.write(b"GIF89a" + screen)
            # NETSCAPE2.0 application extension: loop forever.
            self._file.write(b"\x21\xff\x0bNETSCAPE2.0\x03\x01\x00\x00\x00")
        delay = round(100 * (self._count + 1) / self.fps) - round(100 * self._count / self.fps)
        # Graphic control extension; disposal 1 (keep): a frame may redraw only what changed.
        self._file.write(b"\x21\xf9\x04\x04" + max(delay, 1).to_bytes(2, "little") + b"\x00\x00")
        self._file.write(block)
        self._count += 1


class GifFrameEncoder:
    """Frames to GIF image blocks, each drawn over the one before.

    - Only the bounding box of the pixels that differ from what the screen shows after
      the previous frame is encoded (the first frame whole): the rest is right already.
    - A frame of at most 256 colours (rendered grey shading is) is stored exactly, with
      indices into a palette that carries over from frame to frame through a lookup table
      over all 2^24 colours; a frame with more colours is median-cut quantized, and the
      screen then shows the quantized colours, which the next frame's box accounts for.
    """

    def __init__(self):
        self._lut = None                    # (2^24,) uint8 colour key -> palette index
        self._palette: dict[int, int] = {}  # colour key -> palette index
        self._screen = None                 # (H, W) uint32 colour keys on screen now

    def encode(self, frame: np.ndarray) -> tuple[bytes, bytes]:
        """(H, W, 3) uint8 -> the logical screen descriptor and one image block."""
        keys = colour_keys(frame)
        left, top, right, bottom = self._changed_box(keys)
        crop = frame[top:bottom, left:right]
        image = self._exact(keys[top:bottom, left:right])
        if image is None:
            from PIL import Image

            image = Image.fromarray(np.ascontiguousarray(crop)).quantize(
                colors=256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
            if self._screen is not None and self._screen.shape == keys.shape:
                keys = self._screen.copy()   # outside the box the screen is right already
            keys[top:bottom, left:right] = colour_keys(np.asarray(image.convert("RGB")))
        self._screen = keys
        buffer = io.BytesIO()
        image.save(buffer, format="GIF", optimize=False)
        _, block = split_gif(buffer.getvalue())
        if left or top:
            block = block[:1] + left.to_bytes(2, "little") + top.to_bytes(2, "little") + block[5:]
        height, width = frame.shape[:2]
        screen = width.to_bytes(2, "little") + height.to_bytes(2, "little") + b"\x70\x00\x00"
        return screen, block

    def _changed_box(self, keys: np.ndarray) -> tuple[int, int, int, int]:
        """(left, top, right, bottom) of what differs from the screen."""
        height, width = keys.shape
        if self._screen is None or self._screen.shape != keys.shape:
            return 0, 0, width, height
        changed = keys != self._screen
        rows = np.flatnonzero(changed.any(axis=1))
        if not rows.size:
            return 0, 0, 1, 1               # nothing changed: one pixel carries the delay
        cols = np.flatnonzero(changed[rows[0]:rows[-1] + 1].any(axis=0))
        return int(cols[0]), int(rows[0]), int(cols[-1]) + 1, int(rows[-1]) + 1

    def _exact(self, keys: np.ndarray):
        """A 'P' image holding exactly these (h, w) colour keys, or None past 256 colours."""
        from PIL import Image

        present = np.unique(keys[::7, ::7])  # a cheap look first, then every pixel below
        if present.size > 256:
            return None
        if self._lut is None:
            self._lut = np.zeros(1 << 24, dtype=np.uint8)
        indices = self._lut[keys]
        table = np.array(sorted(self._palette, key=self._palette.get), dtype=np.uint32)
        # Stale entries (from before a palette reset) may point past the table: checked.
        if table.size == 0 or int(indices.max()) >= table.size \
                or not np.array_equal(table[indices], keys):
            present = np.unique(keys)
            if present.size > 256:
                return None
            new = [int(k) for k in present if int(k) not in self._palette]
            if len(self._palette) + len(new) > 256:
                self._palette, new = {}, [int(k) for k in present]
            for key in new:
                self._palette[key] = len(self._palette)
            table = np.array(sorted(self._palette, key=self._palette.get), dtype=np.uint32)
            self._lut[table] = np.arange(len(table), dtype=np.uint8)
            indices = self._lut[keys]
        image = Image.fromarray(np.ascontiguousarray(indices), mode="P")
        rgb = np.stack([table >> 16, (table >> 8) & 255, table & 255], axis=1).astype(np.uint8)
        image.putpalette(rgb.tobytes())
        return image


def colour_keys(frame: np.ndarray) -> np.ndarray:
    """(H, W, 3) uint8 -> (H, W) uint32 keys r·2^16 + g·2^8 + b."""
    keys = frame[..., 0].astype(np.uint32) << 16
    keys |= frame[..., 1].astype(np.uint32) << 8
    keys |= frame[..., 2]
    return keys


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
