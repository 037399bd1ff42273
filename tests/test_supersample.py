"""Supersampling: blocks averaged in linear light, the supersampled frame is the big frame
averaged down, a draw at the output size stays possible, overlays are drawn after, and
EGL and OSMesa agree under it."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from skinrender.animation import pose_rotations
from skinrender.looks import View, draw_parts
from skinrender.loading import load_model
from skinrender.scene.single import key_pose_shot
from skinrender.posing import Poser
from skinrender.rendering import Renderer, egl_available
from skinrender.rendering.supersample import Downsampler
from skinrender.srgb import srgb_decode, srgb_encode

from .conftest import GOLDEN_SIZE, ROOT
from .helpers import still


@pytest.mark.parametrize("factor", [2, 3])
def test_a_block_of_one_colour_keeps_it_for_every_code(factor):
    codes = np.arange(256, dtype=np.uint8)
    image = np.repeat(np.repeat(np.stack([codes, codes[::-1], codes], axis=1)[None], factor,
                                axis=0), factor, axis=1)          # (f, 256 f, 3)
    out = Downsampler(factor)(image)
    assert out.shape == (1, 256, 3)
    assert np.array_equal(out[0], np.stack([codes, codes[::-1], codes], axis=1))


def test_blocks_are_averaged_in_linear_light():
    # Half black, half white: half the light, which sRGB codes as 188, not 128.
    block = np.array([[[0] * 3, [255] * 3], [[255] * 3, [0] * 3]], dtype=np.uint8)
    assert Downsampler(2)(block)[0, 0].tolist() == [188, 188, 188]


@pytest.mark.parametrize("factor", [2, 3])
def test_any_block_is_within_one_code_of_the_exact_mean(factor):
    image = np.random.default_rng(factor).integers(0, 256, (12 * factor, 20 * factor, 3),
                                                   dtype=np.uint8)
    exact = srgb_encode(srgb_decode(image / 255.0).reshape(12, factor, 20, factor, 3)
                        .mean(axis=(1, 3))) * 255
    out = Downsampler(factor)(image).astype(float)
    assert np.abs(out - exact).max() <= 0.5 + 1e-9 + 0.5        # rounding, plus the tables
    assert np.abs(out - np.round(exact)).max() <= 1
    assert Downsampler(1)(image) is image


@pytest.fixture(scope="module")
def ogre():
    return load_model("ogre")


def posed_ogre(ogre, size):
    shot = key_pose_shot(ogre, 2, View(size, "osmesa"))
    poser = Poser(ogre)
    pose = shot.clip.sample(ogre.skeleton, shot.timeline.times())
    return shot, poser.pose_frame(poser.world(pose), pose, 0), shot.framed_camera(poser)


def test_a_supersampled_frame_is_the_big_frame_averaged_down(ogre):
    """--ssaa 2 at 80x60 is a 160x120 frame (OSMesa: no multisampling), block-averaged."""
    small, big = still(ogre, pose_rotations(ogre.key_poses, 2), (80, 60), ssaa=2), \
        still(ogre, pose_rotations(ogre.key_poses, 2), (160, 120))
    assert np.array_equal(small, Downsampler(2)(big))
    plain = still(ogre, pose_rotations(ogre.key_poses, 2), (80, 60))
    # Smoother edges: fewer pixels jump straight from the background to the model.
    assert not np.array_equal(small, plain)


def test_a_supersampling_renderer_can_still_draw_at_the_output_size(ogre):
    shot, posed, camera = posed_ogre(ogre, (80, 60))
    parts = draw_parts(ogre, shot.view)
    frames = []
    for ssaa in (1, 3):
        with Renderer(parts, (80, 60), "osmesa", ssaa=ssaa) as renderer:
            renderer.set_camera(camera.pose(0.0))
            renderer.upload(posed)
            frames.append(renderer.draw(supersample=False))
            if ssaa == 3:
                assert renderer.draw().shape == (60, 80, 3)
    assert frames[0].shape == (60, 80, 3)
    # The same picture (llvmpipe's tiles over a larger buffer round one pixel apart).
    difference = np.abs(frames[0].astype(int) - frames[1].astype(int))
    assert difference.max() <= 2 and (difference.max(axis=2) > 0).mean() < 0.002


def test_the_skeleton_is_drawn_after_downsampling(ogre):
    """The overlay's pixels are the same at --ssaa 1 and 3: drawn at the output size,
    after the average (lines and dots stay one pixel sharp)."""
    rotations = pose_rotations(ogre.key_poses, 2)
    overlay = []
    for ssaa in (1, 3):
        with_skeleton = still(ogre, rotations, (120, 90), skeleton=True, ssaa=ssaa)
        without = still(ogre, rotations, (120, 90), ssaa=ssaa)
        changed = np.any(with_skeleton != without, axis=2)
        magenta = (with_skeleton[..., 0] > 200) & (with_skeleton[..., 1] < 60) & \
            (with_skeleton[..., 2] > 200)
        overlay.append((changed, magenta))
    assert overlay[0][1].sum() > 10
    assert np.array_equal(overlay[0][1], overlay[1][1])
    assert np.mean(overlay[0][0] == overlay[1][0]) > 0.995


# One process per backend (PyOpenGL picks its platform once), running both commands.
COMMANDS_IN_ONE = """
import sys
from skinrender.cli import main
for command in sys.argv[1:]:
    main(command.split("|"), prog_name="skinrender", standalone_mode=False)
"""


def cli_pngs(tmp_path, backend: str, *option_sets: tuple[str, ...]) -> list[np.ndarray]:
    """``pose --pose 2`` at 160x120 on ``backend`` with each set of options, as the CLI
    writes them."""
    outs = [tmp_path / f"{backend}{k}.png" for k in range(len(option_sets))]
    commands = ["|".join(["pose", "--pose", "2", "--size", "160x120", "--backend", backend,
                          *options, str(out)]) for options, out in zip(option_sets, outs)]
    result = subprocess.run([sys.executable, "-c", COMMANDS_IN_ONE, *commands], cwd=ROOT,
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    return [np.asarray(Image.open(out).convert("RGB")).astype(int) for out in outs]


@pytest.mark.slow
@pytest.mark.skipif(not egl_available(), reason="no EGL display here")
def test_egl_and_osmesa_agree_under_supersampling(tmp_path):
    """Without it EGL multisamples (4x) and OSMesa does not: their edges differ. With it
    both draw single-sampled at the larger size and average alike."""
    egl, egl_smooth = cli_pngs(tmp_path, "egl", (), ("--ssaa", "2"))
    osmesa, osmesa_smooth = cli_pngs(tmp_path, "osmesa", (), ("--ssaa", "2"))
    plain, smooth = np.abs(egl - osmesa), np.abs(egl_smooth - osmesa_smooth)
    assert (plain.max(axis=2) > 16).sum() > 20
    assert (smooth.max(axis=2) > 16).sum() <= 2 and smooth.mean() < 0.05


def test_golden_ssaa(golden, ogre):
    golden("ogre_ssaa3_pose2", still(ogre, pose_rotations(ogre.key_poses, 2), GOLDEN_SIZE,
                                     "osmesa", ssaa=3))
