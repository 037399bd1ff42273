"""A palette carried over GIF frames of more than 256 colours: built by median cut from
one frame, kept while it serves later frames' colours well, every colour's nearest entry
cached, so that a frame costs a few table look-ups instead of a quantization."""

from __future__ import annotations

import numpy as np

FORGET_ALL = 1 << 20  # past this many colours mapped, a new palette clears whole tables
                      # (the list of the colours mapped stops there: memory stays flat)
CHUNK = 8192         # colours mapped at a time
REFINE = 3           # k-means iterations after the median cut


class CarriedPalette:
    """Up to ``size`` colours and, for every 24-bit colour key met since they were chosen,
    its nearest entry and the distance to it (Euclidean in RGB, 0-255 per channel,
    rounded to a whole number).

    The tables cover all 2^24 keys (16 and 32 MiB), so memory is the same whatever the
    frames; they are allocated on the first use.
    """

    def __init__(self, size: int = 255):
        self.size = size
        self.colours = np.zeros((0, 3), np.uint8)   # (P, 3) uint8
        self.keys = np.zeros(0, np.uint32)          # (P,) their colour keys
        self.built_error = 0.0                      # see inexact_error: on the frame built from
        self._index = None                          # (2^24,) uint8 key -> entry
        self._error = None                          # (2^24,) uint16 key -> distance + 1
        self._mapped: list[np.ndarray] | None = []  # the keys mapped; None: too many
        self._mapped_count = 0

    @property
    def empty(self) -> bool:
        return len(self.colours) == 0

    def build(self, keys: np.ndarray) -> None:
        """Choose the palette for these (h, w) uint32 colour keys and forget every colour
        mapped through the previous one."""
        # The median cut of a quarter of the pixels (every other one of every other row:
        # no worse than of all), refined by k-means over every pixel's colour: lower
        # mean and worst errors, measured on rendered clips (README, Speed).
        self.colours = refined(median_cut(keys[::2, ::2], self.size), keys, REFINE)
        self.keys = colour_keys(self.colours)
        self._forget()
        self.built_error = inexact_error(self.errors(keys))

    def _forget(self) -> None:
        """Mark every colour unmapped: 0 in the error table (zeroed pages cost nothing
        until touched, so a GIF of few colours never pays for the whole table)."""
        if self._error is None:
            self._index = np.zeros(1 << 24, np.uint8)
            self._error = np.zeros(1 << 24, np.uint16)
        elif self._mapped is None:
            self._error.fill(0)
        else:
            for keys in self._mapped:
                self._error[keys] = 0
        self._mapped, self._mapped_count = [], 0

    def errors(self, keys: np.ndarray) -> np.ndarray:
        """(h, w) uint16: each key's distance to its nearest entry, mapping new keys."""
        errors = self._error[keys]
        unknown = errors == 0
        if unknown.any():
            self._learn(np.unique(keys[unknown]))
            errors[unknown] = self._error[keys[unknown]]
        errors -= 1
        return errors

    def indices(self, keys: np.ndarray) -> np.ndarray:
        """(h, w) uint8 entries of keys already met (see :meth:`errors`)."""
        return self._index[keys]

    def _learn(self, new: np.ndarray) -> None:
        """Map (N,) new keys to their nearest entries."""
        nearest, distances = nearest_entries(unpack(new), self.colours)
        self._index[new] = nearest
        self._error[new] = np.rint(distances) + 1
        self._mapped_count += len(new)
        if self._mapped_count > FORGET_ALL:
            self._mapped = None
        elif self._mapped is not None:
            self._mapped.append(new)


def inexact_error(errors: np.ndarray) -> float:
    """The mean of the non-zero (h, w) errors: how well the palette serves the colours it
    does not hold, which on rendered clips stays within 1.3 times its value on the
    frame the palette was cut from, whatever the share of the frame they cover."""
    inexact = np.count_nonzero(errors)
    return float(errors.sum(dtype=np.int64)) / inexact if inexact else 0.0


def nearest_entries(rgb: np.ndarray, colours: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(N, 3) colours -> (N,) their nearest of the (P, 3) colours and (N,) float32 the
    distances; in chunks, so that the (chunk, P) products stay small."""
    entries = colours.astype(np.float32)
    # |c - p|^2 = |c|^2 - 2 c.p + |p|^2: the argmin over p needs no |c|^2, and the rest
    # is one product of [c, 1] with [-2p; |p|^2].
    table = np.ascontiguousarray(np.vstack([-2 * entries.T, (entries ** 2).sum(axis=1)]))
    nearest = np.empty(len(rgb), np.intp)
    for start in range(0, len(rgb), CHUNK):
        chunk = np.ones((min(CHUNK, len(rgb) - start), 4), np.float32)
        chunk[:, :3] = rgb[start:start + CHUNK]
        nearest[start:start + CHUNK] = (chunk @ table).argmin(axis=1)
    offsets = rgb.astype(np.float32) - entries[nearest]
    return nearest, np.sqrt((offsets ** 2).sum(axis=1))


def refined(colours: np.ndarray, keys: np.ndarray, iterations: int) -> np.ndarray:
    """Lloyd's iterations (k-means) from the (P, 3) uint8 colours over the colours of the
    (h, w) keys, each weighted by its pixel count: lower mean and worst errors than the
    median cut alone (measured on rendered clips, README)."""
    present, counts = np.unique(keys, return_counts=True)
    rgb = unpack(present)
    entries = colours.astype(np.float64)
    for _ in range(iterations):
        nearest, _ = nearest_entries(rgb, entries)
        weight = np.bincount(nearest, counts, len(entries))
        used = weight > 0
        for channel in range(3):
            sums = np.bincount(nearest, counts * rgb[:, channel], len(entries))
            entries[used, channel] = sums[used] / weight[used]
    return np.clip(np.rint(entries), 0, 255).astype(np.uint8)


def median_cut(keys: np.ndarray, size: int) -> np.ndarray:
    """(size or fewer, 3) uint8: Pillow's median cut of these (h, w) colour keys."""
    from PIL import Image

    image = Image.fromarray(np.ascontiguousarray(unpack(keys)))
    quantized = image.quantize(colors=size, method=Image.Quantize.MEDIANCUT,
                               dither=Image.Dither.NONE)
    used = np.unique(np.asarray(quantized))
    palette = np.frombuffer(bytes(quantized.getpalette()), np.uint8).reshape(-1, 3)
    return np.ascontiguousarray(palette[used])


def colour_keys(frame: np.ndarray) -> np.ndarray:
    """(H, W, 3) uint8 -> (H, W) uint32 keys r·2^16 + g·2^8 + b."""
    keys = frame[..., 0].astype(np.uint32)
    keys <<= 8                          # in place: a third of the time of r << 16 | ...
    keys |= frame[..., 1]
    keys <<= 8
    keys |= frame[..., 2]
    return keys


def unpack(keys: np.ndarray) -> np.ndarray:
    """(...) uint32 keys -> (..., 3) uint8."""
    return np.stack([keys >> 16, (keys >> 8) & 255, keys & 255], axis=-1).astype(np.uint8)
