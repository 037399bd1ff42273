"""Round 4 of the promises under attack (issue 23): --jobs on every model kind, and the
defects a fourth adversarial pass found, each reproduced as the report gives it."""

from __future__ import annotations

import json
import os
import pickle
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import skinrender
from skinrender.cli import main
from skinrender.errors import FormatError, SkinrenderError

from .bvh_helpers import big_bvh
from .conftest import CORPUS, ROOT

FISH = ROOT / "assets" / "fish.glb"
FOX = CORPUS / "gltf" / "Fox.glb"
MANNY = CORPUS / "gltf-motion" / "manny_med_mod.gltf"
CMU_WALK = CORPUS / "bvh" / "cmu_131_01_max.bvh"
needs_corpus = pytest.mark.skipif(not CORPUS.is_dir(), reason="../shared/corpus is absent")


def run(*args, cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "skinrender", *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, timeout=300)


def tree(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes()
            for p in sorted(folder.rglob("*")) if p.is_file()}


# --- 1. --jobs N on every kind of model ---------------------------------------------------

def model_kinds() -> list:
    kinds = [pytest.param("ogre", id="folder"), pytest.param("capsule", id="capsule"),
             pytest.param("fish", id="bundled-textured-glb")]
    for path, name in ((FOX, "png-texture-glb"), (CORPUS / "gltf" / "CesiumMan.glb",
                                                   "jpeg-texture-glb"),
                       (MANNY, "gltf-with-external-png"), (CMU_WALK, "bvh")):
        kinds.append(pytest.param(path, id=name, marks=needs_corpus))
    return kinds


@pytest.mark.parametrize("name", model_kinds())
def test_every_model_kind_survives_the_trip_to_a_worker(name):
    """--jobs workers get the model by pickling: every kind must pickle, and the copy
    must draw what the original draws (its textures included)."""
    model = skinrender.load(name)
    copy = pickle.loads(pickle.dumps(model))
    textures = 0
    for a, b in zip(model.parts, copy.parts):
        np.testing.assert_array_equal(a.vertices, b.vertices)
        if a.material is not None and a.material.texture is not None:
            np.testing.assert_array_equal(a.material.texture.pixels(64),
                                          b.material.texture.pixels(64))
            np.testing.assert_array_equal(a.material.texture.image, b.material.texture.image)
            textures += 1
    assert textures or name in ("ogre", "capsule", CMU_WALK)
    first = next(iter(skinrender.render(model, size=(40, 30), pose="rest")))
    again = next(iter(skinrender.render(copy, size=(40, 30), pose="rest")))
    np.testing.assert_array_equal(first.image, again.image)


def test_a_pickled_texture_takes_its_encoded_bytes_not_the_document():
    """A document's buffers are memoryviews (which do not pickle): a texture's image
    goes as the image's own bytes, so a worker does not receive the whole file."""
    model = skinrender.load("fish")
    texture = next(p.material.texture for p in model.parts
                   if p.material is not None and p.material.texture is not None)
    texture.pixels(64)                         # decoded here: not shipped decoded
    shipped = pickle.loads(pickle.dumps(texture)).source
    assert len(pickle.dumps(texture)) < FISH.stat().st_size
    assert shipped.doc.data[:8] == b"\x89PNG\r\n\x1a\n" and shipped._pixels == {}
    assert shipped.size == texture.size and shipped.label == texture.source.label


def cli_tree(tmp_path: Path, name: str, args: list[str]) -> tuple[dict[str, bytes], str]:
    """Run the command in tmp_path/name (the same relative output names in every run, so
    that the COCO file's image paths agree), its files and stderr."""
    folder = tmp_path / name
    folder.mkdir()
    result = run(*args, cwd=folder)
    assert result.returncode == 0, result.stderr
    return tree(folder), result.stderr


DATASET = ["--size", "48x36", "--frames", "4", "--depth", "--mask", "--flow", "--normals",
           "--parts", "--annotations", "a.json", "--coco", "c.json", "frames/"]


def test_jobs_2_writes_the_bytes_of_jobs_1_for_a_textured_gltf_with_every_dataset_file(
        tmp_path):
    one, told_one = cli_tree(tmp_path, "one", ["play", "--model", "fish", "--views", "2",
                                               "--jobs", "1", *DATASET])
    two, told_two = cli_tree(tmp_path, "two", ["play", "--model", "fish", "--views", "2",
                                               "--jobs", "2", *DATASET])
    assert two == one
    for suffix in ("_depth.npy", "_mask.png", "_flow_forward.npy", "_flow_backward.npy",
                   "_normals.npy", "_parts.png"):
        assert "frames/view1/frame_0003" + suffix in one
    assert len(one) == 2 + 4 * 2 * 7               # two JSON files, 4 frames x 2 views x 7
    # The renderer's notes (the texture downsampled) are told once, as by one process.
    assert told_two == told_one and told_one.count("downsampled") == 1


def test_jobs_2_with_motion_from_another_file_on_a_textured_model(tmp_path):
    args = ["play", "--model", "fish", "--motion", str(FISH), "--motion-clip", "0",
            "--size", "40x30", "--frames", "5", "out.gif"]
    one, _ = cli_tree(tmp_path, "one", args + ["--jobs", "1"])
    two, _ = cli_tree(tmp_path, "two", args + ["--jobs", "2"])
    assert two == one and len(one["out.gif"]) > 1000


@needs_corpus
def test_jobs_2_with_a_retargeted_bvh_on_a_textured_character(tmp_path):
    args = ["play", "--model", MANNY, "--motion", CMU_WALK, "--size", "40x30", "--frames",
            "4", "--depth", "--mask", "--annotations", "a.json", "f/"]
    one, _ = cli_tree(tmp_path, "one", args + ["--jobs", "1"])
    two, _ = cli_tree(tmp_path, "two", args + ["--jobs", "2"])
    assert two == one


# --- 2. the defects ----------------------------------------------------------------------

@needs_corpus
def test_a_joint_map_whose_pairs_cross_is_one_line(tmp_path):
    crossing = tmp_path / "map.json"
    crossing.write_text('{"Hips": "spine", "Chest": "hips"}')
    result = run("info", "--model", MANNY, "--motion", CMU_WALK, "--map", crossing)
    assert result.returncode == 1, result.stderr
    line, = result.stderr.strip().splitlines()
    assert line.startswith("skinrender: error: cmu_131_01_max.bvh: cannot retarget") \
        and "the pairs cross" in line and "hips <- Chest" in line and "--map" in line
    with pytest.raises(SkinrenderError, match="the pairs cross"):
        skinrender.mesh(MANNY, motion=CMU_WALK, map={"Hips": "spine", "Chest": "hips"})
    manifest = tmp_path / "jobs.jsonl"
    manifest.write_text(json.dumps({"command": "pose", "model": str(MANNY), "motion":
                                    str(CMU_WALK), "map": str(crossing), "at": 1,
                                    "out": "p.json"}) + "\n")
    report = tmp_path / "report.json"
    result = run("batch", manifest, "--report", report, "--workers", "1")
    assert result.returncode != 0
    job, = json.loads(report.read_text())["jobs"]
    assert "the pairs cross" in job["error"] and "internal error" not in job["error"]


def long_take(tmp_path: Path, frame_time: str) -> Path:
    """A BVH of 24 rows at ``frame_time`` seconds a row (the report's take)."""
    text = big_bvh(24, 6).replace("Frame Time: .0083333", f"Frame Time: {frame_time}")
    path = tmp_path / "long.bvh"
    path.write_text(text)
    return path


@pytest.mark.slow
def test_sigterm_stops_a_long_take_before_its_first_frame(tmp_path):
    """2300 s at 30 fps: 69,000 frames framed before the first is drawn; a SIGTERM there
    ends the command within a second, exit 130, nothing left behind."""
    take = long_take(tmp_path, "100")
    proc = subprocess.Popen([sys.executable, "-m", "skinrender", "play", "--model",
                             str(take), "--size", "32x24", "long.gif"], cwd=tmp_path,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(4)
    assert proc.poll() is None, proc.communicate()
    sent = time.monotonic()
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=30)
    assert time.monotonic() - sent < 1.5, err
    assert proc.returncode == 130, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["long.bvh"]


def test_a_clip_of_an_absurd_length_is_refused_before_anything_runs(tmp_path):
    take = long_take(tmp_path, "86400")
    started = time.monotonic()
    result = run("play", "--model", take, "long.gif", cwd=tmp_path)
    assert time.monotonic() - started < 30
    assert result.returncode == 2, result.stderr
    assert "'--frames'" in result.stderr and "59616000 frames" in result.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["long.bvh"]
    # --frames spreads a given number of frames over it; a still of it is framed on a
    # bounded number of instants.
    assert run("play", "--model", take, "--frames", "3", "--size", "24x18", "a.gif",
               cwd=tmp_path).returncode == 0
    assert run("pose", "--model", take, "--at", "5", "--size", "24x18", "p.png",
               cwd=tmp_path).returncode == 0


@pytest.mark.parametrize("motion", [[], ["--motion", str(FISH)]], ids=["clip", "motion"])
@pytest.mark.parametrize("at", ["1e300", "1e20", "-1e300"])
def test_a_time_far_past_the_clip_holds_its_last_key(tmp_path, at, motion):
    end = "-1000" if at.startswith("-") else "1000"
    far, near = tmp_path / "far.json", tmp_path / "near.json"
    for when, path in ((at, far), (end, near)):
        result = run("pose", "--model", "fish", *motion, "--at", when, path)
        assert result.returncode == 0, result.stderr
    a, b = json.loads(far.read_text()), json.loads(near.read_text())
    assert a.pop("time") == float(at) and b.pop("time") == float(end)
    assert a == b


def test_a_time_that_no_number_holds_is_a_usage_error(tmp_path):
    result = run("pose", "--model", "fish", "--at", "1e400", tmp_path / "p.json")
    assert result.returncode == 2 and "'--at'" in result.stderr


FRAMES = None


def some_frames():
    global FRAMES
    if FRAMES is None:
        FRAMES = list(skinrender.render("capsule", size=(16, 12), frames=2))
    return FRAMES


WRONG_CALLS = {
    "load(None)": (lambda: skinrender.load(None), "name_or_path"),
    "load(5)": (lambda: skinrender.load(5), "name_or_path"),
    "load(b'ogre')": (lambda: skinrender.load(b"ogre"), "name_or_path"),
    "render(None)": (lambda: list(skinrender.render(None)), "model"),
    "render(5)": (lambda: list(skinrender.render(5.0)), "model"),
    "write(None, x.gif)": (lambda: skinrender.write(None, "x.gif"), "frames"),
    "write([1, 2], x.gif)": (lambda: skinrender.write([1, 2], "x.gif"), "frames"),
    "write('abc', x.gif)": (lambda: skinrender.write("abc", "x.gif"), "frames"),
    "write(frames + [3])": (lambda: skinrender.write(some_frames() + [3], "x.gif"), "frames"),
    "write(float images)": (lambda: skinrender.write([np.zeros((4, 4, 3))], "x.gif"),
                            "frames"),
    "write(two sizes)": (lambda: skinrender.write([np.zeros((4, 4, 3), np.uint8),
                                                   np.zeros((4, 6, 3), np.uint8)], "x.gif"),
                         "frames"),
    "write(frames, 5)": (lambda: skinrender.write(some_frames(), 5), "out"),
    "write(frames, None)": (lambda: skinrender.write(some_frames(), None), "out"),
    "write(image, 5.png)": (lambda: skinrender.write([5], "x.png"), "frames"),
    "export(None, x.glb)": (lambda: skinrender.export(None, "x.glb"), "model"),
    "export(capsule, 5)": (lambda: skinrender.export("capsule", 5), "out"),
    "mesh(None)": (lambda: skinrender.mesh(None), "model"),
    "mesh([])": (lambda: skinrender.mesh([]), "model"),
}


@pytest.mark.parametrize("call", list(WRONG_CALLS))
def test_the_api_says_what_is_wrong_with_an_argument(tmp_path, monkeypatch, call):
    monkeypatch.chdir(tmp_path)
    function, name = WRONG_CALLS[call]
    with pytest.raises(skinrender.OptionError) as raised:
        function()
    assert raised.value.names == (name,)
    assert len(str(raised.value).splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


def test_a_batch_line_whose_file_option_is_no_string_is_refused_with_its_line(tmp_path):
    manifest = tmp_path / "jobs.jsonl"
    manifest.write_text('{"command": "walk", "out": "a.gif", "map": 5}\n'
                        '{"command": "walk", "out": "b.gif", "background": [1]}\n'
                        '{"command": "walk", "out": "c/", "parts": true}\n')
    result = run("batch", manifest)
    assert result.returncode != 0
    lines = result.stderr.strip().splitlines()
    assert lines[0].endswith("jobs.jsonl:1: 'map' takes a file's path (a string), not 5")
    assert lines[1].endswith("jobs.jsonl:2: 'background' takes a file's path (a string), "
                             "not [1]")
    assert len(lines) == 3 and "2 invalid lines" in lines[2]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["jobs.jsonl"]


@pytest.mark.parametrize("kind", ["png", "jpeg"])
def test_a_cut_short_background_is_a_usage_error_before_anything_renders(tmp_path, kind):
    from PIL import Image

    image = Image.fromarray(np.random.default_rng(0).integers(0, 255, (64, 64, 3),
                                                              dtype=np.uint8))
    whole = tmp_path / f"whole.{kind}"
    image.save(whole)
    data = whole.read_bytes()
    cut = tmp_path / f"cut.{kind}"
    cut.write_bytes(data[:len(data) * 2 // 3])
    result = run("walk", "--frames", "2", "--size", "32x24", "--background", cut,
                 tmp_path / "out.gif")
    assert result.returncode == 2, result.stderr
    line, = result.stderr.strip().splitlines()
    assert "'--background'" in line and f"cut.{kind}" in line
    assert not (tmp_path / "out.gif").exists()
    assert run("walk", "--frames", "2", "--size", "32x24", "--background", whole,
               tmp_path / "out.gif").returncode == 0


def posed(model, times, **motion):
    return [skinrender.mesh(model, at=t, **motion).vertices for t in times]


@pytest.mark.parametrize("model, clip, rebased", [
    pytest.param("ogre", 0, False, id="ogre-rest-frames-the-worlds"),
    pytest.param(FOX, "Run", True, id="fox", marks=needs_corpus),
    pytest.param(CORPUS / "gltf" / "CesiumMan.glb", 0, True, id="cesium-man",
                 marks=needs_corpus)])
def test_a_models_own_bvh_export_plays_back_on_it_as_its_clip(tmp_path, model, clip,
                                                               rebased):
    """BVH joints have no rest rotation: the export keeps names and rest positions, and
    plays back bound as one rig (no map), joint for joint what the clip itself does."""
    model = skinrender.load(model)
    take = tmp_path / "take.bvh"
    skinrender.export(model, take, clip=clip)
    from skinrender.api.motion import resolve_motion
    from skinrender.retarget import key_times

    keys = key_times(skinrender.load(take).clips[0])        # the file's rows
    times = keys[[0, len(keys) // 3, 2 * len(keys) // 3, -1]]

    match = resolve_motion(model, take).match
    assert match.exact and match.rebased == rebased
    expected, played = posed(model, times, clip=clip), posed(model, times, motion=take)
    size = np.ptp(expected[0], axis=0).max()
    for a, b in zip(expected, played):
        assert np.abs(a - b).max() < 1e-6 * size


def duplicated_take(tmp_path: Path) -> Path:
    text = big_bvh(3, 6).replace("JOINT j3", "JOINT j1", 1)
    path = tmp_path / "dup.bvh"
    path.write_text(text)
    return path


def test_duplicate_joint_names_in_a_bvh_are_told_and_a_map_cannot_name_them(tmp_path):
    take = duplicated_take(tmp_path)
    model = skinrender.load(take)
    notice, = [n for n in model.notices if "named 'j1'" in n]
    assert "2 joints" in notice and "lines 6, " in notice
    result = run("info", "--model", take)
    assert result.returncode == 0 and "named 'j1'" in result.stderr
    from skinrender.retarget.mapfile import check_map

    with pytest.raises(FormatError, match="names 2 joints of the motion") as raised:
        check_map({"j1": "j1"}, model, model)
    assert raised.value.field == "/j1"


def test_a_motion_that_names_nothing_is_said_as_a_motion(tmp_path):
    missing = tmp_path / "nowhere.bvh"
    result = CliRunner().invoke(main, ["info", "--model", "ogre", "--motion", str(missing)])
    assert result.exit_code == 1
    assert result.output.strip().startswith(f"skinrender: error: {missing}: no such motion "
                                            "file (a .bvh, a glTF with animation")
    assert "Traceback" not in result.output and len(result.output.strip().splitlines()) == 1
