"""The command line, in process (click's CliRunner) and as a real subprocess."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

from skinrender.cli import main
from skinrender.formats import read_obj
from skinrender.loading import load_model
from skinrender.animation import blend_pose

from .helpers import Skinner, mesh, still

from .conftest import ROOT

SMALL = ["--model", "capsule", "--size", "160x120", "--backend", "osmesa"]


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def gif_frames(path):
    with Image.open(path) as gif:
        frames, durations = [], []
        for k in range(gif.n_frames):
            gif.seek(k)
            durations.append(gif.info["duration"])
            frames.append(np.asarray(gif.convert("RGB")))
        return frames, durations, gif.info.get("loop")


def ink_centre_x(image):
    """Mean x of the pixels that are not background white."""
    ys, xs = np.nonzero(image.min(axis=2) < 200)
    return xs.mean()


def test_walk_writes_a_looping_gif_that_bends_both_ways(tmp_path):
    out = tmp_path / "walk.gif"
    result = run("walk", "--frames", 12, "--fps", 30, *SMALL, out)
    assert result.exit_code == 0, result.output
    frames, durations, loop = gif_frames(out)
    assert len(frames) == 12 and loop == 0
    assert frames[0].shape == (120, 160, 3)
    assert sum(durations) == pytest.approx(12 / 30 * 1000, abs=10)
    # Frame 3 is t = +1 (pose 2), frame 9 is t = -1 (pose 3): they lean opposite ways.
    rest, forward, backward = (ink_centre_x(frames[k]) for k in (0, 3, 9))
    assert (forward - rest) * (backward - rest) < 0
    assert abs(forward - rest) > 5 and abs(backward - rest) > 5
    assert not list(tmp_path.glob(".*"))                  # no temporary files left


def test_gif_frames_match_direct_renders(tmp_path):
    out = tmp_path / "walk.gif"
    assert run("walk", "--frames", 4, *SMALL, out).exit_code == 0
    frames, _, _ = gif_frames(out)
    model = load_model("capsule")
    direct = still(model, blend_pose(model.key_poses, 1.0), (160, 120), "osmesa")
    rms = np.sqrt(np.mean((frames[1].astype(float) - direct) ** 2))
    assert rms < 3.0                                       # only palette quantization differs


def test_walk_png_folder_and_pattern(tmp_path):
    folder = tmp_path / "frames"
    folder.mkdir()
    assert run("walk", "--frames", 3, *SMALL, folder).exit_code == 0
    assert sorted(p.name for p in folder.iterdir()) == ["frame_0000.png", "frame_0001.png", "frame_0002.png"]
    result = run("walk", "--frames", 2, *SMALL, tmp_path / "walk_%03d.png")
    assert result.exit_code == 0, result.output
    assert (tmp_path / "walk_000.png").exists() and (tmp_path / "walk_001.png").exists()
    assert not list(tmp_path.glob(".skinrender-*"))


def test_pose_obj_keeps_vertex_order_and_faces(tmp_path):
    out = tmp_path / "posed.obj"
    result = run("pose", "--model", "capsule", "--t", 0.5, out)
    assert result.exit_code == 0, result.output
    vertices, faces = read_obj(out)
    model = load_model("capsule")
    expected, expected_normals = Skinner(model).skin(blend_pose(model.key_poses, 0.5))
    np.testing.assert_allclose(vertices, expected, atol=1e-6)
    np.testing.assert_array_equal(faces, mesh(model).faces)
    lines = out.read_text().splitlines()
    normals = np.array([line.split()[1:] for line in lines if line.startswith("vn ")], float)
    assert normals.shape == expected.shape                     # one normal per vertex
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-5)
    # Written to 6 significant digits: within half a unit of the 6th.
    np.testing.assert_allclose(normals, expected_normals, rtol=5e-6, atol=1e-12)
    corners = [word.split("/") for line in lines if line.startswith("f ")
               for word in line.split()[1:]]
    assert all(len(c) == 3 and c[1] == "" and c[2] == c[0] for c in corners)   # a//a
    assert len(corners) == 3 * len(mesh(model).faces)


def test_pose_without_a_pose_is_the_rest_pose(tmp_path):
    assert run("pose", *SMALL, tmp_path / "rest.png").exit_code == 0
    assert run("pose", "--pose", 1, *SMALL, tmp_path / "one.png").exit_code == 0
    assert (tmp_path / "rest.png").read_bytes() == (tmp_path / "one.png").read_bytes()


def test_pose_png(tmp_path):
    out = tmp_path / "p.png"
    assert run("pose", "--pose", 2, *SMALL, out).exit_code == 0
    assert Image.open(out).size == (160, 120)


def test_the_ogre_is_the_default_model():
    result = run("info")
    assert result.exit_code == 0
    assert result.output.startswith("model     ogre") and "joints    30" in result.output


def test_info_lists_the_model():
    result = run("info", "--model", "capsule")
    assert result.exit_code == 0
    model = load_model("capsule")
    assert f"vertices  {len(mesh(model).vertices)}" in result.output
    assert "segment3" in result.output and "poses     4" in result.output


@pytest.mark.parametrize("args, words", [
    (["walk", "--frames", "0", "x.gif"], "--frames"),
    (["walk", "--frames", "-3", "x.gif"], "--frames"),
    (["walk", "--size", "huge", "x.gif"], "--size"),
    (["walk", "--size", "0x10", "x.gif"], "--size"),
    (["walk", "x.avi"], "unknown output type"),
    (["walk", "nofolder/x.gif"], "does not exist"),
    (["walk", "nofolder/sub/"], "folder 'nofolder' does not exist"),
    (["walk", "--backend", "vulkan", "x.gif"], "--backend"),
    (["pose", "--pose", "1", "--t", "0", "x.png"], "at most one of"),
    (["pose", "--t", "0", "--clip", "walk", "x.png"], "at most one of"),
    (["pose", "--at", "0.5", "--pose", "2", "x.png"], "at most one of"),
    (["pose", "--t", "2", "x.png"], "--t"),
    (["pose", "--pose", "1", "x.jpg"], "unknown output type"),
])
def test_bad_options_are_usage_errors(tmp_path, monkeypatch, args, words):
    monkeypatch.chdir(tmp_path)
    result = run(*args)
    assert result.exit_code == 2
    assert words in result.output
    assert list(tmp_path.iterdir()) == []


def test_bad_input_is_one_line_and_leaves_nothing(tmp_path):
    import shutil

    model = tmp_path / "model"
    shutil.copytree(ROOT / "assets" / "capsule", model)
    with open(model / "skeleton.bf", "a") as f:
        f.write("4 9 0 0 0\n")
    out = tmp_path / "out.gif"
    out.write_bytes(b"precious")
    result = run("walk", *SMALL, "--model", model, "--frames", 2, out)
    assert result.exit_code == 1
    assert result.output.count("\n") == 1
    assert f"{model / 'skeleton.bf'}:5: parent 9 of joint 4 is out of range" in result.output
    assert out.read_bytes() == b"precious"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["model", "out.gif"]


def subprocess_run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "skinrender", *map(str, args)], cwd=cwd or ROOT,
                          capture_output=True, text=True, timeout=120)


def test_subprocess_pose_obj_and_error_without_traceback(tmp_path):
    result = subprocess_run("pose", "--t", "0.5", tmp_path / "out.obj")
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "out.obj").exists()
    result = subprocess_run("info", "--model", tmp_path)
    assert result.returncode == 1
    assert result.stderr.strip() == f"skinrender: error: {tmp_path / 'mesh.obj'}: file not found"


def test_checkout_entry_point_runs_without_installing(tmp_path):
    result = subprocess.run([sys.executable, "cli.py", "info"], cwd=ROOT, capture_output=True,
                            text=True, timeout=60)
    assert result.returncode == 0 and "ogre" in result.stdout


@pytest.mark.parametrize("backend", ["egl", "osmesa"])
def test_both_backends_render_the_same_picture(tmp_path, backend):
    out = tmp_path / f"{backend}.png"
    result = subprocess_run("pose", "--model", "capsule", "--pose", "2", "--size", "160x120",
                            "--backend", backend, out)
    if backend == "egl" and result.returncode != 0 and "not available" in result.stderr:
        pytest.skip("EGL is not available here")
    assert result.returncode == 0, result.stderr
    reference = tmp_path / "reference.png"
    assert run("pose", "--pose", 2, *SMALL, reference).exit_code == 0
    a, b = (np.asarray(Image.open(p).convert("RGB")).astype(int) for p in (out, reference))
    # EGL multisamples and OSMesa does not: they differ on silhouettes only.
    assert np.mean(np.abs(a - b).max(axis=2) > 40) < 0.02


def test_output_files_get_the_usual_permissions(tmp_path):
    import stat

    out = tmp_path / "walk.gif"
    assert run("walk", "--frames", 2, *SMALL, out).exit_code == 0
    mask = os.umask(0)
    os.umask(mask)
    assert stat.S_IMODE(out.stat().st_mode) == 0o666 & ~mask


@pytest.mark.parametrize("quiet", [False, True])
def test_progress_bar_only_on_a_terminal(tmp_path, quiet):
    import pty

    master, slave = pty.openpty()
    args = [sys.executable, "-m", "skinrender", "walk", "--frames", "3", *SMALL,
            str(tmp_path / "w.gif")] + (["--quiet"] if quiet else [])
    with open(slave, "wb", closefd=True) as terminal:
        done = subprocess.run(args, cwd=ROOT, stdout=subprocess.PIPE, stderr=terminal, timeout=60)
    os.set_blocking(master, False)
    try:
        shown = os.read(master, 65536).decode(errors="replace")
    except OSError:  # EIO or EAGAIN: the terminal got nothing
        shown = ""
    os.close(master)
    assert done.returncode == 0
    assert ("rendering" in shown) != quiet
    # Not a terminal: silent.
    piped = subprocess.run(args[:-1] if quiet else args, cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert piped.returncode == 0 and piped.stderr == ""


def test_a_shorter_run_replaces_the_whole_frame_sequence(tmp_path):
    folder = tmp_path / "frames"
    folder.mkdir()
    (folder / "notes.txt").write_text("keep")
    assert run("walk", "--frames", 4, *SMALL, folder).exit_code == 0
    assert run("walk", "--frames", 2, *SMALL, folder).exit_code == 0
    assert sorted(p.name for p in folder.iterdir()) == ["frame_0000.png", "frame_0001.png", "notes.txt"]
    (tmp_path / "walk_0005.png").write_bytes(b"not ours: %03d never writes 0005")
    (tmp_path / "walk_1x.png").write_bytes(b"not a frame")
    assert run("walk", "--frames", 3, *SMALL, tmp_path / "walk_%03d.png").exit_code == 0
    assert run("walk", "--frames", 1, *SMALL, tmp_path / "walk_%03d.png").exit_code == 0
    assert sorted(p.name for p in tmp_path.glob("walk_*")) == ["walk_000.png", "walk_0005.png", "walk_1x.png"]


def test_an_error_echoes_a_huge_value_by_its_ends_and_a_long_path_whole(tmp_path):
    huge = "a" * 100_000
    result = CliRunner().invoke(main, ["info", "--model", "human", "--body", huge])
    assert result.exit_code == 2
    line, = result.output.strip().splitlines()
    assert len(line) < 1000 and "more characters" in line and "is not KEY=VALUE" in line
    for path in (str(tmp_path / ("d" * 200) / ("e" * 200) / "x.glb"),
                 str(tmp_path.joinpath(*["f" * 200] * 30) / "x.glb")):    # past PATH_MAX
        result = CliRunner().invoke(main, ["info", "--model", path])
        assert result.exit_code == 1 and path in result.output
        assert len(result.output.strip().splitlines()) == 1
    result = CliRunner().invoke(main, ["walk", "--size", "9" * 10_000 + "x72", "o.gif"])
    assert result.exit_code == 2 and "Traceback" not in result.output
    line, = result.output.strip().splitlines()
    assert "Invalid value for '--size'" in line and len(line) < 1000
