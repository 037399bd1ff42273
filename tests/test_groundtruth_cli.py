"""The ground-truth and variation options as the commands and the API take them: the
issue's command runs and writes what it says, bad combinations are usage errors before
anything renders, the same seed gives the same bytes in fresh processes, --jobs gives the
frames of one process, and a background shows on every output kind."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

import skinrender
from skinrender.cli import main

from .conftest import CORPUS, ROOT

SMALL = ["--size", "64x48", "--backend", "osmesa"]


def run(*args: str):
    return CliRunner().invoke(main, [str(a) for a in args], prog_name="skinrender")


def usage_error(result) -> str:
    assert result.exit_code == 2, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("skinrender: error: "), result.stderr
    return lines[0]


@pytest.fixture(scope="module")
def backgrounds(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("backgrounds")
    for name, colour in (("blue.png", (20, 40, 200)), ("sand.jpg", (210, 190, 120))):
        Image.new("RGB", (40, 30), colour).save(folder / name)
    return folder


def fox_or_fish() -> tuple[str, str]:
    fox = CORPUS / "gltf" / "Fox.glb"
    return (str(fox), "Run") if fox.exists() else ("fish", "swim")


def test_the_issues_command_writes_every_output(tmp_path, backgrounds):
    model, clip = fox_or_fish()
    result = run("play", "--model", model, "--clip", clip, "--frames", "3", *SMALL,
                 "--views", "random:4", "--seed", "1", "--background", backgrounds,
                 "--light", "random", "--flow", "--normals", "--parts", "--mask",
                 "--annotations", tmp_path / "a.json", "--coco", tmp_path / "coco.json",
                 f"{tmp_path}/frames/")
    assert result.exit_code == 0, result.output
    for view in range(4):
        names = sorted(p.name for p in (tmp_path / "frames" / f"view{view}").iterdir())
        assert names == sorted(f"frame_{k:04d}{suffix}" for k in range(3) for suffix in (
            ".png", "_mask.png", "_flow_forward.npy", "_flow_backward.npy", "_normals.npy",
            "_parts.png"))
    frame = tmp_path / "frames" / "view2" / "frame_0001"
    mask = np.asarray(Image.open(f"{frame}_mask.png")) > 0
    flow = np.load(f"{frame}_flow_forward.npy")
    normals = np.load(f"{frame}_normals.npy")
    parts = np.asarray(Image.open(f"{frame}_parts.png"))
    assert flow.shape == (48, 64, 2) and flow.dtype == np.float32
    assert normals.shape == (48, 64, 3) and normals.dtype == np.float32
    assert np.array_equal(np.any(normals != 0, axis=2), mask)      # one coverage for all
    assert np.array_equal(parts > 0, mask)
    assert np.allclose(np.linalg.norm(normals[mask], axis=1), 1, atol=1e-5)
    data = json.loads((tmp_path / "a.json").read_text())
    assert data["seed"] == 1 and 1 <= parts.max() <= len(data["part_names"])
    assert len(data["frames"]) == 12
    record = data["frames"][5]
    assert {"azimuth", "elevation", "background", "light"} <= set(record)
    assert Path(record["background"]).parent == backgrounds
    assert 0 <= record["azimuth"] < 360 and -10 <= record["elevation"] <= 45
    coco = json.loads((tmp_path / "coco.json").read_text())
    assert len(coco["images"]) == 12 and len(coco["annotations"]) == 12
    assert coco["images"][0]["file_name"] == "frames/view0/frame_0000.png"


def test_the_background_is_behind_every_output_kind(tmp_path, backgrounds):
    blue = backgrounds / "blue.png"
    for out in ("b.gif", "b.webm", "b/"):
        result = run("walk", "--model", "capsule", "--frames", "2", *SMALL,
                     "--background", blue, tmp_path / out if out != "b/" else f"{tmp_path}/b/")
        assert result.exit_code == 0, result.output
    first = np.asarray(Image.open(tmp_path / "b" / "frame_0000.png").convert("RGB"))
    with Image.open(tmp_path / "b.gif") as gif:
        in_gif = np.asarray(gif.convert("RGB"))
    for image in (first, in_gif):
        corner = image[:4, :4].reshape(-1, 3).astype(int)
        assert np.abs(corner - (20, 40, 200)).max() <= 3      # the background, not white


@pytest.mark.parametrize("args, option", [
    (["--flow", "x.gif"], "'--flow'"),
    (["--normals", "--parts", "x.mp4"], "'--normals' and '--parts'"),
    (["--coco", "c.json", "x.webm"], "'--coco'"),
    (["--views", "random:0", "x/"], "'--views'"),
    (["--views", "random:4", "--view", "10,10", "x/"], "'--view' and '--views'"),
    (["--coco", "c.txt", "x/"], "'--coco'"),
    (["--seed", "-1", "x/"], "'--seed'"),
    (["--light", "sun", "x/"], "'--light'"),
])
def test_bad_combinations_are_usage_errors_before_rendering(tmp_path, monkeypatch, args,
                                                            option):
    from skinrender.scene import frames

    monkeypatch.setattr(frames, "render_frames", lambda *a, **k: pytest.fail("rendered"))
    monkeypatch.chdir(tmp_path)
    line = usage_error(run("walk", "--model", "capsule", "--frames", "2", *SMALL, *args))
    assert option in line
    assert list(tmp_path.iterdir()) == []


def test_a_background_folder_without_images_is_a_usage_error(tmp_path):
    (tmp_path / "empty").mkdir()
    (tmp_path / "empty" / "notes.txt").write_text("no image")
    line = usage_error(run("walk", "--model", "capsule", *SMALL, "--background",
                           tmp_path / "empty", tmp_path / "x.gif"))
    assert "'--background'" in line and "no images" in line


@pytest.mark.parametrize("parts_map, words", [
    ({"body": ["segment0", "knee"]}, "no joint 'knee'"),
    ({"a": ["segment0"], "b": ["segment0", "segment1"]}, "is in two parts"),
    ("{not json", "not JSON"),
])
def test_a_bad_parts_map_is_a_usage_error_before_rendering(tmp_path, monkeypatch, parts_map,
                                                           words):
    from skinrender.scene import frames

    monkeypatch.setattr(frames, "render_frames", lambda *a, **k: pytest.fail("rendered"))
    path = tmp_path / "parts.json"
    path.write_text(parts_map if isinstance(parts_map, str) else json.dumps(parts_map))
    line = usage_error(run("walk", "--model", "capsule", "--frames", "2", *SMALL, "--parts",
                           path, f"{tmp_path}/out/"))
    assert "'--parts'" in line and words in line and "parts.json" in line
    assert not (tmp_path / "out").exists()


def test_a_parts_map_groups_the_joints(tmp_path):
    path = tmp_path / "parts.json"
    path.write_text(json.dumps({"lower": ["segment0"], "upper": ["segment2"]}))
    result = run("walk", "--model", "capsule", "--frames", "1", *SMALL, "--parts", path,
                 "--annotations", tmp_path / "a.json", f"{tmp_path}/out/")
    assert result.exit_code == 0, result.output
    labels = np.asarray(Image.open(tmp_path / "out" / "frame_0000_parts.png"))
    assert set(np.unique(labels)) == {0, 1, 2}
    assert json.loads((tmp_path / "a.json").read_text())["part_names"] == ["lower", "upper"]
    # --parts before OUT without a map: a part per joint, OUT still OUT
    result = run("walk", "--model", "capsule", "--frames", "1", *SMALL, "--parts",
                 f"{tmp_path}/all/")
    assert result.exit_code == 0, result.output
    assert np.asarray(Image.open(tmp_path / "all" / "frame_0000_parts.png")).max() == 4


def files_of(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file()}


@pytest.mark.slow       # two fresh processes: about 10 s
def test_the_same_seed_gives_the_same_bytes_in_fresh_processes(tmp_path, backgrounds):
    runs = []
    for hashseed in ("1", "2"):
        out = tmp_path / f"run{hashseed}"
        out.mkdir()
        command = [sys.executable, "-m", "skinrender", "walk", "--model", "capsule",
                   "--frames", "3", *SMALL, "--views", "random:2", "--seed", "7",
                   "--background", str(backgrounds), "--light", "random", "--flow",
                   "--normals", "--parts", "--mask", "--annotations", str(out / "a.json"),
                   "--coco", str(out / "c.json"), f"{out}/frames/"]
        env = dict(os.environ, PYTHONHASHSEED=hashseed, PYTHONPATH=str(ROOT))
        subprocess.run(command, check=True, env=env, capture_output=True)
        runs.append(files_of(out))
    assert runs[0].keys() == runs[1].keys() and len(runs[0]) > 20
    for name in runs[0]:
        assert runs[0][name] == runs[1][name], name
    # Another seed draws other views and lights.
    other = skinrender.render("capsule", frames=1, size=(64, 48), backend="osmesa",
                              views="random:2", seed=8, light="random")
    assert other.shot.view.directions != skinrender.render(
        "capsule", frames=1, size=(64, 48), views="random:2", seed=7).shot.view.directions
    other.close()


def test_jobs_give_the_frames_and_ground_truth_of_one_process():
    options = dict(frames=4, size=(64, 48), backend="osmesa", flow=True, normals=True,
                   parts=True, views="random:2", seed=3, light="random")
    one = list(skinrender.render("capsule", **options))
    two = list(skinrender.render("capsule", jobs=2, **options))
    assert [(f.index, f.view) for f in one] == [(f.index, f.view) for f in two]
    for a, b in zip(one, two):
        for name in ("image", "flow_forward", "flow_backward", "normals", "parts"):
            assert np.array_equal(getattr(a, name), getattr(b, name)), (a.index, name)
        assert a.variation == b.variation


def test_without_a_seed_one_is_drawn_and_recorded():
    frames = skinrender.render("capsule", frames=1, size=(64, 48), backend="osmesa",
                               views="random:2")
    assert frames.info.seed is not None and frames.options.seed == frames.info.seed
    first = list(frames)
    again = list(skinrender.render("capsule", frames=1, size=(64, 48), backend="osmesa",
                                   views="random:2", seed=frames.info.seed))
    assert all(np.array_equal(a.image, b.image) for a, b in zip(first, again))


def test_the_files_beside_each_frame_hold_the_frames_arrays(tmp_path):
    """What write() puts beside each frame reads back as the Frame's arrays, exactly."""
    frames = list(skinrender.render("fish", frames=2, size=(64, 48), backend="osmesa",
                                    flow=True, normals=True, parts=True))
    skinrender.write(frames, tmp_path / "out")
    for frame in frames:
        stem = tmp_path / "out" / f"frame_{frame.index:04d}"
        for name in ("flow_forward", "flow_backward", "normals"):
            read = np.load(f"{stem}_{name}.npy")
            assert read.dtype == np.float32 and np.array_equal(read, getattr(frame, name))
        parts = np.asarray(Image.open(f"{stem}_parts.png"))
        assert parts.dtype == frame.parts.dtype and np.array_equal(parts, frame.parts)
