"""GIF frames of more than 256 colours (textured and coloured renders) through the carried
palette: close to the true frames on real renders, steady where nothing moves, a new
palette only when the colours change, and frames any decoder reads the same."""

from __future__ import annotations

import subprocess

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from PIL import Image, ImageSequence

from skinrender.scene.frames import render_frames
from skinrender.looks import View
from skinrender.loading import load_model
from skinrender.output import GifFrameEncoder, GifWriter, colour_keys
from skinrender.output import palette as palette_module
from skinrender.output.palette import CarriedPalette, nearest_entries
from skinrender.scene.single import play_shot

from .conftest import CORPUS

SIZE = (200, 150)
FRAMES = 24
# Measured at this size (24 frames, OSMesa): mean error over the model's pixels 3.1
# (fish), 1.0 (Fox), 2.2 (CesiumMan); worst pixel 40, 38, 34. Median cut of each frame
# alone, as the encoder did before: worst 61, 53, 37.
MEAN_ERROR, WORST_ERROR = 4.0, 48.0
MODELS = ["fish", "Fox.glb", "CesiumMan.glb"]


@pytest.fixture(scope="module", params=MODELS)
def render(request) -> list[np.ndarray]:
    """FRAMES (H, W, 3) uint8 frames of the model's first clip."""
    name = request.param
    source = name if name == "fish" else CORPUS / "gltf" / name
    if name != "fish" and not source.exists():
        pytest.skip(f"{source} not here")
    model = load_model(source)
    frames = [f.image for f in render_frames(play_shot(model, model.clips[0],
                                                       View(SIZE, "osmesa"), frames=FRAMES))]
    assert min(len(np.unique(colour_keys(f))) for f in frames) > 256   # quantized, all
    return frames


def write(path, frames, fps=30) -> None:
    writer = GifWriter(path, fps=fps, background=False)
    for frame in frames:
        writer.append(frame)
    writer.close()


def decoded(path) -> list[np.ndarray]:
    with Image.open(path) as gif:
        return [np.asarray(f.convert("RGB")).copy() for f in ImageSequence.Iterator(gif)]


def distances(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(H, W) Euclidean RGB distances between two (H, W, 3) uint8 images."""
    return np.sqrt(((a.astype(np.int32) - b) ** 2).sum(axis=-1))


@pytest.fixture
def builds(monkeypatch) -> list[int]:
    """The frames at which a palette was cut: one entry per CarriedPalette.build call, the
    number of the frame being encoded."""
    calls, encoded = [], [0]
    build, encode = CarriedPalette.build, GifFrameEncoder.encode

    def counting(self, frame):
        try:
            return encode(self, frame)
        finally:
            encoded[0] += 1
    monkeypatch.setattr(GifFrameEncoder, "encode", counting)
    monkeypatch.setattr(CarriedPalette, "build",
                        lambda self, keys: (calls.append(encoded[0]), build(self, keys))[1])
    return calls


def test_a_render_comes_back_close(tmp_path, render, builds):
    write(tmp_path / "r.gif", render)
    back = decoded(tmp_path / "r.gif")
    assert len(back) == len(render)
    model = [np.any(f != f[0, 0], axis=-1) for f in render]     # the corner is background
    errors = [distances(got, want) for got, want in zip(back, render)]
    mean = np.mean([e[m].mean() for e, m in zip(errors, model)])
    assert mean < MEAN_ERROR
    assert max(e.max() for e in errors) < WORST_ERROR
    # One palette from the first frame; under the three-point light the Fox's clip turns
    # enough colours to earn one rebuild.
    assert builds[0] == 0 and len(builds) <= 2, f"palettes cut at frames {builds}"


def test_what_does_not_move_does_not_flicker(tmp_path, render, builds):
    """A pixel whose true colour is the same as in the frame before keeps its colour
    (median cut of each frame alone changed 0.5-10 % of the model's unmoved pixels),
    except where a new palette is cut (rarely: see test_a_render_comes_back_close)."""
    write(tmp_path / "s.gif", render)
    back = decoded(tmp_path / "s.gif")
    for k in range(1, len(render)):
        if k in builds:
            continue
        still = np.all(render[k] == render[k - 1], axis=-1)
        flicker = np.any(back[k] != back[k - 1], axis=-1) & still
        assert still.sum() > SIZE[0] * SIZE[1] / 2
        assert not flicker.any(), f"frame {k}: {flicker.sum()} unmoved pixels changed"


def test_new_colours_get_a_new_palette(tmp_path, builds):
    """The fish, then the fish with its channels turned (blue where it was orange): the
    second part is served by a palette of its own, as well as the first by its own."""
    fish = load_model("fish")
    frames = [f.image for f in render_frames(play_shot(fish, fish.clips[0],
                                                       View(SIZE, "osmesa"), frames=8))]
    turned = [np.ascontiguousarray(f[..., [2, 0, 1]]) for f in frames]
    write(tmp_path / "n.gif", frames + turned)
    back = decoded(tmp_path / "n.gif")
    assert len(builds) == 2
    first = np.mean([distances(b, f).mean() for b, f in zip(back[:8], frames)])
    second = np.mean([distances(b, f).mean() for b, f in zip(back[8:], turned)])
    assert second < 1.5 * first


def test_another_decoder_reads_the_same_frames(tmp_path, render):
    """Kept pixels are transparent: ffmpeg's GIF decoder must draw them as Pillow's does."""
    imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg")
    write(tmp_path / "d.gif", render[:8])
    proc = subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-v", "error", "-i",
                           str(tmp_path / "d.gif"), "-fps_mode", "passthrough", "-f",
                           "rawvideo", "-pix_fmt", "rgb24", "-"], capture_output=True,
                          timeout=60)
    assert proc.returncode == 0, proc.stderr.decode()
    theirs = np.frombuffer(proc.stdout, np.uint8).reshape(-1, SIZE[1], SIZE[0], 3)
    ours = np.stack(decoded(tmp_path / "d.gif"))
    assert theirs.shape == ours.shape and np.array_equal(theirs, ours)


def random_frames(count, seed=8, size=(40, 30)) -> list[np.ndarray]:
    """(H, W, 3) frames of new random colours each, dark and light in turn (a new
    palette each)."""
    rng = np.random.default_rng(seed)
    return [rng.integers(128 * (k % 2), 128 * (k % 2) + 128, (size[1], size[0], 3),
                         dtype=np.uint8) for k in range(count)]


def test_colours_past_the_list_limit_are_forgotten_too(tmp_path, monkeypatch, builds):
    """Past FORGET_ALL colours the palette stops listing them and a new palette clears
    the whole table: no colour keeps the entry of the palette before."""
    monkeypatch.setattr(palette_module, "FORGET_ALL", 2000)
    frames = random_frames(6)
    writer = GifWriter(tmp_path / "f.gif", fps=10, background=False)
    palettes = []
    for frame in frames:
        writer.append(frame)
        palettes.append(writer._encoder._carried.colours.copy())
    writer.close()
    assert len(builds) == 6 and writer._encoder._carried._mapped_count <= 2000 + 1200
    for k, (got, want, colours) in enumerate(zip(decoded(tmp_path / "f.gif"), frames, palettes)):
        _, nearest = nearest_entries(want.reshape(-1, 3), colours)
        assert (distances(got, want).ravel() - nearest).max() <= 1.0 + 1e-3, f"frame {k}"


def test_memory_stays_flat_as_new_colours_come(monkeypatch):
    """Every frame brings 1200 new colours; past the list limit the encoder holds no more."""
    import tracemalloc

    from skinrender.output import GifFrameEncoder

    monkeypatch.setattr(palette_module, "FORGET_ALL", 5000)
    rng = np.random.default_rng(9)
    encoder = GifFrameEncoder()
    tracemalloc.start()
    try:
        held = []
        for k in range(40):
            encoder.encode(rng.integers(0, 256, (30, 40, 3), dtype=np.uint8))
            held.append(tracemalloc.get_traced_memory()[0])
    finally:
        tracemalloc.stop()
    assert held[-1] - held[9] < 20_000, f"{held[-1] - held[9]} bytes more after 30 frames"


def test_nearest_entries_are_nearest():
    rng = np.random.default_rng(5)
    colours = rng.integers(0, 256, (255, 3), dtype=np.uint8)
    rgb = rng.integers(0, 256, (20000, 3), dtype=np.uint8)   # more than one chunk
    nearest, found = nearest_entries(rgb, colours)
    every = np.sqrt(((rgb[:, None].astype(float) - colours[None]) ** 2).sum(axis=-1))
    assert np.allclose(found, every.min(axis=1), atol=1e-3)
    assert np.allclose(every[np.arange(len(rgb)), nearest], found, atol=1e-3)


STEPS = st.lists(st.tuples(
    st.integers(0, 29), st.integers(0, 39), st.integers(1, 30), st.integers(1, 40),
    st.sampled_from([1, 30, 256, 400, 3000]), st.booleans(), st.integers(0, 2**32 - 1)),
    min_size=1, max_size=8)


@settings(max_examples=60)
@given(steps=STEPS)
def test_each_pixel_is_as_close_as_the_palette_allows(tmp_path_factory, steps):
    """Any sequence (a box painted in n random colours, the frame's channels turned or
    not): a frame of at most 256 colours comes back exactly, and in a quantized one
    every pixel is as close to its colour as the nearest entry of the palette in use
    (distances are compared rounded to whole numbers: within 1)."""
    path = tmp_path_factory.mktemp("close") / "c.gif"
    rng = np.random.default_rng(7)
    frame = rng.integers(0, 256, (30, 40, 3), dtype=np.uint8)
    writer = GifWriter(path, fps=20, background=False)
    frames, palettes = [], []
    for top, left, height, width, n, turn, seed in steps:
        rng = np.random.default_rng(seed)
        frame = np.ascontiguousarray(frame[..., [2, 0, 1]] if turn else frame)
        box = frame[top:top + height, left:left + width]
        box[...] = rng.integers(0, 256, (n, 3), dtype=np.uint8)[rng.integers(0, n, box.shape[:2])]
        writer.append(frame)
        frames.append(frame.copy())
        palettes.append(writer._encoder._carried.colours.copy())
    writer.close()
    for k, (got, want, colours) in enumerate(zip(decoded(path), frames, palettes)):
        if len(np.unique(colour_keys(want))) <= 256:
            assert np.array_equal(got, want), f"frame {k}"
            continue
        _, nearest = nearest_entries(want.reshape(-1, 3), colours)
        excess = distances(got, want).ravel() - nearest
        assert excess.max() <= 1.0 + 1e-3, f"frame {k}: {excess.max():.2f} past the nearest"
