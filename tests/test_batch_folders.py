"""A batch makes its outputs' missing folders when each job runs (skinrender/batch/folders.py);
the commands themselves keep refusing a missing folder."""

from __future__ import annotations

import json
import os
import stat

import pytest
from click.testing import CliRunner

from skinrender.batch.folders import folders_to_make
from skinrender.batch.manifest import read_manifest
from skinrender.cli import main

from .batch_helpers import batch

S = "32x24"


def write_lines(path, lines):
    path.write_text("".join(json.dumps(line) + "\n" for line in lines))
    return path


def folder_mode(path) -> int:
    return stat.S_IMODE(os.stat(path).st_mode)


def test_which_folders_a_job_makes(tmp_path):
    root = tmp_path / "jobs"
    made = folders_to_make(["out/a/x.gif", "out/a/y.json", "runs/r1/", "../outside/z.gif",
                            "out/../up.gif", str(tmp_path / "abs" / "w.glb")], root)
    assert made == (str(root / "out" / "a"),        # once, for two outputs
                    str(root / "runs"),             # a new frames folder: its parent
                    str(root),                      # inside, once '..' is resolved
                    str(tmp_path / "abs"))          # absolute: where it says
    assert folders_to_make(["../outside/z.gif", "a/../../b/c.gif"], root) == ()


def test_missing_folders_are_made_when_the_jobs_run(tmp_path):
    elsewhere = tmp_path / "elsewhere" / "deep"
    path = write_lines(tmp_path / "m.jsonl", [
        {"command": "walk", "model": "capsule", "frames": 2, "size": S,
         "out": "renders/a/walk.gif"},
        {"command": "pose", "model": "capsule", "pose": 2, "size": S,
         "out": "renders/a/pose.png"},                                  # the same new folder
        {"command": "walk", "model": "capsule", "frames": 2, "size": S,
         "annotations": "labels/x/run1.json", "out": "sets/run1/"},
        {"command": "export", "model": "capsule", "frames": 2, "out": str(elsewhere / "c.glb")},
    ])
    jobs, errors = read_manifest(path)
    assert errors == []
    assert [job.folders for job in jobs][2:] == [
        (str(tmp_path / "sets"), str(tmp_path / "labels" / "x")), (str(elsewhere),)]
    assert sorted(os.listdir(tmp_path)) == ["m.jsonl"]          # checking made nothing

    result = batch(path, "--workers", "2", "-q")
    assert result.exit_code == 0, result.output
    for output in ("renders/a/walk.gif", "renders/a/pose.png", "sets/run1/frame_0000.png",
                   "sets/run1/frame_0001.png", "labels/x/run1.json"):
        assert (tmp_path / output).is_file(), output
    assert (elsewhere / "c.glb").is_file()
    umask = os.umask(0)
    os.umask(umask)
    for folder in ("renders", "renders/a", "sets", "labels", "labels/x", "elsewhere",
                   "elsewhere/deep"):
        assert folder_mode(tmp_path / folder) == 0o777 & ~umask, folder


def test_a_folder_that_cannot_be_made_fails_its_job_alone(tmp_path):
    (tmp_path / "blocker").write_text("a file\n")
    path = write_lines(tmp_path / "m.jsonl", [
        {"command": "pose", "model": "capsule", "size": S, "out": "blocker/a.png"},
        {"command": "pose", "model": "capsule", "size": S, "out": "blocker/sub/b.png"},
        {"command": "pose", "model": "capsule", "size": S, "out": "fine/c.png"},
    ])
    report = tmp_path / "r.json"
    result = batch(path, "--workers", "1", "-q", "--report", report)
    assert result.exit_code == 1
    lines = result.output.splitlines()
    assert f"skinrender: error: {path}:1: cannot make the folder " \
           f"{str(tmp_path / 'blocker')!r}: a file of that name is in the way" in lines
    assert f"skinrender: error: {path}:2: cannot make the folder " \
           f"{str(tmp_path / 'blocker' / 'sub')!r}: one of its parents is a file" in lines
    assert [row["status"] for row in json.loads(report.read_text())["jobs"]] == \
        ["failed", "failed", "done"]
    assert (tmp_path / "fine" / "c.png").is_file()
    assert (tmp_path / "blocker").read_text() == "a file\n"


@pytest.mark.parametrize("args", [
    ["walk", "--model", "capsule", "--frames", "2", "missing/a.gif"],
    ["walk", "--model", "capsule", "--frames", "2", "missing/new/"],
    ["pose", "--model", "capsule", "missing/p.png"],
    ["export", "--model", "capsule", "missing/c.glb"],
    ["compare", "--model", "capsule", "missing/c.png"],
    ["walk", "--model", "capsule", "--annotations", "missing/a.json", "frames/"],
])
def test_the_commands_still_refuse_a_missing_folder(tmp_path, monkeypatch, args):
    monkeypatch.chdir(tmp_path)
    result = CliRunner().invoke(main, args)
    assert result.exit_code == 2, result.output
    assert "folder 'missing' does not exist" in result.output
    assert os.listdir(tmp_path) == []


def test_only_the_batchs_check_accepts_a_folder_it_will_make(tmp_path):
    """One code path: the check the commands and the API run accepts a missing folder
    within folders_made() (the batch's check of a line), and nowhere else."""
    import skinrender
    from skinrender.api.options import OptionError
    from skinrender.api.targets import check_output_folder, folders_made

    out = tmp_path / "new" / "a.glb"
    with folders_made({str(tmp_path / "new")}):
        assert check_output_folder(out) == out
        with pytest.raises(OptionError, match="does not exist"):
            check_output_folder(tmp_path / "other" / "a.glb")
    with pytest.raises(OptionError, match="folder .*new' does not exist"):
        check_output_folder(out)
    with pytest.raises(OptionError, match="does not exist"):
        skinrender.export(skinrender.load("capsule"), out)
    assert not (tmp_path / "new").exists()
