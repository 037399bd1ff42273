"""``skinrender batch`` end to end with local workers: the outputs are the single commands'
outputs, the report says what happened, a rerun skips what is done, --force redoes it."""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

from skinrender.cli import main
from skinrender.loading import bundled_models

S = "48x36"
# (output, the manifest line's options, the same job as a command line); OUT is added.
JOBS = [
    ("walk.gif", {"command": "walk", "model": "capsule", "frames": 4, "size": S},
     ["walk", "--model", "capsule", "--frames", "4", "--size", S]),
    ("walk_dqs.gif", {"command": "walk", "model": "capsule", "frames": 3, "size": S,
                      "method": "dqs", "camera": "orbit", "skeleton": True, "cycles": 2},
     ["walk", "--model", "capsule", "--frames", "3", "--size", S, "--method", "dqs",
      "--camera", "orbit", "--skeleton", "--cycles", "2"]),
    ("frames/", {"command": "walk", "model": "capsule", "frames": 3, "size": S},
     ["walk", "--model", "capsule", "--frames", "3", "--size", S]),
    ("walk_%02d.png", {"command": "walk", "model": "capsule", "frames": 2, "size": S,
                       "weights": True},
     ["walk", "--model", "capsule", "--frames", "2", "--size", S, "--weights"]),
    ("walk.mp4", {"command": "walk", "model": "capsule", "frames": 4, "size": S, "fps": 24,
                  "crf": 30},
     ["walk", "--model", "capsule", "--frames", "4", "--size", S, "--fps", "24", "--crf", "30"]),
    ("fish.gif", {"command": "play", "model": "fish", "frames": 3, "size": S},
     ["play", "--model", "fish", "--frames", "3", "--size", S]),
    ("fish_idle.gif", {"command": "play", "model": "fish", "clip": "idle", "fps": 2,
                       "size": S, "weights": "tail1"},
     ["play", "--model", "fish", "--clip", "idle", "--fps", "2", "--size", S,
      "--weights", "tail1"]),
    ("pose2.png", {"command": "pose", "model": "capsule", "pose": 2, "size": S},
     ["pose", "--model", "capsule", "--pose", "2", "--size", S]),
    ("half_back.obj", {"command": "pose", "model": "capsule", "t": -0.5},
     ["pose", "--model", "capsule", "--t", "-0.5"]),
    ("fish_at.png", {"command": "pose", "model": "fish", "clip": 1, "at": 1.5, "size": S},
     ["pose", "--model", "fish", "--clip", "1", "--at", "1.5", "--size", S]),
    ("capsule.glb", {"command": "export", "model": "capsule", "frames": 6},
     ["export", "--model", "capsule", "--frames", "6"]),
    ("capsule.gltf", {"command": "export", "model": "capsule", "fps": 12},
     ["export", "--model", "capsule", "--fps", "12"]),
    ("compare.png", {"command": "compare", "model": "capsule", "size": "64x48"},
     ["compare", "--model", "capsule", "--size", "64x48"]),
]
BROKEN = ("broken.gif", {"command": "walk", "model": "rigs/broken", "frames": 2, "size": S})


def write_manifest(folder: Path, extra=()) -> Path:
    """The dozen jobs (and a broken model's) as a manifest in ``folder``, outputs in out/."""
    (folder / "out" / "frames").mkdir(parents=True)
    broken = folder / "rigs" / "broken"
    shutil.copytree(bundled_models()["capsule"], broken)
    (broken / "weights.dmat").write_text("1 2\n0.5 0.5\n")
    lines = [dict(entry, out=f"out/{name}") for name, entry, _ in JOBS]
    lines.insert(6, dict(BROKEN[1], out=f"out/{BROKEN[0]}"))
    path = folder / "manifest.jsonl"
    path.write_text("".join(json.dumps(line) + "\n" for line in [*lines, *extra]))
    return path


def batch(*args):
    return CliRunner().invoke(main, ["batch", *map(str, args)])


def outputs(folder: Path) -> dict[str, Path]:
    """Every file under ``folder``, by its path relative to it."""
    return {str(p.relative_to(folder)): p for p in sorted(folder.rglob("*")) if p.is_file()}


def same_output(a: Path, b: Path) -> bool:
    """Images by their decoded frames, anything else byte for byte."""
    if a.suffix in (".gif", ".png"):
        with Image.open(a) as x, Image.open(b) as y:
            if getattr(x, "n_frames", 1) != getattr(y, "n_frames", 1):
                return False
            for k in range(getattr(x, "n_frames", 1)):
                x.seek(k)
                y.seek(k)
                if not np.array_equal(np.asarray(x.convert("RGB")),
                                      np.asarray(y.convert("RGB"))):
                    return False
            return True
    return a.read_bytes() == b.read_bytes()


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> Path:
    """Each job run alone by its command, as someone would type it."""
    folder = tmp_path_factory.mktemp("single") / "out"
    (folder / "frames").mkdir(parents=True)
    for name, _, args in JOBS:
        result = CliRunner().invoke(main, [*args, str(folder / name)])
        assert result.exit_code == 0, (args, result.output)
    return folder


@pytest.mark.slow
def test_a_batch_writes_what_the_commands_write_reports_it_and_resumes(tmp_path, reference):
    path = write_manifest(tmp_path)
    report = tmp_path / "report.json"
    result = batch(path, "--workers", "2", "--report", report)
    assert result.exit_code == 1, result.output                  # the broken model
    broken_line = 7
    assert f"skinrender: error: {path}:{broken_line}: " in result.output
    assert "weights.dmat" in result.output
    assert "skinrender: batch: 13 done, 1 failed (" in result.output
    made, expected = outputs(tmp_path / "out"), outputs(reference)
    assert sorted(made) == sorted(expected)
    assert [name for name in made if not same_output(made[name], expected[name])] == []
    assert not list((tmp_path / "out").rglob(".skinrender-*"))   # no temporaries left

    first = json.loads(report.read_text())
    assert first["manifest"] == str(path)
    assert first["counts"] == {"done": 13, "failed": 1, "skipped": 0, "interrupted": 0,
                               "not run": 0}
    rows = first["jobs"]
    assert [row["line"] for row in rows] == list(range(1, 15))
    assert [row["command"] for row in rows] == \
        [entry["command"] for _, entry, _ in JOBS[:6]] + ["walk"] + \
        [entry["command"] for _, entry, _ in JOBS[6:]]
    broken = rows[broken_line - 1]
    assert broken["status"] == "failed" and broken["out"] == str(tmp_path / "out" / "broken.gif")
    assert broken["error"].startswith(str(tmp_path / "rigs" / "broken" / "weights.dmat"))
    assert "\n" not in broken["error"] and "Traceback" not in broken["error"]
    done = [row for row in rows if row is not broken]
    assert all(row["status"] == "done" and row["error"] is None and row["attempts"] == 1
               and row["seconds"] > 0 for row in done)
    assert {row["out"] for row in done} == {os.path.join(tmp_path, "out", name)
                                            for name, _, _ in JOBS}

    stamps = {name: p.stat().st_mtime_ns for name, p in made.items()}
    again = batch(path, "--workers", "2", "--report", report)
    assert again.exit_code == 1
    assert "skinrender: batch: 0 done, 1 failed, 13 skipped (" in again.output
    second = json.loads(report.read_text())
    assert [row["status"] for row in second["jobs"]] == \
        ["failed" if row is broken else "skipped" for row in rows]
    assert {name: p.stat().st_mtime_ns for name, p in outputs(tmp_path / "out").items()} \
        == stamps

    forced = batch(path, "--workers", "2", "--force", "--report", report)
    assert forced.exit_code == 1
    assert json.loads(forced_report := report.read_text())["counts"]["done"] == 13, forced_report
    redone = outputs(tmp_path / "out")
    assert all(redone[name].stat().st_mtime_ns != stamps[name] for name in stamps)
    assert [name for name in redone if not same_output(redone[name], expected[name])] == []


def test_a_manifest_with_a_bad_line_runs_nothing(tmp_path):
    path = write_manifest(tmp_path, extra=[{"command": "pose", "model": "capsule",
                                            "size": "48", "out": "out/bad.png"}])
    result = batch(path, "--workers", "2", "--report", tmp_path / "report.json")
    assert result.exit_code == 1
    assert result.output.splitlines() == [
        f"skinrender: error: {path}:15: Invalid value for '--size': '48' is not a size like "
        "800x600",
        f"skinrender: error: {path}: 1 invalid line; nothing was run"]
    assert outputs(tmp_path / "out") == {}
    assert not (tmp_path / "report.json").exists()


def test_a_missing_manifest_or_report_folder_is_a_usage_error(tmp_path):
    result = batch(tmp_path / "none.jsonl")
    assert result.exit_code == 2 and "does not exist" in result.output
    path = write_manifest(tmp_path)
    result = batch(path, "--report", tmp_path / "nowhere" / "r.json")
    assert result.exit_code == 2 and "'--report'" in result.output
    assert outputs(tmp_path / "out") == {}


def test_the_example_manifest_is_valid():
    from skinrender.batch.manifest import read_manifest

    example = Path(__file__).resolve().parent.parent / "examples" / "batch.jsonl"
    jobs, errors = read_manifest(example)
    assert errors == [] and len(jobs) >= 5
    assert {job.command for job in jobs} == {"walk", "play", "pose", "export", "compare"}
    assert all(Path(job.out).parent.is_relative_to(example.parent) for job in jobs)
    assert os.path.isdir(example.parent / "out")
