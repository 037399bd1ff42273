"""No output overwrites a file its model was read from (issue 16, item 5): every command
that writes refuses, before anything renders, an output that is one of the model's input
files, the same file also through a link, with one line and exit 2 (a usage error: the
command line names one file twice), writing nothing."""

from __future__ import annotations

import os
import shutil

import numpy as np
import pytest
from click.testing import CliRunner

from skinrender.cli import main
from skinrender.loading import bundled_models, load_model

from .conftest import CORPUS
from .gltf_tools import png_bytes, skinned_builder

S = "64x48"


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args], prog_name="skinrender")


def snapshot(folder) -> dict:
    """Every file under ``folder`` (links as links) with its bytes."""
    found = {}
    for root, dirs, files in os.walk(folder):
        for name in dirs + files:
            path = os.path.join(root, name)
            if os.path.islink(path):
                found[path] = ("link", os.readlink(path))
            elif os.path.isfile(path):
                with open(path, "rb") as f:
                    found[path] = f.read()
    return found


def assert_refused(result, before: dict, folder, written: str, option: str = "OUT") -> None:
    assert result.exit_code == 2, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith(f"skinrender: error: Invalid value for {option}: "), lines[0]
    assert f"{written!r}" in lines[0] and "is an input of the model" in lines[0], lines[0]
    assert "choose another name" in lines[0]
    assert snapshot(folder) == before, "something was written"


@pytest.fixture
def folder_model(tmp_path):
    """A copy of the capsule's model folder, and a link 'loop' to its parent."""
    model = tmp_path / "cap"
    shutil.copytree(bundled_models()["capsule"], model)
    os.symlink(".", tmp_path / "loop")
    return model


@pytest.fixture
def gltf_model(tmp_path):
    """A .gltf with its buffer and its texture beside it, the texture named as the
    first PNG frame of a folder (frame_0001.png)."""
    builder = skinned_builder()
    builder.json["images"][0] = {"uri": "frame_0001.png"}
    text, data = builder.to_gltf("quad.bin")
    (tmp_path / "quad.gltf").write_text(text)
    (tmp_path / "quad.bin").write_bytes(data)
    (tmp_path / "frame_0001.png").write_bytes(png_bytes(np.full((2, 2, 4), 90, np.uint8)))
    return tmp_path / "quad.gltf"


def test_a_model_records_every_file_its_load_read(folder_model, gltf_model):
    reads = [r.path for r in load_model(str(folder_model)).inputs]
    assert sorted(map(os.path.basename, reads)) == sorted(os.listdir(folder_model))
    reads = [os.path.basename(r.path) for r in load_model(str(gltf_model)).inputs]
    assert reads == ["quad.gltf", "quad.bin", "frame_0001.png"]


def test_export_over_its_own_buffer_is_refused(gltf_model):
    folder = gltf_model.parent
    before = snapshot(folder)
    result = run("export", "--model", gltf_model, folder / "quad.gltf")
    assert_refused(result, before, folder, str(folder / "quad.gltf"))
    (folder / "other").mkdir()
    os.rename(folder / "quad.gltf", folder / "other" / "quad.gltf")   # the .bin is named
    shutil.move(folder / "quad.bin", folder / "other" / "quad.bin")  # by the same stem
    (folder / "other" / "frame_0001.png").write_bytes((folder / "frame_0001.png").read_bytes())
    before = snapshot(folder)
    result = run("export", "--model", folder / "other" / "quad.gltf", folder / "other" / "quad.gltf")
    assert_refused(result, before, folder, str(folder / "other" / "quad.gltf"))


@pytest.mark.skipif(not (CORPUS / "gltf" / "RiggedSimple").is_dir(),
                    reason="../shared/corpus/gltf/RiggedSimple is not here")
def test_the_issues_case_rigged_simple_exported_over_its_bin(tmp_path):
    """In a copy of RiggedSimple's folder, export RiggedSimple.gltf RiggedSimple0.gltf
    would write RiggedSimple0.bin over the model's buffer of that name."""
    folder = tmp_path / "RiggedSimple"
    shutil.copytree(CORPUS / "gltf" / "RiggedSimple", folder)
    before = snapshot(tmp_path)
    result = run("export", "--model", folder / "RiggedSimple.gltf",
                 folder / "RiggedSimple0.gltf")
    assert_refused(result, before, tmp_path, str(folder / "RiggedSimple0.bin"))
    assert load_model(str(folder / "RiggedSimple.gltf")).parts      # it loads as before


def test_pose_over_a_file_of_its_folder_also_through_links_is_refused(tmp_path, folder_model):
    os.symlink(folder_model / "weights.dmat", tmp_path / "w.png")
    before = snapshot(tmp_path)
    for out in (folder_model / "mesh.obj", tmp_path / "loop" / "cap" / "mesh.obj",
                tmp_path / "w.png"):
        result = run("pose", "--model", folder_model, "--size", S, out)
        assert_refused(result, before, tmp_path, str(out))
    assert "(the same file as " in result.stderr        # the link says where it leads


def test_compare_and_a_gif_through_a_link_to_an_input_are_refused(tmp_path, gltf_model):
    os.symlink("quad.bin", tmp_path / "sheet.png")
    os.symlink("quad.gltf", tmp_path / "walk.gif")
    before = snapshot(tmp_path)
    result = run("compare", "--model", gltf_model, "--size", S, tmp_path / "sheet.png")
    assert_refused(result, before, tmp_path, str(tmp_path / "sheet.png"))
    result = run("play", "--model", gltf_model, "--frames", 2, "--size", S, "-q",
                 tmp_path / "walk.gif")
    assert_refused(result, before, tmp_path, str(tmp_path / "walk.gif"))


def test_png_frames_whose_pattern_names_an_input_are_refused(tmp_path, gltf_model):
    """The texture frame_0001.png lies where play's frames go: a frame would replace it
    (and a shorter run would remove it as an earlier run's frame)."""
    os.symlink(".", tmp_path / "loop")
    before = snapshot(tmp_path)
    for out, folder in ((tmp_path, tmp_path), (tmp_path / "frame_%04d.png", tmp_path),
                        (tmp_path / "loop" / "frame_%04d.png", tmp_path / "loop")):
        result = run("play", "--model", gltf_model, "--frames", 2, "--size", S, "-q", out)
        assert_refused(result, before, tmp_path, str(folder / "frame_0001.png"))
    # A pattern that names no input renders (frame_%d.png gives frame_1.png).
    result = run("play", "--model", gltf_model, "--frames", 2, "--size", S, "-q",
                 tmp_path / "frame_%d.png")
    assert result.exit_code == 0, result.output
    assert (tmp_path / "frame_1.png").is_file()


def test_dataset_files_over_inputs_are_refused(tmp_path, folder_model):
    (tmp_path / "ds").mkdir()
    os.symlink(folder_model / "pose.dmat", tmp_path / "ds" / "frame_0000_depth.npy")
    os.symlink(folder_model / "skeleton.bf", tmp_path / "ann.json")
    before = snapshot(tmp_path)
    result = run("walk", "--model", folder_model, "--frames", 2, "--size", S, "-q",
                 "--depth", tmp_path / "ds")
    assert_refused(result, before, tmp_path, str(tmp_path / "ds" / "frame_0000_depth.npy"))
    result = run("walk", "--model", folder_model, "--frames", 2, "--size", S, "-q",
                 "--annotations", tmp_path / "ann.json", tmp_path / "ds" / "f_%d.png")
    assert_refused(result, before, tmp_path, str(tmp_path / "ann.json"), "'--annotations'")
    (tmp_path / "ds" / "frame_0000_depth.npy").unlink()
    (tmp_path / "ds" / "view1").mkdir()
    os.symlink(folder_model / "pose.dmat", tmp_path / "ds" / "view1" / "frame_0003.png")
    before = snapshot(tmp_path)
    result = run("walk", "--model", folder_model, "--frames", 2, "--size", S, "-q",
                 "--views", 2, tmp_path / "ds")
    assert_refused(result, before, tmp_path, str(tmp_path / "ds" / "view1" / "frame_0003.png"))


MOTION = """HIERARCHY
ROOT segment0
{
  OFFSET 0 0 0
  CHANNELS 3 Zrotation Yrotation Xrotation
  JOINT segment1
  {
    OFFSET 0 0.5 0
    CHANNELS 3 Zrotation Yrotation Xrotation
    End Site
    {
      OFFSET 0 0.5 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.5
0 0 0 0 0 0
0 0 10 0 0 20
"""


@pytest.fixture
def reads(tmp_path):
    """A motion (a BVH take on the capsule's names), a joint map, a parts map, a
    background image: files a render reads besides its model."""
    from PIL import Image

    (tmp_path / "take.bvh").write_text(MOTION)
    (tmp_path / "map.json").write_text('{"segment0": "segment0"}')
    (tmp_path / "parts.json").write_text('{"all": ["segment0"]}')
    Image.new("RGB", (8, 6), (10, 20, 30)).save(tmp_path / "bg.png")
    return tmp_path


@pytest.mark.parametrize("args, written, what", [
    (["pose", "--size", S, "--motion", "{d}/take.bvh", "--map", "{d}/map.json",
      "{d}/map.json"], "map.json", "the pose"),
    (["export", "--motion", "{d}/take.bvh", "{d}/take.bvh"], "take.bvh", "the motion"),
    (["export", "--motion", "{d}/take.bvh", "--map", "{d}/map.json", "{d}/x.gltf"],
     None, None),
    (["play", "--size", S, "--motion", "{d}/take.bvh", "--frames", "1", "--parts",
      "{d}/parts.json", "--annotations", "{d}/parts.json", "{d}/out/"], "parts.json",
     "the parts map"),
    (["walk", "--size", S, "--frames", "1", "--background", "{d}/bgs", "{d}/bgs"],
     "bgs/frame_0000.png", "the background images"),
    (["walk", "--size", S, "--frames", "1", "--background", "{d}/bgs", "{d}/frames/"],
     None, None),
])
def test_outputs_over_the_files_options_read_are_refused(reads, args, written, what):
    """A motion, a joint map, a parts map and background images are read like the model:
    no output may write over them (exit 2, one line, nothing written)."""
    from PIL import Image

    (reads / "bgs").mkdir()
    Image.new("RGB", (8, 6), (10, 20, 30)).save(reads / "bgs" / "frame_0000.png")
    before = snapshot(reads)
    result = run(*(a.format(d=reads) for a in args), "--model", "capsule")
    if written is None:       # the same options with outputs elsewhere work
        assert result.exit_code == 0, result.output
        return
    assert result.exit_code == 2, result.output
    line = result.stderr.strip()
    assert len(line.splitlines()) == 1 and f"is an input of {what}" in line, line
    assert f"{reads / written}'" in line, line
    assert snapshot(reads) == before


def test_a_batch_line_may_not_write_over_another_lines_motion(reads):
    from skinrender.batch.manifest import read_manifest

    manifest = reads / "jobs.jsonl"
    manifest.write_text(
        '{"command": "play", "model": "capsule", "motion": "take.bvh", "frames": 1, '
        '"out": "a.gif"}\n'
        '{"command": "pose", "model": "capsule", "out": "take.bvh.png"}\n'
        '{"command": "pose", "model": "capsule", "motion": "take.bvh", "map": "map.json", '
        '"out": "map.json"}\n')
    jobs, errors = read_manifest(manifest)
    assert [e.line for e in errors] == [3]
    assert "is a file that this line reads" in str(errors[0]) and "map.json" in str(errors[0])
    assert jobs[0].reads == (str(reads / "take.bvh"),)
