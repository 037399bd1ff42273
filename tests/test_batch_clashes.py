"""A batch refuses, before anything runs, two lines that write one file (issue 16, item
7), compared where the files land (links followed) and by the names their frame patterns
give, not by the strings; and a line, or the report, that would write over a file of any
line's model."""

from __future__ import annotations

import json
import os
import shutil

import pytest
from click.testing import CliRunner

from skinrender.batch.manifest import read_manifest
from skinrender.cli import main
from skinrender.loading import bundled_models

WALK = {"command": "walk", "model": "capsule", "frames": 2, "size": "32x24"}


def manifest(folder, *lines):
    path = folder / "jobs.jsonl"
    path.write_text("".join(json.dumps(line) + "\n" for line in lines), encoding="utf-8")
    return path


def refusals(path) -> dict[int, str]:
    jobs, errors = read_manifest(path)
    return {error.line: str(error).split(": ", 1)[1] for error in errors}


@pytest.fixture
def place(tmp_path):
    (tmp_path / "fr").mkdir()
    os.symlink(".", tmp_path / "loop")
    return tmp_path


@pytest.mark.parametrize("second, both", [
    ("fr/frame_%04d.png", "fr/frame_0000.png"),      # a folder's frames are frame_%04d.png
    ("fr/frame_%d.png", "fr/frame_1000.png"),        # the same names from frame 1000 on
    ("loop/fr/", "fr/frame_0000.png"),               # the same folder through a link
    ("fr/frame_%05d.png", "fr/frame_10000.png"),
    ("fr/frame_0007.png.gif", None),                 # a GIF beside the frames: apart
    ("fr/frame_%04d_x.png", None),
])
def test_frame_patterns_that_give_one_name_clash(place, second, both):
    path = manifest(place, dict(WALK, out="fr/"), dict(WALK, out=second))
    found = refusals(path)
    if both is None:
        assert found == {}
        return
    assert found == {2: f"out {os.path.join(place, second)!r} is also an output of line 1 "
                        f"(both write {place / both})"}


def test_one_file_through_a_link_clashes(place):
    pose = {"command": "pose", "model": "capsule", "size": "32x24"}
    path = manifest(place, dict(pose, out="a.png"), dict(pose, out="loop/a.png"),
                    dict(pose, out="loop/b.png"))
    assert refusals(path) == {2: f"out {str(place / 'loop/a.png')!r} is also an output of "
                                 f"line 1 (both write {place / 'a.png'})"}


def test_an_exports_bin_and_dataset_files_clash_with_other_lines(place):
    path = manifest(place,
                    {"command": "export", "model": "capsule", "out": "e.gltf"},
                    dict(WALK, out="e.bin.gif"),                       # apart
                    {"command": "export", "model": "capsule", "out": "loop/e.GLTF"},
                    dict(WALK, out="fr/", depth=True, mask=True, views=2),
                    dict(WALK, out="fr/view1/frame_%d_mask.png"),    # fr/view1 does not exist
                    dict(WALK, out="loop/fr/view0.gif"),               # apart
                    dict(WALK, out="fr/frame_%04d_x.png", annotations="loop/a.json"),
                    dict(WALK, out="fr/frame_%04d_y.png", annotations="a.json"))
    # fr/view1 does not exist: the batch would make it (a manifest's output folders are
    # made as needed), and line 4's second view writes there.
    for made in (False, True):
        if made:
            (place / "fr" / "view1").mkdir(parents=True)
        found = refusals(path)
        assert found[3] == f"out {str(place / 'loop/e.GLTF')!r} is also an output of line " \
                           f"1 (both write {place / 'e.bin'})"       # their buffers
        assert found[5] == f"out {str(place / 'fr/view1/frame_%d_mask.png')!r} is also an " \
                           f"output of line 4 (both write " \
                           f"{place / 'fr/view1/frame_1000_mask.png'})"
        assert found[8] == f"annotations {str(place / 'a.json')!r} is also an output of " \
                           "line 7"
        assert found.keys() == {3, 5, 8}


def test_a_line_that_writes_over_any_lines_model_is_refused(place):
    model = place / "cap"
    shutil.copytree(bundled_models()["capsule"], model)
    pose = {"command": "pose", "size": "32x24"}
    path = manifest(place,
                    dict(pose, model="cap", out="p.png"),
                    dict(pose, model="capsule", out="loop/cap/mesh.obj"),
                    dict(pose, model="cap", out="cap/pose.dmat.png"))   # apart
    assert refusals(path) == {2: f"out {str(place / 'loop/cap/mesh.obj')!r} is an input of "
                                 f"the model of line 1 ({model}); choose another name"}
    before = sorted(os.listdir(place))
    result = CliRunner().invoke(main, ["batch", str(path), "--workers", "1"])
    assert result.exit_code == 1 and "nothing was run" in result.stderr
    assert sorted(os.listdir(place)) == before


def test_the_report_over_the_manifest_an_output_or_a_model_file_is_refused(place):
    """A report is a .json or .html file: the manifest, an output or a model file named
    so (here through links) is refused where it lands."""
    model = place / "cap"
    shutil.copytree(bundled_models()["capsule"], model)
    path = manifest(place, {"command": "pose", "model": "cap", "size": "32x24", "out": "p.json"})
    path = path.rename(place / "jobs.json")      # a manifest that could be a JSON report
    (place / "weights.json").symlink_to(model / "weights.dmat")
    before = {p: p.read_bytes() for p in model.iterdir()}
    for report, problem in ((place / "loop" / "jobs.json", "is the manifest"),
                            (place / "loop" / "p.json", "is also an output of line 1"),
                            (place / "loop" / "weights.json",
                             f"is an input of the model of line 1 ({model})")):
        result = CliRunner().invoke(main, ["batch", str(path), "--workers", "1",
                                           "--report", str(report)])
        assert result.exit_code == 2, result.output
        assert result.stderr.startswith("skinrender: error: Invalid value for '--report': "
                                        f"{str(report)!r} {problem}")
        assert len(result.stderr.splitlines()) == 1
        assert not (place / "p.json").exists()
        assert {p: p.read_bytes() for p in model.iterdir()} == before
