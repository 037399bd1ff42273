"""Seeded variation: random views, a varied key light and background images, each draw
from its own generator of (seed, what, frame, view); the same seed gives the same bytes
in any process, and the renderer takes a new lighting or background without rebuilding."""

from __future__ import annotations

import dataclasses
import json
import os
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from skinrender.errors import FormatError, SkinrenderError
from skinrender.loading import load_model
from skinrender.looks import View, draw_parts, make_renderer
from skinrender.rendering import Renderer
from skinrender.rendering.backdrop import cover
from skinrender.rendering.lights import HEADLIGHT, THREE_POINT, direction_to
from skinrender.variation import BackgroundImages, colour_temperature, generator, varied
from skinrender.variation.lights import (KELVIN, MAX_TURN, SCALES, direction_of,
                                         light_record, turned_on_cap)
from skinrender.variation.views import random_views, view_angles

from .conftest import ROOT
from .test_depth import first_frame, rest_parts


def test_random_views_are_in_range_and_each_views_own():
    views = random_views(3, 64)
    azimuths, elevations = np.array(views).T
    assert ((0 <= azimuths) & (azimuths < 360)).all()
    assert ((-10 <= elevations) & (elevations <= 45)).all()
    assert azimuths.std() > 80 and elevations.std() > 10             # spread, not stuck
    assert random_views(3, 4) == views[:4]                           # view i is view i's
    assert random_views(4, 4) != views[:4]
    with pytest.raises(ValueError):
        random_views(3, 0)


def test_generators_depend_on_their_words_only():
    first = generator(9, 2, 5, 1).random(3)
    for other in (generator(9, 2, 5, 0), generator(9, 3, 5, 1), generator(8, 2, 5, 1)):
        other.random(10)
    assert np.array_equal(generator(9, 2, 5, 1).random(3), first)
    assert not np.array_equal(generator(9, 2, 6, 1).random(3), first)
    with pytest.raises(ValueError):
        generator(-1, 2)


def test_view_angles_invert_the_view_direction():
    from skinrender.rendering.camera import look_at, view_direction

    for azimuth, elevation in ((0.0, 0.0), (123.4, 33.0), (359.0, -9.5)):
        pose = look_at(np.array([1.0, 2, 3]) + 7 * view_direction(azimuth, elevation),
                       np.array([1.0, 2, 3]))
        assert view_angles(pose, [1, 2, 3]) == pytest.approx((azimuth, elevation))


def test_the_key_light_turns_uniformly_on_its_cap():
    """Within 30 degrees, the share within 15 degrees is the caps' area ratio."""
    rng = np.random.default_rng(0)
    start = direction_of(-40.0, 50.0)
    turned = np.array([turned_on_cap(start, rng) for _ in range(4000)])
    angles = np.degrees(np.arccos(np.clip(turned @ start, -1, 1)))
    assert angles.max() <= MAX_TURN + 1e-9 and np.allclose(np.linalg.norm(turned, axis=1), 1)
    expected = (1 - np.cos(np.radians(15))) / (1 - np.cos(np.radians(30)))
    assert abs(np.mean(angles < 15) - expected) < 0.03
    assert np.linalg.norm(turned.mean(axis=0) / np.linalg.norm(turned.mean(axis=0))
                          - start) < 0.02                            # no side preferred


def test_colour_temperatures_are_warm_to_cool_at_luminance_one():
    luminance = np.array([0.2126, 0.7152, 0.0722])
    colours = np.array([colour_temperature(k) for k in np.linspace(*KELVIN, 11)])
    assert np.allclose(colours @ luminance, 1.0)
    assert np.all(np.diff(colours[:, 0] / colours[:, 2]) < 0)        # redder when warmer
    assert colours[0, 0] > colours[0, 2] and colours[-1, 2] > colours[-1, 0]
    assert np.allclose(colour_temperature(6500), 1.0, atol=0.05)     # about sRGB's white
    with pytest.raises(ValueError):
        colour_temperature(1000)


@pytest.mark.parametrize("lighting", [THREE_POINT, HEADLIGHT])
def test_a_varied_lighting_changes_the_key_light_only(lighting):
    key = lighting.key or lighting.lights[0]
    pose = np.eye(4)
    for view in range(5):
        changed = varied(lighting, 11, view)
        assert changed == varied(lighting, 11, view)
        new = next(light for light in changed.lights if light.name == key.name)
        assert [l for l in changed.lights if l.name != key.name] == \
               [l for l in lighting.lights if l.name != key.name]
        assert new.kind == key.kind and new.shadow == key.shadow
        assert SCALES[0] <= new.intensity / key.intensity <= SCALES[1]
        angle = np.degrees(np.arccos(np.clip(direction_to(new, pose) @ direction_to(key, pose),
                                             -1, 1)))
        assert 0 < angle <= MAX_TURN + 1e-9
        assert new.colour != key.colour
        record = light_record(changed, pose)
        assert record["intensity"] == new.intensity and record["colour"] == list(new.colour)
    assert varied(lighting, 11, 0) != varied(lighting, 11, 1)


def test_the_renderer_takes_a_new_lighting_without_rebuilding():
    """A varied key light (here the three-point rig's) changes the frame; the original
    lighting set again gives the bytes of a renderer made with it; a warm light reddens
    the picture; a lighting of other lights is refused."""
    model = load_model("fish")
    frame = first_frame(model, size=(96, 72))
    posed = rest_parts(model)
    with make_renderer(model, View((96, 72), "osmesa")) as renderer:
        renderer.set_camera(frame.camera.pose)
        original = renderer.lighting
        plain = renderer.render(posed)
        renderer.set_lighting(varied(original, 5, 0))
        changed = renderer.render(posed)
        warm = dataclasses.replace(original, lights=tuple(
            dataclasses.replace(light, colour=colour_temperature(4000))
            for light in original.lights))
        renderer.set_lighting(warm)
        reddish = renderer.render(posed)
        renderer.set_lighting(original)
        again = renderer.render(posed)
        with pytest.raises(ValueError):
            renderer.set_lighting(HEADLIGHT)
    assert (changed != plain).any(axis=2).mean() > 0.05
    assert np.array_equal(again, plain)
    drawn = (plain != 255).any(axis=2)
    red_blue = lambda image: image[drawn, 0].mean() - image[drawn, 2].mean()  # noqa: E731
    assert red_blue(reddish) > red_blue(again) + 10


def write_images(folder, count=3):
    folder.mkdir(exist_ok=True)
    colours = [(200, 30, 30), (30, 200, 30), (30, 30, 200), (250, 250, 0)]
    for i in range(count):
        Image.fromarray(np.full((30 + 10 * i, 50, 3), colours[i], np.uint8)).save(
            folder / f"bg{i}.{['png', 'jpg', 'PNG'][i % 3]}")
    (folder / ".hidden.png").write_bytes(b"not an image")
    (folder / "notes.txt").write_text("not an image either")
    return folder


def test_a_background_folder_is_its_images_by_name_drawn_per_frame_and_view(tmp_path):
    images = BackgroundImages(write_images(tmp_path / "bg"))
    assert [f.name for f in images.files] == ["bg0.png", "bg1.jpg", "bg2.PNG"]
    picks = [images.choose(1, k, v).name for k in range(30) for v in range(2)]
    assert set(picks) == {"bg0.png", "bg1.jpg", "bg2.PNG"}
    assert picks == [images.choose(1, k, v).name for k in range(30) for v in range(2)]
    assert [images.choose(1, 29 - k, 1).name for k in range(30)] == picks[1::2][::-1]
    single = BackgroundImages(tmp_path / "bg" / "bg1.jpg")
    assert {single.choose(1, k, 0).name for k in range(5)} == {"bg1.jpg"}
    first = images.image(images.files[0], (64, 48))
    assert first.shape == (48, 64, 3) and images.image(images.files[0], (64, 48)) is first


def test_a_folder_without_images_or_with_a_broken_one_is_refused_before_rendering(tmp_path):
    empty = tmp_path / "empty"
    empty.mkdir()
    (empty / "readme.txt").write_text("x")
    with pytest.raises(SkinrenderError, match="no images in this folder"):
        BackgroundImages(empty)
    with pytest.raises(SkinrenderError, match="no such file or folder"):
        BackgroundImages(tmp_path / "missing")
    broken = write_images(tmp_path / "broken", 2)
    (broken / "zz.png").write_bytes(b"\x89PNG but no more")
    with pytest.raises(FormatError, match="zz.png: not an image") as info:
        BackgroundImages(broken)
    assert "object at 0x" not in str(info.value)      # Pillow's stream, an address
    os.mkfifo(tmp_path / "fifo.png")
    (tmp_path / "zero.png").symlink_to("/dev/zero")
    for special in ("fifo.png", "zero.png"):             # there, but not files to read
        with pytest.raises(SkinrenderError, match=f"{special}: not a regular file or a "
                                                  "folder"):
            BackgroundImages(tmp_path / special)


def test_a_background_past_the_pixel_limit_is_a_usage_error_in_one_line(tmp_path):
    """400 million pixels (past twice Pillow's guard, which a background may reach: a
    photo of 100 megapixels is one) is refused before anything renders, saying how many
    and the limit; 100 million is opened without a Python warning (this one then fails
    to decode: it holds no pixels)."""
    import warnings

    from .gltf_tools import png_header
    from .test_bad_input import invoke

    (tmp_path / "huge.png").write_bytes(png_header(20_000, 20_000))
    (tmp_path / "large.png").write_bytes(png_header(10_000, 10_000))
    out = tmp_path / "out"
    walk = ["walk", "--model", "capsule", "--frames", "2", "--size", "32x24", "--background"]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        huge = invoke(*walk, str(tmp_path / "huge.png"), str(out) + "/")
        large = invoke(*walk, str(tmp_path / "large.png"), str(out) + "/")
    assert [str(w.message) for w in caught] == []
    assert huge.exit_code == 2
    assert huge.stderr.startswith("skinrender: error: Invalid value for '--background': ")
    assert (f"{tmp_path / 'huge.png'}: 400,000,000 pixels, more than the 178,956,970 that "
            "are decoded (a guard against decompression bombs): make the image smaller"
            in huge.stderr)
    assert large.exit_code == 1 and len(large.stderr.splitlines()) == 1, large.stderr
    assert f"{tmp_path / 'large.png'}: cannot decode the image" in large.stderr
    assert not out.exists()


def test_cover_scales_in_linear_light_and_cuts_about_the_centre():
    """A wide image loses its sides, a tall one its top and bottom; a fine black and
    white check scaled down comes out at half the light (sRGB 188), not half the code."""
    wide = np.zeros((10, 40, 3), np.uint8)
    wide[:, :10], wide[:, 10:30], wide[:, 30:] = (255, 0, 0), (0, 255, 0), (0, 0, 255)
    out = cover(wide, (20, 10))                       # the middle half: all green
    assert (np.abs(out.astype(int) - (0, 255, 0)) <= 2).all()
    tall = np.zeros((40, 10, 3), np.uint8)
    tall[:10], tall[30:] = 255, 255
    assert (cover(tall, (10, 10)) <= 2).all()
    check = np.indices((64, 64)).sum(axis=0) % 2 * 255
    out = cover(np.repeat(check[..., None], 3, axis=2).astype(np.uint8), (16, 16))
    assert abs(np.median(out) - 188) <= 2


def test_a_large_image_is_reduced_first_in_linear_light_to_the_same_picture(monkeypatch):
    """An image many times the frame's size is block-reduced before the Lanczos
    scaling: the same picture (within 2 levels) as scaling it whole, a fine check (blue)
    still at half the light, and the same bytes however many rows are in floats at
    once."""
    from skinrender.rendering import backdrop

    rows, columns = np.indices((900, 1200))
    big = np.stack([columns * 255 // 1199, rows * 255 // 899, (rows + columns) % 2 * 255],
                   axis=-1).astype(np.uint8)
    reduced = cover(big, (40, 30))
    monkeypatch.setattr(backdrop, "BAND_BYTES", 1 << 16)         # many bands
    assert np.array_equal(cover(big, (40, 30)), reduced)
    monkeypatch.setattr(backdrop, "REDUCED_PAST", 10 ** 9)        # scaled whole
    whole = cover(big, (40, 30))
    assert np.abs(reduced.astype(int) - whole).max() <= 2
    assert np.abs(reduced[..., 2].astype(int) - 188).max() <= 2
    assert reduced[0, 0, 0] < 10 and reduced[-1, -1, 0] > 245        # the gradients


def test_the_background_is_behind_the_model_and_nothing_else_changes():
    """Over a background the model's pixels are the plain frame's, the rest the image;
    the depth and the triangle pass are untouched; None gives the plain bytes again."""
    model = load_model("fish")
    frame = first_frame(model, size=(96, 72))
    posed = rest_parts(model)
    with Renderer(draw_parts(model, View((96, 72))), (96, 72), "osmesa") as renderer:
        renderer.set_camera(frame.camera.pose)
        plain = renderer.render(posed)
        depth, ids = renderer.depth(), renderer.triangles()
        backdrop = (np.indices((72, 96, 3)).sum(axis=0) * 7 % 256).astype(np.uint8)
        renderer.set_background(backdrop)
        over = renderer.render(posed)
        assert np.array_equal(renderer.depth(), depth)
        assert np.array_equal(renderer.triangles(), ids)
        with pytest.raises(ValueError):
            renderer.set_background(backdrop[:10])
        renderer.set_background(None)
        assert np.array_equal(renderer.render(posed), plain)
    surface = depth > 0
    assert np.array_equal(over[surface], plain[surface])      # OSMesa: no blended edges
    assert np.array_equal(over[~surface], backdrop[~surface])


def test_the_same_seed_gives_the_same_bytes_in_any_process(tmp_path):
    """Views, lights, background choices, frames, flow, normals and parts of a seeded
    run: the same here and in a process of another hash seed; another seed differs."""
    folder = write_images(tmp_path / "bg")
    from .variation_check import run

    hash_seed = "4242" if os.environ.get("PYTHONHASHSEED") != "4242" else "17"
    proc = subprocess.run([sys.executable, str(ROOT / "tests" / "variation_check.py"), "1",
                           str(folder)], cwd=ROOT, capture_output=True, text=True,
                          timeout=120, env={**os.environ, "PYTHONHASHSEED": hash_seed})
    assert proc.returncode == 0, proc.stderr
    here = json.loads(json.dumps(run(1, str(folder))))
    assert here == json.loads(proc.stdout)
    other = run(2, str(folder))
    assert other["views"] != here["views"]
    assert all(other[key][1] != here[key][1] for key in ("0/0", "0/1", "1/0", "1/1"))


def test_a_frames_record_says_where_from_what_behind_and_which_light():
    import json as json_

    from skinrender.rendering.camera import look_at, view_direction
    from skinrender.variation.records import frame_variation, run_variation

    lighting = varied(THREE_POINT, 3, 1)
    pose = look_at(5 * view_direction(200.0, 30.0), np.zeros(3))
    record = json_.loads(json_.dumps(frame_variation(pose, np.zeros(3), "bg/a.png", lighting)))
    assert record["azimuth"] == pytest.approx(200.0) and record["elevation"] == pytest.approx(30)
    assert record["background"] == "bg/a.png"
    key = lighting.key
    assert record["light"]["colour"] == list(key.colour)
    assert record["light"]["direction_world"] == pytest.approx(direction_to(key, pose).tolist())
    assert run_variation(7, ("a", "b")) == {"seed": 7, "part_names": ["a", "b"]}


def test_random_views_option_values():
    from skinrender.variation.views import random_count

    assert random_count("random:4") == 4 and random_count("4") is None
    for bad in ("random:0", "random:", "random:-1", "random:361", "random:2.5"):
        with pytest.raises(ValueError, match="1 to 360"):
            random_count(bad)
