"""``skinrender batch --ray ADDRESS`` on a real Ray cluster that the test starts (a head
on loopback, in a private network namespace: see tests/ray_cluster.py): the same
outputs as the single commands, and the same report as local workers give."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

from .batch_helpers import outputs, same_output, write_manifest
from .conftest import ROOT


def namespace_problem() -> str | None:
    """Why a private network namespace with Ray cannot be had here, or None."""
    try:
        import ray  # noqa: F401
    except ImportError:
        return "Ray is not installed (the test extra installs it)"
    if not (shutil.which("unshare") and shutil.which("ip")):
        return "no unshare or ip command (util-linux, iproute2)"
    if os.geteuid() != 0:
        return "not root: cannot make a network namespace"
    probe = subprocess.run(["unshare", "-n", "ip", "link", "set", "lo", "up"],
                           capture_output=True, text=True)
    if probe.returncode != 0:
        return f"unshare -n fails here: {probe.stderr.strip()}"
    return None


def walk_lines(folder, frames: int, count: int) -> None:
    (folder / "out").mkdir(parents=True)
    (folder / "m.jsonl").write_text("".join(
        json.dumps({"command": "walk", "model": "capsule", "frames": frames, "size": "32x24",
                    "out": f"out/w{k}.gif"}) + "\n" for k in range(count)))


def gif_frames(path) -> int:
    from PIL import Image

    with Image.open(path) as gif:
        return gif.n_frames


@pytest.mark.slow
def test_batches_on_a_ray_cluster_write_what_the_commands_write_retry_and_stop(
        tmp_path, batch_reference):
    problem = namespace_problem()
    if problem:
        pytest.skip(problem)
    path = write_manifest(tmp_path / "all")
    walk_lines(tmp_path / "killed", 400, 2)
    walk_lines(tmp_path / "stopped", 300, 6)
    walk_lines(tmp_path / "local", 100, 1)
    spec = [{"folder": str(tmp_path / "local"), "act": "nice", "local": True,
             "args": ["m.jsonl", "--workers", "1"]},
            {"folder": str(tmp_path / "all"), "args": [str(path), "--report", "report.json",
             "--workers", "2", "--gpus-per-worker", "0.5"]},
            {"folder": str(tmp_path / "killed"), "act": "kill",
             "args": ["m.jsonl", "--report", "report.json", "--workers", "1"]},
            {"folder": str(tmp_path / "stopped"), "act": "interrupt",
             "args": ["m.jsonl", "--report", "report.json", "--workers", "2"]}]
    (tmp_path / "spec.json").write_text(json.dumps(spec))
    temp = tempfile.mkdtemp(prefix="sr-ray-", dir="/tmp")    # Ray's socket paths are short
    try:
        proc = subprocess.run(["unshare", "-n", sys.executable,
                               str(ROOT / "tests" / "ray_cluster.py"), temp,
                               str(tmp_path / "spec.json"), str(tmp_path / "results.json")],
                              cwd=ROOT, capture_output=True, text=True, timeout=400)
    finally:
        shutil.rmtree(temp, ignore_errors=True)
    assert proc.returncode == 0, proc.stderr
    local, every, killed, stopped = json.loads((tmp_path / "results.json").read_text())

    # --ray alone: a Ray of its own, whose actors run at the normal niceness.
    assert local["code"] == 0, local["stderr"]
    assert "skinrender: batch: 1 done, 0 failed (" in local["stderr"]
    assert local["acted"] == {"nice": 0} and gif_frames(tmp_path / "local" / "out" / "w0.gif") == 100

    # The dozen jobs and the broken model: the single commands' outputs, one failure.
    assert every["code"] == 1, every["stderr"]
    assert "skinrender: batch: 15 done, 1 failed (" in every["stderr"], every["stderr"]
    made, expected = outputs(tmp_path / "all" / "out"), outputs(batch_reference)
    assert sorted(made) == sorted(expected)
    assert [name for name in made if not same_output(made[name], expected[name])] == []
    report = json.loads((tmp_path / "all" / "report.json").read_text())
    assert report["counts"] == {"done": 15, "failed": 1, "skipped": 0, "interrupted": 0,
                                "not run": 0}
    broken = [row for row in report["jobs"] if row["status"] == "failed"]
    assert [row["line"] for row in broken] == [7]
    assert broken[0]["error"].startswith(
        str(tmp_path / "all" / "rigs" / "broken" / "weights.dmat"))
    assert all(row["attempts"] == 1 for row in report["jobs"])

    # An actor killed while it writes: its job goes to a new actor, once.
    assert killed["acted"] and killed["code"] == 0, killed["stderr"]
    rows = json.loads((tmp_path / "killed" / "report.json").read_text())["jobs"]
    assert [(r["status"], r["attempts"]) for r in rows] == [("done", 2), ("done", 1)]
    assert gif_frames(tmp_path / "killed" / "out" / "w0.gif") == 400
    assert not list((tmp_path / "killed" / "out").glob(".skinrender-*"))

    # Ctrl-C: the jobs in hand finish, the rest do not start; 130.
    assert stopped["acted"] and stopped["code"] == 130, stopped["stderr"]
    assert stopped["stderr"].splitlines()[-1] == \
        "skinrender: interrupted; the files written before the stop are kept"
    out = tmp_path / "stopped" / "out"
    assert not list(out.glob(".skinrender-*"))
    finished = {p.name for p in out.iterdir()}
    assert 2 <= len(finished) < 6 and all(gif_frames(out / n) == 300 for n in finished)
    rows = json.loads((tmp_path / "stopped" / "report.json").read_text())["jobs"]
    assert {Path(r["out"]).name for r in rows if r["status"] == "done"} == finished
    assert {r["status"] for r in rows if r["status"] != "done"} == {"not run"}


def files_under(folder: Path) -> dict[str, bytes]:
    return {p.relative_to(folder).as_posix(): p.read_bytes()
            for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.mark.slow
def test_a_node_without_the_drivers_folders_sends_its_outputs_back(tmp_path):
    """Two nodes, the second with its own private view of the batch's folder: every
    output is written once, where the manifest says, with the bytes a local batch gives
    (the local ones by the driver, the URL ones by each worker, to moto's S3 server in the
    namespace); the report names the node of each job."""
    problem = namespace_problem()
    if problem:
        pytest.skip(problem)
    private, reference = tmp_path / "private", tmp_path / "reference"
    lines = [{"command": "walk", "model": "capsule", "frames": 3, "size": "32x24",
              "out": f"out/w{k}.gif"} for k in range(4)]
    lines += [{"command": "walk", "model": "capsule", "frames": 2, "size": "32x24",
               "views": 2, "depth": True, "annotations": f"out/a{k}.json",
               "out": f"out/set{k}/"} for k in range(2)]
    stored = [{"command": "walk", "model": "capsule", "frames": 2, "size": "32x24",
               "depth": True, "out": f"s3://cluster/s{k}/"} for k in range(2)]
    for folder, more in ((private, stored), (reference, [
            {**line, "out": line["out"].replace("s3://cluster/", "out/")} for line in stored])):
        (folder / "out").mkdir(parents=True)
        (folder / "m.jsonl").write_text("".join(json.dumps(line) + "\n"
                                                for line in lines + more))
    lines += stored
    for folder in (private, reference):     # an earlier, longer run's frame: replaced
        (folder / "out" / "set0" / "view1").mkdir(parents=True)
        (folder / "out" / "set0" / "view1" / "frame_0005.png").write_bytes(b"earlier")
    dump = tmp_path / "s3"
    dump.mkdir()
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    local = subprocess.run([sys.executable, "-m", "skinrender", "batch", "m.jsonl", "-q",
                            "--workers", "1"], cwd=reference, env=env, capture_output=True,
                           text=True, timeout=240)
    assert local.returncode == 0, local.stderr
    spec = [{"folder": str(private), "args": ["m.jsonl", "--report", "report.json",
                                              "--workers", "3"]}]
    (tmp_path / "spec.json").write_text(json.dumps(spec))
    temp = tempfile.mkdtemp(prefix="sr-ray-", dir="/tmp")
    try:
        proc = subprocess.run(["unshare", "-n", sys.executable,
                               str(ROOT / "tests" / "ray_cluster.py"), temp,
                               str(tmp_path / "spec.json"), str(tmp_path / "results.json"),
                               str(private)],
                              cwd=ROOT, env={**env, "S3_DUMP": str(dump)},
                              capture_output=True, text=True, timeout=400)
    finally:
        shutil.rmtree(temp, ignore_errors=True)
    assert proc.returncode == 0, proc.stderr
    [run] = json.loads((tmp_path / "results.json").read_text())
    assert run["code"] == 0, run["stderr"]
    report = json.loads((private / "report.json").read_text())
    assert report["counts"]["done"] == len(lines)
    nodes = [row["node"] for row in report["jobs"]]
    assert set(nodes) == {"head", "private"}, nodes
    assert all(row["node_id"] for row in report["jobs"])
    made = {**files_under(private / "out"), **files_under(dump)}
    assert made == files_under(reference / "out")
    assert "set0/view1/frame_0005.png" not in made
    assert len(made) == 4 + 2 * (2 * 2 * 2) + 2 + 2 * 2 * 2
