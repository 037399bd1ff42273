"""A looping GIF streamed frame by frame, exact for frames of at most 256 colours."""

from __future__ import annotations

import contextlib
import io
import os

import numpy as np

from .atomic import cannot_write, check_not_folder, discard, publish, temporary_beside
from .background import BackgroundWriter
from .palette import CarriedPalette, colour_keys, inexact_error, unpack

TRANSPARENT = 255   # a quantized frame's index for "leave this pixel as it is"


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
        screen, block, transparent = self._encoder.encode(frame)
        if self._count == 0:
            self._file.write(b"GIF89a" + screen)
            # NETSCAPE2.0 application extension: loop forever.
            self._file.write(b"\x21\xff\x0bNETSCAPE2.0\x03\x01\x00\x00\x00")
        delay = round(100 * (self._count + 1) / self.fps) - round(100 * self._count / self.fps)
        # Graphic control extension; disposal 1 (keep): a frame may redraw only what
        # changed, and its transparent index, if any, leaves a pixel as it was.
        flags = 0x04 if transparent is None else 0x05
        self._file.write(b"\x21\xf9\x04" + bytes([flags]) + max(delay, 1).to_bytes(2, "little")
                         + bytes([transparent or 0, 0]))
        self._file.write(block)
        self._count += 1


class GifFrameEncoder:
    """Frames to GIF image blocks, each drawn over the one before.

    - Only the bounding box of the pixels that differ from what the screen shows after
      the previous frame is encoded (the first frame whole): the rest is right already.
    - A frame of at most 256 colours (rendered grey shading is) is stored exactly, with
      indices into a palette that carries over from frame to frame through a lookup table
      over all 2^24 colours.
    - A frame with more colours (textures, vertex colours, antialiased edges) is drawn
      with 255 colours that carry over too (:class:`.CarriedPalette`): a median cut of the
      first such frame, cut again from a later frame only when that frame's colours are
      no longer served well (see :meth:`_palette_for`). Inside the box, a pixel whose
      screen colour is already as close to its true colour as the palette's nearest gets
      the 256th index, transparent, and stays as it is: what does not move does not
      flicker, and the next frame's box accounts for what the screen shows.
    """

    # Cut a new palette when the mean error (Euclidean, 0-255 RGB) of a frame's pixels
    # that it does not hold exactly exceeds RATIO times that on the frame it was cut
    # from, plus MARGIN. On rendered clips that ratio stays under 1.3; a frame of another
    # clip's colours scores 3 to 25 (README, Speed).
    REBUILD_RATIO = 1.5
    REBUILD_MARGIN = 0.5

    def __init__(self):
        self._lut = None                    # (2^24,) uint8 colour key -> palette index
        self._palette: dict[int, int] = {}  # colour key -> palette index
        self._screen = None                 # (H, W) uint32 colour keys on screen now
        self._drawn_for = None              # (H, W) uint32 the true colours they show;
        self._shown_error = None            # (H, W) uint16 how far; None: the screen, 0
        self._carried = CarriedPalette(TRANSPARENT)

    def encode(self, frame: np.ndarray) -> tuple[bytes, bytes, int | None]:
        """(H, W, 3) uint8 -> the logical screen descriptor, one image block and its
        transparent index (None when it has none)."""
        keys = colour_keys(frame)
        if self._screen is not None and self._screen.shape != keys.shape:
            self._screen = self._drawn_for = self._shown_error = None
        left, top, right, bottom = self._changed_box(keys)
        image, transparent = self._exact(keys[top:bottom, left:right]), None
        if image is None:
            image, (left, top), transparent = self._quantized(keys, (left, top, right, bottom))
        else:
            self._screen, self._drawn_for, self._shown_error = keys, None, None
        buffer = io.BytesIO()
        image.save(buffer, format="GIF", optimize=False)
        _, block = split_gif(buffer.getvalue())
        if left or top:
            block = block[:1] + left.to_bytes(2, "little") + top.to_bytes(2, "little") + block[5:]
        height, width = frame.shape[:2]
        screen = width.to_bytes(2, "little") + height.to_bytes(2, "little") + b"\x70\x00\x00"
        return screen, block, transparent

    def _changed_box(self, keys: np.ndarray) -> tuple[int, int, int, int]:
        """(left, top, right, bottom) of what differs from the screen."""
        height, width = keys.shape
        if self._screen is None:
            return 0, 0, width, height
        return bounding_box(keys != self._screen)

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
        image.putpalette(unpack(table).tobytes())
        return image

    def _quantized(self, keys: np.ndarray, box: tuple[int, int, int, int]):
        """The box of (H, W) colour keys through the carried palette: a 'P' image of the
        pixels to redraw, its (left, top) on the screen and its transparent index (the
        pixels that stay as they are)."""
        from PIL import Image

        left, top, right, bottom = box
        crop = keys[top:bottom, left:right]
        palette, errors = self._palette_for(keys, crop)
        indices = palette.indices(crop)
        shown = palette.keys[indices]
        redraw = self._redraw(crop, shown, errors, box)
        x0, y0, x1, y1 = bounding_box(redraw)
        region = (slice(top + y0, top + y1), slice(left + x0, left + x1))
        inner = (slice(y0, y1), slice(x0, x1))
        redraw = redraw[inner]
        np.copyto(self._screen[region], shown[inner], where=redraw)
        np.copyto(self._drawn_for[region], crop[inner], where=redraw)
        np.copyto(self._shown_error[region], errors[inner], where=redraw)
        indices = np.where(redraw, indices[inner], np.uint8(TRANSPARENT))
        image = Image.fromarray(indices, mode="P")
        table = np.zeros((TRANSPARENT + 1, 3), np.uint8)
        table[:len(palette.colours)] = palette.colours
        image.putpalette(table.tobytes())
        return image, (left + x0, top + y0), TRANSPARENT

    def _palette_for(self, keys: np.ndarray, crop: np.ndarray):
        """The carried palette and the (h, w) errors of the crop's colours through it,
        after cutting a new one from the whole frame if it serves them badly (outside the
        box the screen shows the true colours already: the crop is all it must serve)."""
        palette = self._carried
        if not palette.empty:
            errors = palette.errors(crop)
            bound = self.REBUILD_RATIO * palette.built_error + self.REBUILD_MARGIN
            if inexact_error(errors) <= bound:
                return palette, errors
        palette.build(keys)
        return palette, palette.errors(crop)

    def _redraw(self, crop, shown, errors, box) -> np.ndarray:
        """(h, w) bool: the pixels of the box whose screen colour is farther from their
        true colour than the palette's nearest (all of them on a new screen)."""
        left, top, right, bottom = box
        if self._screen is None:
            self._screen = np.zeros(crop.shape, np.uint32)
            self._drawn_for = np.zeros(crop.shape, np.uint32)
            self._shown_error = np.zeros(crop.shape, np.uint16)
            return np.ones(crop.shape, bool)
        if self._drawn_for is None:     # an exact screen: it shows the colours it was for
            self._drawn_for = self._screen.copy()
            self._shown_error = np.zeros(self._screen.shape, np.uint16)
        region = (slice(top, bottom), slice(left, right))
        screen = self._screen[region]
        keep = (screen == shown) | (screen == crop)
        keep |= (self._drawn_for[region] == crop) & (self._shown_error[region] <= errors)
        return ~keep


def bounding_box(mask: np.ndarray) -> tuple[int, int, int, int]:
    """(left, top, right, bottom) of the True pixels of an (h, w) mask; a one-pixel box
    in the corner when there are none (a frame still needs one to carry its delay)."""
    rows = np.flatnonzero(mask.any(axis=1))
    if not rows.size:
        return 0, 0, 1, 1
    cols = np.flatnonzero(mask[rows[0]:rows[-1] + 1].any(axis=0))
    return int(cols[0]), int(rows[0]), int(cols[-1]) + 1, int(rows[-1]) + 1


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
