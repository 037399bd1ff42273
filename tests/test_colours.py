"""The ogre in colour: colors.dmat read as linear RGBA, the builder's paints following the
primitives, the drawn colours, --material grey over any model, the weights view over
colours, and which light each look gets."""

from __future__ import annotations

import shutil

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

from skinrender.animation import pose_rotations
from skinrender.build import ogre as builder
from skinrender.cli import main
from skinrender.formats import read_dmat, write_dmat
from skinrender.looks import View, draw_parts, lighting
from skinrender.loading import load_model
from skinrender.scene.single import bind_pose_shot, render_still
from skinrender.rendering.lights import HEADLIGHT, THREE_POINT
from skinrender.srgb import srgb_decode

from .conftest import GOLDEN_SIZE, ROOT
from .helpers import mesh, still

SMALL = (120, 90)


@pytest.fixture(scope="module")
def ogre():
    return load_model("ogre")


@pytest.fixture(scope="module")
def capsule():
    return load_model("capsule")


@pytest.fixture(scope="module")
def painted():
    """(V, 3) the ogre's sRGB colours as written, and its rest vertices."""
    folder = ROOT / "assets" / "ogre"
    return read_dmat(folder / "colors.dmat"), load_model("ogre").parts[0].vertices


def test_colors_dmat_becomes_linear_rgba_once_at_load(tmp_path, capsule):
    folder = tmp_path / "capsule"
    shutil.copytree(ROOT / "assets" / "capsule", folder)
    count = len(mesh(capsule).vertices)
    srgb = np.random.default_rng(3).uniform(0, 1, (count, 3)).round(3)
    write_dmat(folder / "colors.dmat", srgb)
    part = mesh(load_model(folder))
    assert part.colors.shape == (count, 4)
    np.testing.assert_allclose(part.colors[:, :3], srgb_decode(srgb), rtol=0, atol=1e-12)
    assert np.all(part.colors[:, 3] == 1.0)
    # sRGB 0.5 is linear 0.214: the conversion is the standard curve, not a copy.
    write_dmat(folder / "colors.dmat", np.full((count, 3), 0.5))
    assert mesh(load_model(folder)).colors[0, 0] == pytest.approx(0.21404, abs=1e-5)
    assert mesh(capsule).colors is None                     # no colors.dmat: none


def test_a_folder_without_colours_renders_as_before(capsule):
    """The capsule has no colors.dmat: the default is the homework's grey and headlight."""
    rotations = pose_rotations(capsule.key_poses, 2)
    default = still(capsule, rotations, SMALL)
    grey = still(capsule, rotations, SMALL, material="grey")
    assert np.array_equal(default, grey)
    assert lighting(draw_parts(capsule, View(SMALL)), View(SMALL)) is HEADLIGHT


def region(vertices: np.ndarray, centre, radius: float) -> np.ndarray:
    """(V,) bool: vertices within radius of centre or of its mirror across x = 0."""
    centre = np.asarray(centre, dtype=float)
    mirror = centre * [-1, 1, 1]
    return (np.linalg.norm(vertices - centre, axis=1) < radius) | \
        (np.linalg.norm(vertices - mirror, axis=1) < radius)


def test_the_paints_follow_the_primitives(painted):
    colours, vertices = painted
    assert colours.shape == (len(vertices), 3) and colours.min() >= 0 and colours.max() <= 1
    tusk_tips = region(vertices, builder.TUSK.b, 0.03)
    eyes = region(vertices, np.asarray(builder.EYEBALL.centre) + [0, 0, 0.04], 0.02)
    fingertips = region(vertices, np.asarray(builder.FINGERTIPS[1].b) + [0, -0.04, 0], 0.02)
    belly = region(vertices, (0.0, 1.0, 0.48), 0.06)
    back = region(vertices, (0.0, 1.3, -0.36), 0.08)
    brow = region(vertices, (0.1, 1.84, 0.4), 0.03)
    skin = ~(tusk_tips | eyes | fingertips | brow)
    for name, mask in [("tusk tips", tusk_tips), ("eyes", eyes), ("fingertips", fingertips),
                       ("belly", belly), ("back", back), ("brow", brow)]:
        assert mask.sum() >= 6, f"no vertices found for the {name}"
    brightness = colours.mean(axis=1)
    assert brightness[tusk_tips].min() > 0.75                    # ivory
    assert brightness[eyes].mean() < 0.15 and brightness[eyes].max() < 0.25   # dark eyes
    assert brightness[fingertips].mean() > 0.65                  # claws
    r, g, b = colours[skin].T
    assert np.mean((g > r) & (g > b)) > 0.9                      # greenish skin
    assert brightness[belly].mean() > brightness[back].mean() + 0.05
    assert brightness[brow].mean() < np.median(brightness[skin]) - 0.1
    # Mottled: the skin of the back varies, but gently.
    wide_back = region(vertices, (0.0, 1.2, -0.3), 0.3) & skin
    assert 0.006 < brightness[wide_back].std() < 0.06
    # Mirror symmetric in where the paints go (the noise is not): the tusks on both sides.
    assert (tusk_tips & (vertices[:, 0] > 0)).sum() > 3 and (tusk_tips & (vertices[:, 0] < 0)).sum() > 3


def test_lips_are_darker_along_the_mouth(painted):
    colours, vertices = painted
    seam = np.maximum(np.abs(builder.MUZZLE.distance(vertices)),
                      np.minimum(np.abs(builder.JAW.distance(vertices)),
                                 np.abs(builder.CHIN.distance(vertices))))
    mouth = (seam < 0.01) & (vertices[:, 2] > 0.42)
    cheeks = (seam > 0.08) & (vertices[:, 2] > 0.3) & (vertices[:, 1] > 1.45) & \
        (vertices[:, 1] < 1.7) & (np.abs(vertices[:, 0]) > 0.2)
    assert mouth.sum() > 5 and cheeks.sum() > 5
    assert colours[mouth].mean() < colours[cheeks].mean() - 0.1


def green_share(image: np.ndarray) -> float:
    """Share of the non-background pixels that are green (g above r and b)."""
    r, g, b = (image[..., c].astype(int) for c in range(3))
    drawn = image.min(axis=2) < 245
    return float(((g > r + 8) & (g > b + 30) & drawn).sum() / max(drawn.sum(), 1))


def test_the_ogre_is_drawn_in_its_colours_and_in_grey_on_request(ogre):
    rotations = pose_rotations(ogre.key_poses, 2)
    coloured = still(ogre, rotations, SMALL)
    grey = still(ogre, rotations, SMALL, material="grey")
    assert green_share(coloured) > 0.8
    drawn = grey.min(axis=2) < 245
    spread = grey.astype(int).max(axis=2) - grey.astype(int).min(axis=2)
    assert drawn.sum() > 500 and spread[drawn].max() <= 2       # grey: r = g = b
    assert lighting(draw_parts(ogre, View(SMALL)), View(SMALL)) is THREE_POINT
    assert lighting(draw_parts(ogre, View(SMALL, material="grey")), View(SMALL)) is HEADLIGHT


def test_material_grey_applies_to_gltf_models():
    fish = load_model("fish")
    own = render_still(bind_pose_shot(fish, View(SMALL, "osmesa")))
    grey = render_still(bind_pose_shot(fish, View(SMALL, "osmesa", material="grey")))
    drawn = grey.min(axis=2) < 245
    spread = grey.astype(int).max(axis=2) - grey.astype(int).min(axis=2)
    assert drawn.sum() > 300 and spread[drawn].max() <= 2
    orange = (own[..., 0].astype(int) > own[..., 2].astype(int) + 80)
    assert orange.sum() > 0.3 * drawn.sum()                      # its own texture otherwise


def test_the_weights_view_shows_weights_over_colours(ogre):
    rotations = pose_rotations(ogre.key_poses, 2)
    over_colours = still(ogre, rotations, SMALL, weights="all")
    over_grey = still(ogre, rotations, SMALL, weights="all", material="grey")
    assert np.array_equal(over_colours, over_grey)
    assert green_share(over_colours) < 0.5
    weights_view = View(SMALL, weights="all")
    assert lighting(draw_parts(ogre, weights_view), weights_view) is HEADLIGHT


def test_pose_writes_the_looks_and_refuses_them_for_an_obj(tmp_path):
    out = tmp_path / "grey.png"
    result = CliRunner().invoke(main, ["pose", "--pose", "2", "--material", "grey", "--size",
                                       "64x48", "--backend", "osmesa", str(out)])
    assert result.exit_code == 0, result.output
    pixels = np.asarray(Image.open(out).convert("RGB")).astype(int)
    assert (pixels.max(axis=2) - pixels.min(axis=2)).max() <= 2
    for option in (["--material", "grey"], ["--floor"], ["--ssaa", "2"]):
        result = CliRunner().invoke(main, ["pose", "--pose", "2", *option,
                                           str(tmp_path / "mesh.obj")])
        assert result.exit_code == 2 and "apply to .png output only" in result.output
    assert not (tmp_path / "mesh.obj").exists()


@pytest.mark.parametrize("name, pose", [("ogre_colours_pose2", 2), ("ogre_colours_pose3", 3)])
def test_golden_colours(golden, ogre, name, pose):
    golden(name, still(ogre, pose_rotations(ogre.key_poses, pose), GOLDEN_SIZE, "osmesa"))
