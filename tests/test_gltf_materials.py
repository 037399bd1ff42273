"""glTF materials drawn: base colour factor and texture (its UV set and sampler), vertex
colours, alpha modes, and back faces culled unless the material is double-sided."""

from __future__ import annotations

import io

import numpy as np
import pytest
from PIL import Image

from skinrender.looks import View
from skinrender.gltf import GltfBuilder
from skinrender.loading import load_model
from skinrender.scene.single import bind_pose_shot, render_still

from .gltf_scenes import ARRAY_BUFFER, add_mesh, write

QUAD = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
FRONT = [[0, 1, 2], [0, 2, 3]]          # counter-clockwise from +z, where the camera is
BACK = [[0, 2, 1], [0, 3, 2]]
# UV (0, 0) is the image's top-left corner: the quad's top-left vertex (0, 1).
UV = np.array([[0, 1], [1, 1], [1, 0], [0, 0]], float)
# A 2x2 image, nearest-sampled: red top-left, green top-right, blue bottom-left, yellow.
CHECKER = np.array([[[255, 0, 0, 255], [0, 255, 0, 255]],
                    [[0, 0, 255, 255], [255, 255, 0, 255]]], np.uint8)
SIZE = (96, 72)


def png_bytes(pixels: np.ndarray) -> bytes:
    buffer = io.BytesIO()
    Image.fromarray(pixels, "RGBA").save(buffer, format="PNG")
    return buffer.getvalue()


def quad_scene(tmp_path, material: dict | None = None, faces=FRONT, image=None,
               extra_attributes: dict | None = None, name: str = "quad"):
    b = GltfBuilder()
    extra = {k: b.add_accessor(np.asarray(v, np.float32), target=ARRAY_BUFFER)
             for k, v in (extra_attributes or {}).items()}
    if image is not None:
        view = b.add_buffer_view(png_bytes(image))
        b.json["images"] = [{"bufferView": view, "mimeType": "image/png"}]
        b.json["samplers"] = [{"magFilter": 9728, "minFilter": 9728}]     # NEAREST
        b.json["textures"] = [{"source": 0, "sampler": 0}]
    if material is not None:
        b.json["materials"] = [material]
    add_mesh(b, QUAD, faces, [[0, 0, 1.0 if faces is FRONT else -1.0]] * 4, extra=extra,
             material=0 if material is not None else None)
    b.json["nodes"] = [{"mesh": 0}]
    b.json["scenes"] = [{"nodes": [0]}]
    return write(b, tmp_path, name)


def textured_quad(tmp_path, texcoord: int = 0, transform: dict | None = None):
    info = {"index": 0, "texCoord": texcoord}
    if transform is not None:
        info["extensions"] = {"KHR_texture_transform": transform}
    material = {"pbrMetallicRoughness": {"baseColorTexture": info, "metallicFactor": 0.0}}
    uvs = {"TEXCOORD_0": UV if texcoord == 0 else np.zeros((4, 2))}
    if texcoord == 1:
        uvs["TEXCOORD_1"] = UV
    return quad_scene(tmp_path, material, image=CHECKER, extra_attributes=uvs)


def render(path) -> np.ndarray:
    model = load_model(path)
    return render_still(bind_pose_shot(model, View(SIZE, backend="osmesa")))


def covered(image: np.ndarray) -> np.ndarray:
    """(H, W) True where the quad is (not the white background)."""
    return (image.astype(int).sum(axis=2) < 3 * 245)


def dominant(image: np.ndarray, mask: np.ndarray) -> dict[str, np.ndarray]:
    """Pixels by their hue: red, green, blue, yellow -> (n, 2) x, y positions."""
    r, g, b = (image[..., c].astype(int) for c in range(3))
    hues = {"red": (r > g + 60) & (r > b + 60), "green": (g > r + 60) & (g > b + 60),
            "blue": (b > r + 60) & (b > g + 60), "yellow": (r > b + 60) & (g > b + 60)}
    return {k: np.argwhere(v & mask)[:, ::-1] for k, v in hues.items()}


@pytest.mark.parametrize("texcoord", [0, 1])
def test_texture_lands_where_the_uvs_put_it(tmp_path, texcoord):
    image = render(textured_quad(tmp_path, texcoord))
    parts = dominant(image, covered(image))
    assert all(len(v) > 20 for v in parts.values()), {k: len(v) for k, v in parts.items()}
    centre = {k: v.mean(axis=0) for k, v in parts.items()}
    assert centre["red"][0] < centre["green"][0] and centre["blue"][0] < centre["yellow"][0]
    assert centre["red"][1] < centre["blue"][1] and centre["green"][1] < centre["yellow"][1]


def test_base_colour_factor_and_vertex_colours_multiply(tmp_path):
    red = render(quad_scene(tmp_path, {"pbrMetallicRoughness": {
        "baseColorFactor": [1, 0, 0, 1], "metallicFactor": 0}}, name="red"))
    assert len(dominant(red, covered(red))["red"]) > 0.9 * covered(red).sum()
    green = render(quad_scene(tmp_path, {"pbrMetallicRoughness": {"metallicFactor": 0}},
                              extra_attributes={"COLOR_0": [[0, 1, 0, 1]] * 4}, name="green"))
    assert len(dominant(green, covered(green))["green"]) > 0.9 * covered(green).sum()
    both = render(quad_scene(tmp_path, {"pbrMetallicRoughness": {
        "baseColorFactor": [1, 0, 0, 1], "metallicFactor": 0}},
        extra_attributes={"COLOR_0": [[0, 1, 0]] * 4}, name="both"))
    assert not covered(both).any() or both[covered(both)].max(axis=0)[:2].max() < 60


def test_masked_pixels_are_cut_out_and_blended_ones_show_through(tmp_path):
    holes = CHECKER.copy()
    holes[0, :, 3] = 40                     # the top row below the cutoff
    material = {"alphaMode": "MASK", "alphaCutoff": 0.5,
                "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "metallicFactor": 0}}
    opaque = render(textured_quad(tmp_path))
    masked = render(quad_scene(tmp_path, material, image=holes,
                               extra_attributes={"TEXCOORD_0": UV}, name="masked"))
    assert 0.35 < covered(masked).sum() / covered(opaque).sum() < 0.65
    kept = dominant(masked, covered(masked))
    assert len(kept["red"]) == len(kept["green"]) == 0 and len(kept["blue"]) > 20
    blend = {"alphaMode": "BLEND", "pbrMetallicRoughness": {
        "baseColorFactor": [1, 0, 0, 0.5], "metallicFactor": 0}}
    half = render(quad_scene(tmp_path, blend, name="blend"))
    solid = render(quad_scene(tmp_path, dict(blend, alphaMode="OPAQUE"), name="solid"))
    inside = covered(solid)
    # Over white, half-transparent red is lighter in green and blue than opaque red.
    assert half[inside][:, 1].mean() > solid[inside][:, 1].mean() + 60


def test_back_faces_are_culled_unless_double_sided(tmp_path):
    single = render(quad_scene(tmp_path, {"pbrMetallicRoughness": {"metallicFactor": 0}},
                               faces=BACK, name="single"))
    double = render(quad_scene(tmp_path, {"doubleSided": True, "pbrMetallicRoughness": {
        "metallicFactor": 0}}, faces=BACK, name="double"))
    assert not covered(single).any()
    assert covered(double).mean() > 0.1


def test_images_that_nothing_draws_are_not_decoded(tmp_path, monkeypatch):
    """A load decodes no image (the parts' are decoded when a renderer first needs them,
    once): an unused image that does not decode fails nothing, and `info` lists every
    texture from the images' headers, decoding none."""
    from click.testing import CliRunner

    from skinrender.cli import main
    from skinrender.gltf import images

    from .gltf_tools import skinned_builder

    b = skinned_builder()          # its quad draws image 0, 2 x 2
    big = b.add("images", {"bufferView": b.add_buffer_view(png_bytes(
        np.zeros((6, 7, 4), np.uint8))), "mimeType": "image/png"})
    bad = b.add("images", {"bufferView": b.add_buffer_view(b"not an image"),
                           "mimeType": "image/png"})
    for source in (big, bad):
        texture = b.add("textures", {"source": source})
        b.add("materials", {"pbrMetallicRoughness": {"baseColorTexture": {"index": texture}}})
    path = tmp_path / "m.glb"
    path.write_bytes(b.to_glb())
    decoded = []
    decode = images.decode_image
    monkeypatch.setattr("skinrender.gltf.document.decode_image",
                        lambda data, factor=1: decoded.append(data) or decode(data, factor))
    model = load_model(str(path))
    assert decoded == []
    result = CliRunner().invoke(main, ["info", "--model", str(path)])
    assert result.exit_code == 0, result.output
    assert f"image {big} 7x6 (image/png)" in result.output
    assert f"image {bad} that does not decode (image/png)" in result.output
    assert decoded == []
    assert len(model.parts) == 1
    texture = model.parts[0].material.texture
    assert texture.size == (2, 2) and decoded == []
    assert texture.image.shape == (2, 2, 4) and texture.image is texture.image
    assert len(decoded) == 1
