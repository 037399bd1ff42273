"""A batch that is stopped (Ctrl-C, SIGTERM) or loses a worker: only finished outputs,
the report says what happened, a rerun does the rest, a dead worker's job is retried
once. Real processes, signals and kills; only processes the test started are signalled."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from PIL import Image


TEMPORARY = re.compile(r"\.skinrender-[0-9a-f]{8}-[0-9a-f]{8}-([0-9]+)-")


def walk_line(name: str, frames: int) -> str:
    return json.dumps({"command": "walk", "model": "capsule", "frames": frames,
                       "size": "32x24", "out": f"out/{name}"})


def start(folder: Path, lines: list[str], *options: str) -> subprocess.Popen:
    (folder / "out").mkdir(exist_ok=True)
    (folder / "m.jsonl").write_text("\n".join(lines) + "\n")
    return subprocess.Popen([sys.executable, "-m", "skinrender", "batch", "m.jsonl",
                             "--report", "report.json", *options], cwd=folder,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)   # its own group, as a terminal's job


def wait_for(condition, proc, timeout: float = 60.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        found = condition()
        if found:
            return found
        if proc.poll() is not None:
            pytest.fail(f"the batch ended first: {proc.communicate()}")
        time.sleep(0.02)
    proc.kill()
    pytest.fail("timed out")


def writers(folder: Path) -> set[int]:
    """The pids in the temporary names of outputs being written now."""
    return {int(m[1]) for p in folder.iterdir() if (m := TEMPORARY.match(p.name))}


def gif_frames(path: Path) -> int:
    with Image.open(path) as gif:
        return gif.n_frames


@pytest.mark.slow
@pytest.mark.parametrize("signum, group", [(signal.SIGINT, True), (signal.SIGTERM, False)],
                         ids=["ctrl-c", "sigterm-to-the-batch"])
def test_a_stopped_batch_keeps_only_finished_outputs_and_a_rerun_does_the_rest(
        tmp_path, signum, group):
    frames = 300
    names = [f"w{k}.gif" for k in range(6)]
    proc = start(tmp_path, [walk_line(name, frames) for name in names], "--workers", "2",
                 "--report", "report.html")
    out = tmp_path / "out"
    wait_for(lambda: any((out / n).exists() for n in names) and writers(out), proc)
    if group:
        os.killpg(proc.pid, signum)
    else:
        proc.send_signal(signum)
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, stderr
    assert stderr.splitlines()[-1] == \
        "skinrender: interrupted; the files written before the stop are kept"
    assert not list(out.glob(".skinrender-*"))               # nothing half written
    finished = sorted(p.name for p in out.iterdir())
    assert 1 <= len(finished) < len(names)
    assert all(gif_frames(out / name) == frames for name in finished)
    report = json.loads((tmp_path / "report.json").read_text())
    statuses = {Path(row["out"]).name: row["status"] for row in report["jobs"]}
    assert {n for n, s in statuses.items() if s == "done"} == set(finished)
    assert set(statuses.values()) - {"done"} <= {"interrupted", "not run"}
    page = (tmp_path / "report.html").read_text()          # the page too, whole
    cards = re.findall(r'<article class="card ([a-z-]+)" id="line-(\d+)">', page)
    assert cards == [(statuses[name].replace(" ", "-"), str(k + 1))
                     for k, name in enumerate(names)]
    assert page.count('<img src="out/') == len(finished) and page.endswith("</html>\n")

    rerun = start(tmp_path, [walk_line(name, frames) for name in names], "--workers", "2")
    _, stderr = rerun.communicate(timeout=120)
    assert rerun.returncode == 0, stderr
    report = json.loads((tmp_path / "report.json").read_text())
    assert {Path(r["out"]).name for r in report["jobs"] if r["status"] == "skipped"} \
        == set(finished)
    assert report["counts"]["done"] == len(names) - len(finished)
    assert all(gif_frames(out / name) == frames for name in names)


@pytest.mark.slow
@pytest.mark.parametrize("kills", [1, 2])
def test_a_job_whose_worker_dies_is_retried_once(tmp_path, kills):
    frames = 400
    proc = start(tmp_path, [walk_line("long.gif", frames), walk_line("short.gif", 2)],
                 "--workers", "1")
    out = tmp_path / "out"
    killed = set()
    for _ in range(kills):
        # The worker's pid is in the name of the temporary it writes the GIF under.
        pid = wait_for(lambda: writers(out) - killed, proc).pop()
        os.kill(pid, signal.SIGKILL)      # a worker of the batch this test started
        killed.add(pid)
    _, stderr = proc.communicate(timeout=120)
    report = json.loads((tmp_path / "report.json").read_text())
    long, short = report["jobs"]
    assert short["status"] == "done" and short["attempts"] == 1
    assert long["attempts"] == 2
    if kills == 1:
        assert proc.returncode == 0, stderr
        assert long["status"] == "done" and gif_frames(out / "long.gif") == frames
    else:
        assert proc.returncode == 1
        assert long["status"] == "failed"
        assert long["error"] == "its worker died twice (killed by SIGKILL)"
        assert "m.jsonl:1: its worker died twice (killed by SIGKILL)" in stderr
        assert not (out / "long.gif").exists()
    assert not list(out.glob(".skinrender-*"))


@pytest.mark.slow
def test_workers_end_with_a_batch_killed_outright(tmp_path):
    proc = start(tmp_path, [walk_line("long.gif", 100000)], "--workers", "1")
    pid = wait_for(lambda: writers(tmp_path / "out"), proc).pop()
    proc.kill()                                  # SIGKILL: no cleanup in the batch
    proc.communicate()
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return
        time.sleep(0.05)
    os.kill(pid, signal.SIGKILL)
    pytest.fail("the worker outlived its batch")


def test_the_progress_bar_counts_jobs_on_a_terminal_only(tmp_path):
    import pty

    lines = [json.dumps({"command": "pose", "model": "capsule", "size": "32x24",
                         "out": f"out/p{k}.png"}) for k in range(2)]
    for quiet, expected in ((False, True), (True, False)):
        leader, follower = pty.openpty()
        (tmp_path / "out").mkdir(exist_ok=True)
        (tmp_path / "m.jsonl").write_text("\n".join(lines) + "\n")
        proc = subprocess.Popen([sys.executable, "-m", "skinrender", "batch", "m.jsonl",
                                 "--workers", "1", "--force", *(["-q"] if quiet else [])],
                                cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=follower)
        os.close(follower)
        shown = b""
        while True:
            try:
                chunk = os.read(leader, 4096)
            except OSError:                          # the batch closed the terminal
                break
            if not chunk:
                break
            shown += chunk
        os.close(leader)
        assert proc.wait(timeout=60) == 0
        text = shown.decode()
        assert ("batch: 0 done, 0 failed, 2 left" in text) is expected, text
        assert ("batch: 2 done, 0 failed, 0 left" in text) is expected, text
        assert "skinrender: batch: 2 done, 0 failed (" in text
