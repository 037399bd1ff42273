"""Textures cost what the render needs: `info` reads images' headers only, a load decodes
nothing, a renderer decodes each image once and makes one GL texture of it for all the
parts that use it, and an image larger than the render can show is reduced once, with a
notice. Peak memory is measured in a child process (ru_maxrss), against the same run
with a tiny texture."""

from __future__ import annotations

import io
import json
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from skinrender.gltf import GltfBuilder
from skinrender.loading import load_model

from .conftest import ROOT
from .gltf_scenes import add_mesh, write
from .gltf_tools import png_header
from .test_bad_input import invoke
from .test_gltf_features import QUAD, QUAD_FACES

COLOUR = (200, 60, 30, 255)


def png(width: int, height: int, colour=COLOUR) -> bytes:
    """One colour: a PNG of a few kilobytes however large."""
    out = io.BytesIO()
    Image.new("RGBA", (width, height), colour).save(out, format="PNG")
    return out.getvalue()


def textured(folder, name: str, image: bytes, parts: int = 1) -> object:
    """``parts`` nodes instancing one textured quad (one material, texture and image)."""
    b = GltfBuilder()
    uv = b.add_accessor(np.array([[0, 1], [1, 1], [1, 0], [0, 0]], np.float32))
    image_index = b.add("images", {"bufferView": b.add_buffer_view(image),
                                   "mimeType": "image/png", "name": "big"})
    b.add("textures", {"source": image_index})
    b.add("materials", {"pbrMetallicRoughness": {"baseColorTexture": {"index": 0},
                                                 "metallicFactor": 0.0}, "doubleSided": True})
    add_mesh(b, QUAD, QUAD_FACES, extra={"TEXCOORD_0": uv}, material=0)
    b.json["nodes"] = [{"mesh": 0, "translation": [1.2 * (k % 4), 1.2 * (k // 4), 0.0]}
                       for k in range(parts)]
    b.json["scenes"] = [{"nodes": list(range(parts))}]
    return write(b, folder, name)


PEAK = """
import json, resource, sys
from skinrender.cli import main
try:
    main(sys.argv[1:], prog_name="skinrender", standalone_mode=False)
finally:
    print(json.dumps(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024), file=sys.stderr)
"""


def peak_bytes(*args: str) -> tuple[int, str]:
    """(the peak resident size of a child process running ``skinrender ARGS``, stderr)."""
    result = subprocess.run([sys.executable, "-c", PEAK, *args], capture_output=True, text=True,
                            cwd=ROOT, timeout=120, env={"PYTHONPATH": str(ROOT),
                                                        "PYOPENGL_PLATFORM": "osmesa",
                                                        "PATH": "/usr/bin:/bin"})
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 0, result.stderr
    return json.loads(lines[-1]), "\n".join(lines[:-1])


@pytest.mark.slow       # two child processes and a 9000 x 9000 PNG: about 4 s
def test_info_and_load_decode_no_image(tmp_path):
    """A 9000 x 9000 texture (324 MB as RGBA) is listed from its header: `info` stays
    within 60 MB of its run on a 2 x 2 texture; and a texture whose pixels are broken
    does not stop `info` (drawing it is an error, at the image's pointer)."""
    large = textured(tmp_path, "large", png(9000, 9000))
    small = textured(tmp_path, "small", png(2, 2))
    base, _ = peak_bytes("info", "--model", str(small))
    peak, _ = peak_bytes("info", "--model", str(large))
    assert peak - base < 60e6, f"info took {(peak - base) / 1e6:.0f} MB more"
    data = bytearray(png(64, 64, (1, 2, 3, 255)))
    data[60:-20] = bytes(len(data) - 80)            # the header stays, the pixels go
    broken = textured(tmp_path, "broken", bytes(data))
    result = invoke("info", "--model", str(broken))
    assert result.exit_code == 0, result.output
    assert "image 0 64x64 (image/png)" in result.output
    result = invoke("pose", "--model", str(broken), "--size", "64x48", str(tmp_path / "p.png"))
    assert result.exit_code == 1 and "Traceback" not in result.output
    assert f"{broken}: /images/0: does not decode as an image" in result.stderr


@pytest.mark.slow       # two child processes that render: about 6 s
def test_an_image_on_many_parts_is_decoded_once_and_reduced(tmp_path):
    """A 6000 x 6000 image on 12 parts, posed at 64 x 48: decoded once (144 MB as RGBA),
    reduced once to 250 x 250 (by 24: at most 4 x 64 a side), one GL texture: 261 MB
    more than with a 2 x 2 texture (measured). On main it took 4,455 MB more: a copy, a
    pyrender texture and llvmpipe's texture and mipmaps for every part."""
    large = textured(tmp_path, "large", png(6000, 6000), parts=12)
    small = textured(tmp_path, "small", png(2, 2), parts=12)
    args = ["pose", "--size", "64x48", "--backend", "osmesa"]
    base, _ = peak_bytes(*args, "--model", str(small), str(tmp_path / "small.png"))
    peak, told = peak_bytes(*args, "--model", str(large), str(tmp_path / "large.png"))
    assert peak - base < 400e6, f"the pose took {(peak - base) / 1e6:.0f} MB more"
    assert told.splitlines() == [
        f"skinrender: note: {large}: /images/0 ('big'): the 6000x6000 image is downsampled to "
        "250x250 for a render of 64x48 (textures keep at most 256 pixels a side: 4096, and 4 "
        "times the render's size)"]
    drawn = np.asarray(Image.open(tmp_path / "large.png").convert("RGB")).reshape(-1, 3)
    same = np.asarray(Image.open(tmp_path / "small.png").convert("RGB")).reshape(-1, 3)
    assert np.array_equal(drawn, same)      # one colour, reduced or not: the same frame


def test_parts_share_one_texture_and_supersampling_keeps_more_pixels(tmp_path):
    from skinrender.looks import View, draw_parts
    from skinrender.posing import Poser
    from skinrender.rendering import Renderer

    model = load_model(textured(tmp_path, "quads", png(1200, 30), parts=3))
    assert len({id(p.material.texture.source) for p in model.parts}) == 1
    poser = Poser(model)
    from skinrender.animation import LocalPose

    pose = LocalPose.rest(model.skeleton)
    posed = poser.pose_frame(poser.world(pose), pose, 0)
    for ssaa, side in ((1, 200), (2, 400)):
        with Renderer(draw_parts(model, View((50, 40))), (50, 40), "osmesa",
                      ssaa=ssaa) as renderer:
            renderer.upload(posed)
            textures = {id(b.primitive.material.baseColorTexture) for b in renderer._buffers}
            assert len(textures) == 1
            texture = renderer._buffers[0].primitive.material.baseColorTexture
            assert texture.source.shape[1] == side     # 1200 / ceil(1200 / (4 * 50 * ssaa))


@pytest.mark.parametrize("longest, expected", [(4096, (3, 6)), (2, (1, 2))])
def test_a_texture_of_pixels_reduces_by_whole_factors(longest, expected):
    from skinrender.model import Texture

    pixels = (np.arange(3 * 6 * 4) * 3 % 251).astype(np.uint8).reshape(3, 6, 4)
    pixels[..., 3] = 255
    pixels[0, 3] = (255, 255, 255, 0)               # transparent: lends its block no colour
    reduced = Texture(source=pixels).pixels(longest)
    assert reduced.shape[:2] == expected
    if expected == (1, 2):      # Pillow's reduce(3): each 3 x 3 block's mean, by alpha
        blocks = pixels.reshape(3, 2, 3, 4).transpose(1, 0, 2, 3).reshape(2, 9, 4).astype(float)
        alpha = blocks[..., 3:] / 255
        colour = (blocks[..., :3] * alpha).sum(axis=1) / alpha.sum(axis=1)
        expected_pixels = np.column_stack([colour, blocks[..., 3].mean(axis=1)])
        assert np.abs(reduced[0].astype(float) - expected_pixels).max() <= 2   # 8-bit premultiplied


@pytest.mark.parametrize("side", [10_000, 20_000])
def test_an_image_past_the_pixel_limit_is_listed_and_refused_in_one_line(tmp_path, side):
    """A texture of 100 or 400 million pixels (past Pillow's guard against decompression
    bombs, 89 million, and past twice it): `info` lists it without a warning, drawing it
    is one line that gives the pixels and the limit, and no Python warning is printed."""
    import warnings

    path = textured(tmp_path, "huge", png_header(side, side))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        listed = invoke("info", "--model", str(path))
        posed = invoke("pose", "--model", str(path), str(tmp_path / "out.png"))
    assert [str(w.message) for w in caught] == []
    assert listed.exit_code == 0, listed.output
    if side == 10_000:
        assert "image 0 10000x10000 (image/png)" in listed.output
    assert posed.exit_code == 1
    assert posed.stderr == (f"skinrender: error: {path}: /images/0: does not decode as an "
                            f"image: {side * side:,} pixels, more than the 89,478,485 that "
                            "are decoded (a guard against decompression bombs): make the "
                            "image smaller\n")
    assert not (tmp_path / "out.png").exists()
