"""The bundled fish: a textured, skinned, animated glTF character built in code
(skinrender/build/fish.py), checked from the committed assets/fish.glb."""

from __future__ import annotations

import dataclasses
import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

from skinrender.cli import main
from skinrender.scene.frames import render_still
from skinrender.looks import View
from skinrender.gltf import load_document
from skinrender.loading import bundled_model_names, bundled_models_dir, load_model, resolve_model
from skinrender.scene.single import bind_pose_shot, clip_instant_shot
from skinrender.posing import Poser
from skinrender.rig import rest_world

from .conftest import GOLDEN_SIZE, ROOT
from .gltf_tools import validator_reports

FISH = ROOT / "assets" / "fish.glb"
SPINE = ["head", "root", "tail1", "tail2", "tail3", "tail_fin"]


@pytest.fixture(scope="module")
def fish():
    return load_model("fish")


@pytest.fixture(scope="module")
def body(fish):
    (part,) = fish.parts
    return part


def clip(model, name):
    return {c.name: c for c in model.clips}[name]


# --- a bundled model ------------------------------------------------------------------

def test_fish_is_a_bundled_model_file():
    assert "fish" in bundled_model_names()
    assert resolve_model("fish") == bundled_models_dir() / "fish.glb"
    assert load_model("fish").kind == "gltf"


def test_a_local_fish_needs_a_path(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    shutil.copytree(resolve_model("capsule"), tmp_path / "fish")
    shutil.copy(FISH, tmp_path / "fish.glb")
    assert resolve_model("fish") == bundled_models_dir() / "fish.glb"
    assert resolve_model("./fish").resolve() == tmp_path / "fish"
    assert load_model("./fish").kind == "folder"
    assert resolve_model("fish.glb").resolve() == tmp_path / "fish.glb"


def test_small_and_valid():
    assert FISH.stat().st_size < 600_000
    (report,) = validator_reports(FISH)
    assert report["errors"] == 0 and report["warnings"] == 0, report


def test_size_and_heading(body):
    v = body.vertices
    assert len(v) == 4776
    assert v[:, 2].max() == pytest.approx(0.92, abs=1e-6)          # the nose, towards +z
    assert v[:, 2].max() - v[:, 2].min() == pytest.approx(2.13, abs=0.005)
    nose = v[np.argmax(v[:, 2])]
    assert abs(nose[0]) < 1e-6                                     # on the middle plane


def test_a_body_and_five_fins_each_closed(body):
    import trimesh

    # Welded by position (the seam's copies merge), the surface falls apart into closed
    # pieces: the body and its tail, dorsal, anal and two pectoral fins.
    surface = trimesh.Trimesh(body.vertices, body.faces, process=True)
    pieces = surface.split(only_watertight=False)
    assert len(pieces) == 6
    assert all(p.is_watertight and p.is_winding_consistent and p.volume > 0 for p in pieces)
    assert max(pieces, key=lambda p: p.volume).bounds[1][2] == pytest.approx(0.92, abs=1e-6)


def test_seam_copies_share_everything_but_texture_coordinates(fish, body):
    """Vertices at one place (the body's seam and poles) have one normal, one set of
    weights and one morph offset: the seam cannot show. Only their UVs differ."""
    _, first, group = np.unique(body.vertices, axis=0, return_index=True, return_inverse=True)
    group = group.reshape(-1)
    copies = np.flatnonzero(first[group] != np.arange(len(group)))
    assert len(copies) == 46 + 2 * 47          # a seam point per ring, the poles' copies
    original = first[group[copies]]
    dense = fish.joint_weights(body)
    for values in (body.normals, dense, body.morph_positions[0], body.morph_normals[0]):
        np.testing.assert_array_equal(values[copies], values[original])
    (uv,) = body.texcoords
    assert np.all(np.any(uv[copies] != uv[original], axis=1))


# --- the rig and the weights ----------------------------------------------------------

def test_joint_hierarchy_and_inverse_bind_matrices(fish):
    (skin,) = fish.skins
    names = list(fish.skeleton.names)
    joint_names = [names[j] for j in skin.joints]
    assert joint_names == ["root", "head", "tail1", "tail2", "tail3", "tail_fin", "fin_l", "fin_r"]
    parent = {names[j]: names[p] if p >= 0 else None
              for j, p in enumerate(fish.skeleton.parents)}
    assert parent["root"] is None
    assert [parent[n] for n in ("head", "tail1", "fin_l", "fin_r")] == ["root"] * 4
    assert [parent[n] for n in ("tail2", "tail3", "tail_fin")] == ["tail1", "tail2", "tail3"]
    world = rest_world(fish.skeleton)[skin.joints]
    np.testing.assert_allclose(skin.inverse_bind @ world, np.tile(np.eye(4), (8, 1, 1)),
                               atol=1e-6)
    # The spine runs down the fish's middle, from the head back.
    spine = world[[joint_names.index(n) for n in SPINE], :3, 3]
    assert np.all(np.diff(spine[:, 2]) < 0) and np.abs(spine[:, 0]).max() == 0


def test_weights_blend_smoothly_along_the_spine(fish, body):
    dense = fish.joint_weights(body)
    np.testing.assert_allclose(dense.sum(axis=1), 1.0, atol=1e-6)
    assert (dense > 0).sum(axis=1).max() == 3
    names = [fish.skeleton.names[j] for j in fish.skins[0].joints]
    spine = dense[:, [names.index(n) for n in SPINE]].sum(axis=1) > 0.999
    # Most of the spine's vertices share their weight between two or three bones...
    assert np.mean(dense[spine].max(axis=1) < 0.99) > 0.6
    # ...and change smoothly: along any edge, by at most 6 per unit of length (a rigid
    # seam would jump by up to 1 over an edge a few hundredths long).
    edges = body.faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    change = np.abs(dense[edges[:, 0]] - dense[edges[:, 1]]).max(axis=1)
    length = np.linalg.norm(body.vertices[edges[:, 0]] - body.vertices[edges[:, 1]], axis=1)
    assert np.max(change / length) < 6.0
    # The pectoral fins are rigid, each on its own joint.
    for side, sign in (("fin_l", 1), ("fin_r", -1)):
        on_fin = dense[:, names.index(side)] > 0
        assert on_fin.sum() > 100 and np.all(dense[on_fin, names.index(side)] == 1.0)
        assert np.all(np.sign(body.vertices[on_fin, 0]) == sign)


# --- the texture ----------------------------------------------------------------------

def texels(image: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """(V, 3) the texels at (V, 2) glTF UVs (v = 0 is the image's top row)."""
    h, w = image.shape[:2]
    rows = np.clip((uv[:, 1] * h).astype(int), 0, h - 1)
    cols = np.clip((uv[:, 0] * w).astype(int), 0, w - 1)
    return image[rows, cols, :3].astype(int)


def is_orange(colours):
    return (colours[:, 0] > 180) & (colours[:, 0] - colours[:, 2] > 120)


def test_a_png_base_colour_texture_of_at_most_512(body):
    doc = load_document(FISH)
    (image,) = doc.json["images"]
    assert image["mimeType"] == "image/png"
    assert doc.image(0).shape == body.material.texture.image.shape
    assert body.material.texture.image.shape == (512, 512, 4)
    (uv,) = body.texcoords
    assert uv.min() >= 0.0 and uv.max() <= 1.0


def test_the_exports_png_writer_round_trips_through_pillow():
    """The PNG writer of every exported texture (the fish's too: its bytes must not
    depend on Pillow's version): RGB where all is opaque, else RGBA."""
    import io

    from skinrender.exporting.png import png_bytes

    rgba = np.random.default_rng(3).integers(0, 256, (37, 53, 4), dtype=np.uint8)
    rgba[:, :20] = [250, 120, 10, 255]        # runs, as the atlas has, and noise
    opaque = rgba.copy()
    opaque[..., 3] = 255
    for pixels, mode in ((opaque, "RGB"), (rgba, "RGBA")):
        data = png_bytes(pixels)
        assert png_bytes(pixels.copy()) == data
        with Image.open(io.BytesIO(data)) as image:
            assert image.format == "PNG" and image.mode == mode
            np.testing.assert_array_equal(np.asarray(image), pixels[..., :len(mode)])


def test_the_builders_model_is_what_the_file_loads_as(fish):
    """One glTF writer: the fish's builder describes a Model and export writes it; loading
    the file gives that Model back (to float32; only the morph target's name, which the
    loader does not read, is in the file's extras alone)."""
    from skinrender.build.fish import fish_model

    built = fish_model()
    assert built.skeleton.names == fish.skeleton.names
    for key in ("parents", "translations", "rotations", "scales"):     # JSON: exact
        np.testing.assert_array_equal(getattr(fish.skeleton, key), getattr(built.skeleton, key))
    np.testing.assert_array_equal(fish.skins[0].inverse_bind,
                                  built.skins[0].inverse_bind.astype(np.float32))
    (made,), (read,) = built.parts, fish.parts
    for key in ("vertices", "morph_positions", "morph_normals", "morph_weights"):
        np.testing.assert_array_equal(getattr(read, key),
                                      getattr(made, key).astype(np.float32), err_msg=key)
    np.testing.assert_allclose(read.normals, made.normals, atol=1e-7)  # unit again once read
    np.testing.assert_array_equal(read.faces, made.faces)
    np.testing.assert_array_equal(read.joints, made.joints)
    np.testing.assert_allclose(read.weights, made.weights, atol=1e-7)
    np.testing.assert_array_equal(read.texcoords[0], made.texcoords[0].astype(np.float32))
    assert dataclasses.replace(read.material, texture=None) == \
        dataclasses.replace(made.material, texture=None)
    np.testing.assert_array_equal(read.material.texture.image, made.material.texture.image)
    assert read.material.texture.min_filter == made.material.texture.min_filter == 9987
    assert [c.name for c in fish.clips] == [c.name for c in built.clips]
    for a, b in zip(fish.clips, built.clips):
        for x, y in zip(a.channels, b.channels, strict=True):
            assert (x.node, x.path, x.interpolation) == (y.node, y.path, y.interpolation)
            np.testing.assert_array_equal(x.times, y.times.astype(np.float32))
            if x.path == "rotation" and x.interpolation == "LINEAR":   # unit again once read
                np.testing.assert_allclose(x.values, y.values, atol=1e-7)
            else:                            # the spline's exact tangents, to float32
                np.testing.assert_array_equal(x.values, y.values.astype(np.float32))


def test_texture_coordinates_put_the_features_where_they_belong(body):
    """Where the builder puts the pupils and the head's band in 3D, the texels at the
    vertices' UVs are black and white; flipped UVs mostly miss them."""
    from skinrender.build import fish_shape

    image = body.material.texture.image
    (uv,) = body.texcoords
    v = body.vertices
    # The pupils (radius 0.044) look forward from the eyes' centres.
    pupils = [centre + [0.0, 0.0, 0.03] for centre in
              (fish_shape.body_point(fish_shape.EYE_SIGMA, phi)
               for phi in (fish_shape.EYE_PHI, -fish_shape.EYE_PHI))]
    pupil = np.min([np.linalg.norm(v - p, axis=1) for p in pupils], axis=0) < 0.032
    # The head's band is 0.11 wide, curving back above and below the middle line.
    band = (np.abs(v[:, 0]) > 0.12) & (np.abs(v[:, 1] - 0.02) < 0.08) & \
        (np.abs(v[:, 2] - 0.5 + 1.1 * (v[:, 1] - 0.02) ** 2) < 0.03)
    assert pupil.sum() >= 2 and band.sum() >= 4
    assert (v[pupil, 0] > 0).sum() == (v[pupil, 0] < 0).sum()
    dark = lambda c: c.max(axis=1) < 60                    # noqa: E731
    white = lambda c: c.min(axis=1) > 200                  # noqa: E731
    assert dark(texels(image, uv[pupil])).all()
    assert white(texels(image, uv[band])).all()
    flipped_v, flipped_u = uv * [1, -1] + [0, 1], uv * [-1, 1] + [1, 0]
    for wrong in (flipped_v, flipped_u):
        assert not dark(texels(image, wrong[pupil])).any()
    # (The bands go all round the body: flipping v keeps most of them on a band.)
    assert white(texels(image, flipped_u[band])).mean() < 0.2


# --- the clips and the morph target ---------------------------------------------------

def test_two_clips_linear_and_cubic_spline(fish):
    assert [(c.name, c.duration, c.interpolations) for c in fish.clips] == [
        ("swim", pytest.approx(1.2), ("LINEAR",)), ("idle", pytest.approx(3.0), ("CUBICSPLINE",))]
    mesh_node = list(fish.skeleton.names).index("fish")
    for c, step in zip(fish.clips, (0.05, 0.125)):
        assert {ch.node for ch in c.channels if ch.path == "weights"} == {mesh_node}
        for ch in c.channels:
            np.testing.assert_allclose(np.diff(ch.times), step, atol=1e-6)


def test_cubic_spline_tangents_are_the_slopes_of_the_motion(fish):
    """Each key's tangents are the time derivative of the looping motion that the keys
    sample: within 5 % of a five-point difference of the key values (the stencil's own
    error for the fastest motion, 6 keys per cycle, is 3.5 %)."""
    for ch in clip(fish, "idle").channels:
        tangent_in, values, tangent_out = (ch.values[:-1, i] for i in range(3))
        np.testing.assert_array_equal(tangent_in, tangent_out)
        step = ch.times[1] - ch.times[0]
        at = lambda k: np.roll(values, -k, axis=0)          # noqa: E731  (it loops)
        slope = (8 * (at(1) - at(-1)) - (at(2) - at(-2))) / (12 * step)
        scale = np.abs(tangent_out).max()
        assert scale > 0.01, ch
        np.testing.assert_allclose(tangent_out, slope, atol=0.05 * scale)


@pytest.mark.parametrize("name", ["swim", "idle"])
def test_clip_loops_seamlessly_and_moves(fish, body, name):
    c = clip(fish, name)
    for ch in c.channels:                             # the last key is the first
        np.testing.assert_array_equal(ch.values[-1], ch.values[0])
    start, end, middle = (c.sample(fish.skeleton, np.array([t]))
                          for t in (0.0, c.duration, c.duration / 2))
    np.testing.assert_allclose(end.translations, start.translations, atol=1e-6)
    np.testing.assert_allclose(np.abs(np.sum(end.rotations * start.rotations, axis=-1)), 1.0,
                               atol=1e-6)
    node = list(fish.skeleton.names).index("fish")
    np.testing.assert_allclose(end.morph_weights[node], start.morph_weights[node], atol=1e-6)
    poser = Poser(fish)
    first, last, half = (next(poser.pose_frames(p))[0].vertices for p in (start, end, middle))
    np.testing.assert_allclose(last, first, atol=1e-5)
    assert np.abs(half - first).max() > 0.05          # it does move in between


def test_mouth_opens_with_its_morph_target(fish, body):
    doc = json.loads(json.dumps(load_document(FISH).json["meshes"][0]))
    assert doc["extras"]["targetNames"] == ["mouth_open"] and doc["weights"] == [0.0]
    (delta,) = body.morph_positions
    moved = np.linalg.norm(delta, axis=1) > 1e-4
    assert body.vertices[moved, 2].min() > 0.45       # only the front of the head moves
    assert delta[:, 1].min() < -0.1                   # the lower jaw drops
    assert delta[:, 1].max() > 0.01                   # the upper lip rises a little
    lip = body.vertices[np.argmin(delta[:, 1])]
    assert lip[2] > 0.85 and lip[1] < 0.0
    node = list(fish.skeleton.names).index("fish")
    weights = {name: clip(fish, name).sample(fish.skeleton, np.linspace(0, clip(fish, name)
                                                                        .duration, 61))
               .morph_weights[node][:, 0] for name in ("swim", "idle")}
    assert weights["swim"].min() == pytest.approx(0.0, abs=1e-6)
    assert weights["swim"].max() == pytest.approx(0.8, abs=1e-3)
    assert weights["idle"][30] == pytest.approx(1.0, abs=1e-6)   # wide open at T/2


# --- pictures -------------------------------------------------------------------------

GOLDEN_SHOTS = [("fish_bind", None, 0.0), ("fish_swim_0.3", "swim", 0.3),
                ("fish_swim_0.9", "swim", 0.9), ("fish_idle_1.5", "idle", 1.5)]


def fish_picture(model, clip_name, at):
    view = View(GOLDEN_SIZE, backend="osmesa")
    if clip_name is None:
        return render_still(bind_pose_shot(model, view))
    return render_still(clip_instant_shot(model, clip(model, clip_name), at, view))


@pytest.mark.parametrize("name, clip_name, at", GOLDEN_SHOTS)
def test_fish_golden(golden, fish, name, clip_name, at):
    golden(name, fish_picture(fish, clip_name, at))


@pytest.mark.parametrize("flip", [(1, -1), (-1, 1)], ids=["v", "u"])
def test_golden_catches_flipped_texture_coordinates(golden, fish, body, request, flip):
    if request.config.getoption("--update-golden"):
        pytest.skip("updating")
    (uv,) = body.texcoords
    flipped = uv * flip + (np.array(flip) < 0)
    wrong = dataclasses.replace(fish, parts=(dataclasses.replace(body, texcoords=(flipped,)),))
    with pytest.raises(pytest.fail.Exception, match="differs from"):
        golden("fish_bind", fish_picture(wrong, None, 0.0))


def test_play_command_renders_the_fish(tmp_path):
    out = tmp_path / "fish.gif"
    result = CliRunner().invoke(main, ["play", "--model", "fish", "--clip", "swim", "--frames",
                                       "3", "--size", "120x90", "--backend", "osmesa", str(out)])
    assert result.exit_code == 0, result.output
    with Image.open(out) as gif:
        assert gif.n_frames == 3 and gif.size == (120, 90)
        gif.seek(0)
        colours = np.asarray(gif.convert("RGB")).reshape(-1, 3).astype(int)
    assert is_orange(colours).sum() > 500                # textured, not the grey default


def test_readme_gif_is_committed():
    gif = ROOT / "docs" / "images" / "fish_swim.gif"
    models = (ROOT / "docs" / "models.md").read_text()
    assert "skinrender play --model fish --clip swim --size 400x300 --ssaa 3 " \
           "docs/images/fish_swim.gif" in models
    assert "](docs/images/fish_swim.gif)" in (ROOT / "README.md").read_text()
    with Image.open(gif) as image:
        assert image.size == (400, 300)
        assert image.n_frames == round(1.2 * 30)
    assert Path(gif).stat().st_size < 1_500_000
