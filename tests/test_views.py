"""The diagnostic views: skeleton overlay, weights colours, the orbit camera, the compare
sheet, and their CLI options."""

from __future__ import annotations

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

from skinrender.animation import walk_phases
from skinrender.cli import main
from skinrender.scene.frames import render_frames
from skinrender.looks import View
from skinrender.loading import load_model
from skinrender.overlays import (JOINT_PALETTE, VIRIDIS, draw_skeleton, heat_colours,
                                 joint_colours, project_points, weight_colours)
from skinrender.scene.single import walk_shot
from skinrender.posing import PosedPart
from skinrender.rendering import VIEW_DIRECTION, CameraPath, Renderer, homework_part, look_at
from skinrender.skinning import vertex_normals

from .conftest import GOLDEN_SIZE
from .helpers import Skinner, mesh, still, walk_camera, walk_rotations

MAGENTA = (255, 0, 255)


@pytest.fixture(scope="module")
def capsule():
    return load_model("capsule")


def camera_pose(model, method="lbs", orbit=False, phase=0.0):
    return walk_camera(model, GOLDEN_SIZE, method, orbit).pose(phase)


def covered_box(image: np.ndarray) -> np.ndarray:
    """(4,) x0, y0, x1, y1 of the pixels that are not background white."""
    ys, xs = np.nonzero((image < 250).any(axis=2))
    return np.array([xs.min(), ys.min(), xs.max(), ys.max()])


# --- projection and the skeleton --------------------------------------------------------

def test_projection_matches_the_renderer(capsule):
    """The projected mesh covers the same pixels' box as the rendered one."""
    image = still(capsule, capsule.key_poses[1], GOLDEN_SIZE, backend="osmesa")
    vertices, _ = Skinner(capsule).skin(capsule.key_poses[1])
    pixels, in_front = project_points(vertices, camera_pose(capsule), GOLDEN_SIZE)
    assert in_front.all()
    projected = np.concatenate([pixels.min(axis=0), pixels.max(axis=0)])
    assert np.abs(projected - covered_box(image)).max() <= 1.5


def test_skeleton_overlay_marks_joints_and_bones(capsule):
    rotations = capsule.key_poses[1]
    plain = still(capsule, rotations, GOLDEN_SIZE, backend="osmesa")
    image = still(capsule, rotations, GOLDEN_SIZE, backend="osmesa", skeleton=True)
    joints = Skinner(capsule).joint_positions(rotations)
    pixels, _ = project_points(joints, camera_pose(capsule), GOLDEN_SIZE)
    for x, y in np.round(pixels).astype(int):
        assert tuple(image[y, x]) == MAGENTA
        assert tuple(plain[y, x]) != MAGENTA
    # Bone j-1 -> j is coloured by its parent's index mod 3; look near its midpoint.
    for child, colour in ((1, (255, 0, 0)), (2, (0, 255, 0)), (3, (0, 0, 255))):
        x, y = np.round((pixels[child - 1] + pixels[child]) / 2).astype(int)
        window = image[y - 1:y + 2, x - 1:x + 2].reshape(-1, 3)
        assert any(tuple(p) == colour for p in window), (child, window)
    changed = (image != plain).any(axis=2)
    assert changed.mean() < 0.05       # an overlay, not a repaint


def test_skeleton_skips_joints_behind_the_camera():
    pose = look_at(np.array([0.0, 0.0, 5.0]), np.zeros(3))
    image = np.full((60, 80, 3), 255, np.uint8)
    drawn = draw_skeleton(image, np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 10.0]]),
                          np.array([-1, 0]), pose)
    magenta = np.all(drawn == MAGENTA, axis=2)
    assert magenta[30, 40] or magenta[29, 39]       # the joint at the centre
    assert magenta.sum() < 60                       # just that one dot, no bone
    assert not np.all(drawn == (255, 0, 0), axis=2).any()      # no red bone to it


def test_golden_skeleton(golden, capsule):
    golden("capsule_pose2_skeleton", still(capsule, capsule.key_poses[1], GOLDEN_SIZE,
                                           backend="osmesa", skeleton=True))


# --- weights ------------------------------------------------------------------------------

def test_weight_colours_blend_joint_colours():
    weights = np.array([[1.0, 0, 0, 0], [0, 0, 0, 1.0], [0.5, 0.5, 0, 0], [0.2, 0.3, 0.1, 0.4]])
    colours = weight_colours(weights)
    palette = joint_colours(4)
    assert np.allclose(colours[0], JOINT_PALETTE[0]) and np.allclose(colours[1], JOINT_PALETTE[3])
    assert np.allclose(colours[2], (palette[0] + palette[1]) / 2)
    assert np.allclose(colours[3], weights[3] @ palette)
    assert len(np.unique(JOINT_PALETTE, axis=0)) == len(JOINT_PALETTE)
    assert np.allclose(joint_colours(9)[7], JOINT_PALETTE[0])   # the palette repeats


def test_heat_colours_run_along_viridis():
    colours = heat_colours(np.array([0.0, 0.5, 1.0, -1.0, 2.0, 1 / 16]))
    assert np.allclose(colours[:3], VIRIDIS[[0, 4, 8]])
    assert np.allclose(colours[3], VIRIDIS[0]) and np.allclose(colours[4], VIRIDIS[8])
    assert np.allclose(colours[5], (VIRIDIS[0] + VIRIDIS[1]) / 2)
    luminance = heat_colours(np.linspace(0, 1, 50)) @ [0.2126, 0.7152, 0.0722]
    assert np.all(np.diff(luminance) > 0)


def test_vertex_colours_come_out_as_given_where_lit(capsule):
    """Renderer takes sRGB colours: a uniformly coloured mesh shows that colour (times its
    shading), not one lightened by a second sRGB encoding."""
    vermillion = JOINT_PALETTE[3]
    part = mesh(capsule)
    colours = np.tile(vermillion, (len(part.vertices), 1))
    normals = vertex_normals(part.vertices, part.faces)
    with Renderer([homework_part(part.faces, part.vertices, colours)], GOLDEN_SIZE,
                  "osmesa") as renderer:
        renderer.set_camera(camera_pose(capsule))
        image = renderer.render([PosedPart(part.vertices, part.faces, normals)])
    brightest = image[(image < 250).any(axis=2)].max(axis=0)
    assert np.abs(brightest - 255 * vermillion).max() < 20


def test_golden_weights_views(golden, capsule):
    image = still(capsule, capsule.key_poses[1], GOLDEN_SIZE, backend="osmesa", weights="all")
    golden("capsule_pose2_weights", image)
    golden("capsule_pose2_weights_segment1",
           still(capsule, capsule.key_poses[1], GOLDEN_SIZE, backend="osmesa", weights=1))


# --- the orbit camera --------------------------------------------------------------------

def test_orbit_loops_over_one_cycle(capsule):
    camera = walk_camera(capsule, GOLDEN_SIZE, orbit=True)
    assert np.allclose(camera.pose(0.0), camera.pose(2 * np.pi))
    assert not np.allclose(camera.pose(0.0), camera.pose(np.pi))
    phases = walk_phases(12)
    assert np.isclose(phases[-1] + (phases[1] - phases[0]), 2 * np.pi)


def test_orbit_starts_0_2_past_the_fixed_view_and_looks_down(capsule):
    camera = walk_camera(capsule, GOLDEN_SIZE, orbit=True)
    fixed = np.arctan2(VIEW_DIRECTION[0], VIEW_DIRECTION[2])
    for phase in (0.0, 1.0):
        eye = camera.pose(phase)[:3, 3] - camera.centre
        assert np.isclose(np.arctan2(eye[0], eye[2]), fixed + 0.1 * (10 * phase) + 0.2)
        assert eye[1] > 0 and np.isclose(np.linalg.norm(eye), camera.distance)
    still = CameraPath(camera.centre, camera.distance, orbit=False)
    assert np.allclose(still.pose(0.0), still.pose(1.0))


# --- the CLI ------------------------------------------------------------------------------

def run(*args):
    return CliRunner().invoke(main, [*args, "--model", "capsule", "--backend", "osmesa"])


# A GIF stores a frame of at most 256 colours exactly, more are median-cut quantized; an
# option shows when leaving it out changes the picture by several times that much.
GIF_RMS = 1.5
CLEAR_RMS = 3 * GIF_RMS


def gif_frame(path, k: int) -> np.ndarray:
    """(H, W, 3) frame k of a GIF, drawn over the frames before it."""
    with Image.open(path) as gif:
        gif.seek(k)
        return np.asarray(gif.convert("RGB"))


def rms(a: np.ndarray, b: np.ndarray) -> float:
    """Root mean square difference of two (H, W, 3) images, 0-255 scale."""
    return float(np.sqrt(np.mean((a.astype(np.float64) - b) ** 2)))


def run_views(tmp_path, command, args, options, left_out=None):
    """Run ``command`` with ``args`` and every option in ``options`` (name -> its words)
    but ``left_out``; return the path it wrote."""
    out = tmp_path / f"{command}-{left_out or 'all'}{'.gif' if command == 'walk' else '.png'}"
    given = [word for name, words in options.items() if name != left_out for word in words]
    result = run(command, *args, *given, str(out))
    assert result.exit_code == 0, result.output
    return out


def test_walk_with_dqs_writes_a_gif(tmp_path, capsule):
    args, options = ["--frames", "4", "--size", "64x48"], {"--method": ["--method", "dqs"]}
    dqs = run_views(tmp_path, "walk", args, options)
    with Image.open(dqs) as gif:
        assert gif.n_frames == 4 and gif.size == (64, 48)
    # Frame 3 is t = -1 (pose 3, bent); frame 0, the rest pose, is the same either way.
    frame = gif_frame(dqs, 3)
    expected = still(capsule, walk_rotations(capsule, 4)[3], (64, 48), "osmesa", method="dqs")
    assert rms(frame, expected) < GIF_RMS
    lbs = run_views(tmp_path, "walk", args, options, left_out="--method")
    assert rms(frame, gif_frame(lbs, 3)) > CLEAR_RMS


def test_walk_with_every_view_option(tmp_path, capsule):
    size = (80, 60)
    args = ["--frames", "3", "--size", "80x60"]
    options = {"--camera": ["--camera", "orbit"], "--skeleton": ["--skeleton"],
               "--weights": ["--weights", "segment2"]}
    out = run_views(tmp_path, "walk", args, options)
    with Image.open(out) as gif:
        assert gif.n_frames == 3 and gif.size == size
    first = gif_frame(out, 0)
    expected = still(capsule, walk_rotations(capsule, 3)[0], size, "osmesa", orbit=True,
                     skeleton=True, weights=2)
    assert rms(first, expected) < GIF_RMS
    for name in ("--skeleton", "--weights"):
        without = run_views(tmp_path, "walk", args, options, left_out=name)
        assert rms(first, gif_frame(without, 0)) > CLEAR_RMS, name
    # The rest pose of frame 0 looks alike from all round the capsule's axis: the orbit
    # shows from frame 1 on, a third of the way round and bent.
    second = gif_frame(out, 1)
    view = View(size=size, backend="osmesa", orbit=True, skeleton=True, weights=2)
    expected, = (f.image for f in render_frames(walk_shot(capsule, 3, 1.0, view), only=[1]))
    assert rms(second, expected) < GIF_RMS
    fixed = run_views(tmp_path, "walk", args, options, left_out="--camera")
    assert rms(second, gif_frame(fixed, 1)) > CLEAR_RMS


def test_unknown_joint_is_a_usage_error(tmp_path):
    out = tmp_path / "walk.gif"
    result = run("walk", "--frames", "2", "--weights", "nosuchjoint", str(out))
    assert result.exit_code == 2
    assert "nosuchjoint" in result.output and "segment0, segment1" in result.output
    assert "Traceback" not in result.output
    assert list(tmp_path.iterdir()) == []


def test_pose_views_by_joint_index(tmp_path, capsule):
    args = ["--pose", "2", "--size", "80x60"]
    options = {"--method": ["--method", "dqs"], "--camera": ["--camera", "orbit"],
               "--skeleton": ["--skeleton"], "--weights": ["--weights", "1"]}
    image = np.asarray(Image.open(run_views(tmp_path, "pose", args, options)))
    expected = still(capsule, capsule.key_poses[1], (80, 60), "osmesa", method="dqs",
                     orbit=True, skeleton=True, weights=1)
    np.testing.assert_array_equal(image, expected)
    for name in options:
        without = np.asarray(Image.open(run_views(tmp_path, "pose", args, options, name)))
        assert rms(image, without) > CLEAR_RMS, name
    out = tmp_path / "pose.png"
    assert run("pose", "--pose", "2", "--weights", "4", str(out)).exit_code == 2
    bad = run("pose", "--pose", "2", "--skeleton", str(tmp_path / "pose.obj"))
    assert bad.exit_code == 2 and not (tmp_path / "pose.obj").exists()


def test_compare_writes_a_labelled_sheet(tmp_path):
    out = tmp_path / "sheet.png"
    result = run("compare", "--size", "80x60", str(out))
    assert result.exit_code == 0, result.output
    sheet = np.asarray(Image.open(out).convert("RGB"))
    assert sheet.shape[1] == 3 * 80 and sheet.shape[0] > 3 * 60     # 3 columns, 3 poses
    assert (sheet[:sheet.shape[0] - 3 * 60] < 128).any()             # the titles


def test_weights_flag_right_before_out_means_all_joints(tmp_path):
    out = tmp_path / "pose.png"
    result = CliRunner().invoke(main, ["pose", "--model", "capsule", "--pose", "2", "--size",
                                       "40x30", "--backend", "osmesa", "--weights", str(out)])
    assert result.exit_code == 0, result.output
    reference = tmp_path / "reference.png"
    # "--weights" then another option: the flag with no joint, unambiguously.
    assert run("pose", "--pose", "2", "--size", "40x30", str(reference), "--weights").exit_code == 0
    np.testing.assert_array_equal(np.asarray(Image.open(out)), np.asarray(Image.open(reference)))
    missing = CliRunner().invoke(main, ["pose", "--pose", "2"])
    assert missing.exit_code == 2 and "Missing argument 'OUT'" in missing.output
