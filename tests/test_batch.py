"""``skinrender batch`` end to end with local workers: the outputs are the single commands'
outputs, the report says what happened, a rerun skips what is done, --force redoes it."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from .batch_helpers import JOBS, batch, outputs, same_output, write_manifest


@pytest.mark.slow
def test_a_batch_writes_what_the_commands_write_reports_it_and_resumes(tmp_path,
                                                                      batch_reference):
    path = write_manifest(tmp_path)
    report = tmp_path / "report.json"
    result = batch(path, "--workers", "2", "--report", report)
    assert result.exit_code == 1, result.output                  # the broken model
    broken_line = 7
    assert f"skinrender: error: {path}:{broken_line}: " in result.output
    assert "weights.dmat" in result.output
    note = "--frames applies to model folders; a glTF file is exported with its own clips"
    assert result.output.count(note) == 1
    assert "skinrender: batch: 15 done, 1 failed (" in result.output
    made, expected = outputs(tmp_path / "out"), outputs(batch_reference)
    assert sorted(made) == sorted(expected)
    assert [name for name in made if not same_output(made[name], expected[name])] == []
    assert not list((tmp_path / "out").rglob(".skinrender-*"))   # no temporaries left

    first = json.loads(report.read_text())
    assert first["manifest"] == str(path)
    assert first["counts"] == {"done": 15, "failed": 1, "skipped": 0, "interrupted": 0,
                               "not run": 0}
    rows = first["jobs"]
    assert [row["line"] for row in rows] == list(range(1, 17))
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
    assert "skinrender: batch: 0 done, 1 failed, 15 skipped (" in again.output
    second = json.loads(report.read_text())
    assert [row["status"] for row in second["jobs"]] == \
        ["failed" if row is broken else "skipped" for row in rows]
    assert {name: p.stat().st_mtime_ns for name, p in outputs(tmp_path / "out").items()} \
        == stamps

    forced = batch(path, "--workers", "2", "--force", "--report", report)
    assert forced.exit_code == 1
    assert json.loads(forced_report := report.read_text())["counts"]["done"] == 15, forced_report
    redone = outputs(tmp_path / "out")
    assert all(redone[name].stat().st_mtime_ns != stamps[name] for name in stamps)
    assert [name for name in redone if not same_output(redone[name], expected[name])] == []


def test_a_manifest_with_a_bad_line_runs_nothing(tmp_path):
    path = write_manifest(tmp_path, extra=[{"command": "pose", "model": "capsule",
                                            "size": "48", "out": "out/bad.png"}])
    result = batch(path, "--workers", "2", "--report", tmp_path / "report.json")
    assert result.exit_code == 1
    assert result.output.splitlines() == [
        f"skinrender: error: {path}:17: Invalid value for '--size': '48' is not a size like "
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


def test_a_dataset_job_writes_beside_its_manifest_and_resumes_whole(tmp_path, monkeypatch):
    """--annotations resolves against the manifest's folder, as out does (the batch runs
    from elsewhere); a finished --views dataset is skipped, one whose JSON is gone is
    redone."""
    jobs = tmp_path / "jobs"
    (jobs / "out").mkdir(parents=True)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    line = {"command": "walk", "model": "capsule", "frames": 2, "size": "48x36", "views": 2,
            "depth": True, "annotations": "out/ds.json", "out": "out/ds/"}
    path = jobs / "m.jsonl"
    path.write_text(json.dumps(line) + "\n")
    first = batch(path, "--workers", "1", "-q")
    assert first.exit_code == 0, first.output
    assert sorted(outputs(jobs / "out")) == ["ds.json"] + [
        f"ds/view{v}/frame_{k:04d}{end}" for v in range(2) for k in range(2)
        for end in (".png", "_depth.npy")]
    assert list(elsewhere.iterdir()) == []
    assert "0 done, 0 failed, 1 skipped" in batch(path, "--workers", "1", "-q").output
    (jobs / "out" / "ds.json").unlink()
    again = batch(path, "--workers", "1", "-q")
    assert "1 done, 0 failed" in again.output and (jobs / "out" / "ds.json").is_file()
