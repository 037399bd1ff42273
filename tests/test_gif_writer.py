"""The streaming GIF: frames decode back exactly (<= 256 colours), changed-box cropping,
the background encoder, and determinism."""

from __future__ import annotations

import os

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from PIL import Image, ImageSequence

from skinrender.errors import SkinrenderError
from skinrender.output import GifWriter, colour_keys


def decoded(path) -> list[np.ndarray]:
    with Image.open(path) as gif:
        return [np.asarray(f.convert("RGB")).copy() for f in ImageSequence.Iterator(gif)]


def few_colour_frames(count=6, size=(40, 30), seed=1) -> list[np.ndarray]:
    """Grey shading with a moving block, then a frame of new colours, then a repeat."""
    rng = np.random.default_rng(seed)
    frames = []
    for k in range(count):
        grey = np.full(size[::-1], 255, np.uint8)
        grey[5:20, 3 + 3 * k:13 + 3 * k] = rng.integers(0, 200, (15, 10))
        frames.append(np.repeat(grey[..., None], 3, axis=2))
    colours = rng.integers(0, 256, (200, 3), dtype=np.uint8)
    frames.append(colours[rng.integers(0, 200, size[::-1])])      # 200 new colours: a reset
    frames.append(frames[-1].copy())                               # nothing changed
    return frames


@pytest.mark.parametrize("background", [True, False], ids=["thread", "inline"])
def test_few_colours_round_trip_exactly(tmp_path, background):
    frames = few_colour_frames()
    writer = GifWriter(tmp_path / "a.gif", fps=25, background=background)
    for frame in frames:
        writer.append(frame)
    writer.close()
    back = decoded(tmp_path / "a.gif")
    assert len(back) == len(frames)
    for k, (got, want) in enumerate(zip(back, frames)):
        assert np.array_equal(got, want), f"frame {k}"


def test_many_colours_quantized_close(tmp_path):
    rng = np.random.default_rng(2)
    smooth = np.linspace(0, 255, 64 * 48 * 3).reshape(48, 64, 3)
    frames = [np.clip(smooth + rng.normal(0, 3, smooth.shape), 0, 255).astype(np.uint8)
              for _ in range(3)]
    writer = GifWriter(tmp_path / "b.gif", fps=10)
    for frame in frames:
        writer.append(frame)
    writer.close()
    for got, want in zip(decoded(tmp_path / "b.gif"), frames):
        assert np.abs(got.astype(int) - want).mean() < 4


def test_thread_and_inline_give_the_same_bytes(tmp_path):
    frames = few_colour_frames(seed=3)
    for name, background in (("t.gif", True), ("i.gif", False)):
        writer = GifWriter(tmp_path / name, fps=30, background=background)
        for frame in frames:
            writer.append(frame)
        writer.close()
    assert (tmp_path / "t.gif").read_bytes() == (tmp_path / "i.gif").read_bytes()


def test_only_the_changed_box_is_stored(tmp_path):
    frames = few_colour_frames()[:3]
    writer = GifWriter(tmp_path / "c.gif", fps=30)
    for frame in frames:
        writer.append(frame)
    writer.close()
    with Image.open(tmp_path / "c.gif") as gif:
        gif.seek(1)
        left, top, right, bottom = gif.dispose_extent
    assert (left, top) != (0, 0) and right - left < 40 and bottom - top < 30


def test_abort_leaves_nothing(tmp_path):
    writer = GifWriter(tmp_path / "d.gif", fps=30)
    for frame in few_colour_frames():
        writer.append(frame)
    writer.abort()
    assert list(tmp_path.iterdir()) == []


def many_colour_frames(count=6, size=(40, 30), seed=5) -> list[np.ndarray]:
    """Random colours, their left half moving: every frame is quantized (its graphic
    control extension carries a transparent index)."""
    noise = np.random.default_rng(seed).integers(0, 256, (size[1], size[0] + count, 3),
                                                 dtype=np.uint8)
    frames = []
    for k in range(count):
        frame = noise[:, count:].copy()
        frame[:, :size[0] // 2] = noise[:, k:k + size[0] // 2]
        frames.append(frame)
    return frames


@pytest.mark.parametrize("frames", [few_colour_frames, many_colour_frames],
                         ids=["exact", "quantized"])
def test_delays_keep_the_frame_rate(tmp_path, frames):
    writer = GifWriter(tmp_path / "e.gif", fps=30)
    for frame in frames()[:6]:
        writer.append(frame)
    writer.close()
    with Image.open(tmp_path / "e.gif") as gif:
        durations = [f.info["duration"] for f in ImageSequence.Iterator(gif)]
        assert gif.info.get("loop") == 0
    assert durations == [30, 40, 30, 30, 40, 30]


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full")
@pytest.mark.parametrize("background", [True, False], ids=["thread", "inline"])
def test_full_disk_is_one_line_error(tmp_path, background):
    writer = GifWriter(tmp_path / "f.gif", fps=30, background=background)
    writer._file.close()
    writer._file = open("/dev/full", "wb", buffering=0)
    with pytest.raises(SkinrenderError, match=r"f\.gif: cannot write: No space"):
        for frame in few_colour_frames() * 3:
            writer.append(frame)
        writer.close()
    writer.abort()
    assert list(tmp_path.iterdir()) == []


def test_colours_from_before_a_palette_reset_come_back_exactly(tmp_path):
    """200 colours, then 100 new ones (the palette starts over), then one of the first."""
    def image(keys):
        keys = np.asarray(keys, dtype=np.uint32)
        rgb = np.stack([keys >> 16, (keys >> 8) & 255, keys & 255], axis=-1)
        return np.repeat(rgb[None].astype(np.uint8), 4, axis=0)   # (4, N, 3)

    first = image(np.arange(200) * 997)
    second = image(1_000_000 + np.arange(100) * 991)
    third = image(np.concatenate([[150 * 997], 1_000_000 + np.arange(99) * 991]))
    writer = GifWriter(tmp_path / "reset.gif", fps=10, background=False)
    for frame in (first, second, third):
        writer.append(np.ascontiguousarray(np.pad(frame, ((0, 0), (0, 200 - frame.shape[1]), (0, 0)))))
    writer.close()
    back = decoded(tmp_path / "reset.gif")
    assert np.array_equal(back[2][:, :100], third)


def gradient(width=50, height=40, colours=250) -> np.ndarray:
    """(H, W, 3) uint8: a horizontal ramp of ``colours`` distinct colours."""
    levels = np.linspace(0, 1, colours)
    ramp = np.stack([levels * 255, 255 - levels * 200, levels * 120], axis=1).astype(np.uint8)
    index = (np.arange(width * height) * colours // (width * height)).reshape(height, width)
    return ramp[index]


def test_a_frame_after_a_quantized_one_comes_back_exactly(tmp_path):
    """The issue's case: A is the 250-colour gradient plus a 20x20 block of random colours
    (quantized), B the plain gradient; B must not keep A's quantized colours."""
    b = gradient()
    a = b.copy()
    a[10:30, 15:35] = np.random.default_rng(4).integers(0, 256, (20, 20, 3), dtype=np.uint8)
    assert len(np.unique(colour_keys(a))) > 256 >= len(np.unique(colour_keys(b)))
    writer = GifWriter(tmp_path / "q.gif", fps=10, background=False)
    for frame in (a, b, a, b):
        writer.append(frame)
    writer.close()
    back = decoded(tmp_path / "q.gif")
    for k in (1, 3):
        wrong = np.any(back[k] != b, axis=2).sum()
        assert wrong == 0, f"frame {k}: {wrong} wrong pixels"
    # A is no worse than Pillow's median cut of A alone (frame 2 redraws only the block).
    alone = Image.fromarray(a).quantize(colors=256, method=Image.Quantize.MEDIANCUT,
                                        dither=Image.Dither.NONE).convert("RGB")
    bound = np.abs(np.asarray(alone).astype(int) - a).mean()
    for k in (0, 2):
        assert np.abs(back[k].astype(int) - a).mean() <= bound + 1e-9, f"frame {k}"


FRAME_STEPS = st.lists(st.tuples(
    st.integers(0, 39), st.integers(0, 49), st.integers(1, 40), st.integers(1, 50),
    st.sampled_from([1, 2, 30, 255, 400, 2000]), st.integers(0, 2**32 - 1)),
    min_size=1, max_size=6)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(steps=FRAME_STEPS, background=st.booleans())
def test_any_sequence_decodes_to_its_frames(tmp_path_factory, steps, background):
    """Each frame is the last with a box painted in n random colours: frames of at most
    256 colours come back exactly, others close (median cut of random colours)."""
    path = tmp_path_factory.mktemp("seq") / "s.gif"
    frame, frames = gradient(colours=200), []
    for top, left, height, width, n, seed in steps:
        rng = np.random.default_rng(seed)
        palette = rng.integers(0, 256, (n, 3), dtype=np.uint8)
        frame = frame.copy()
        box = frame[top:top + height, left:left + width]
        box[...] = palette[rng.integers(0, n, box.shape[:2])]
        frames.append(frame)
    writer = GifWriter(path, fps=20, background=background)
    for f in frames:
        writer.append(f)
    writer.close()
    back = decoded(path)
    assert len(back) == len(frames)
    for k, (got, want) in enumerate(zip(back, frames)):
        if len(np.unique(colour_keys(want))) <= 256:
            assert np.array_equal(got, want), f"frame {k}"
        else:
            error = np.abs(got.astype(int) - want)
            assert error.mean() < 12, f"frame {k}"
