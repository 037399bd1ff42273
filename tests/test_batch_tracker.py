"""The local pool's processes and multiprocessing's resource tracker (issue 16, item 10):
killing the tracker that ``spawn`` starts beside a batch, and then one of the workers (so
that a new worker is spawned without it), prints at most one line, and the batch still
finishes every job.

The pool talks to its workers through pipes, which hold no named semaphores: the tracker
has nothing to watch, so its death loses nothing (a killed tracker used to make its
successor print a KeyError traceback for each semaphore of the pool's queues).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

from .conftest import ROOT

JOBS = 6


def children(pid: int) -> list[tuple[int, str]]:
    """(pid, command line) of the processes whose parent is ``pid``."""
    found = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as f:
                parent = int(f.read().rsplit(")", 1)[1].split()[1])
            with open(f"/proc/{entry}/cmdline", "rb") as f:
                command = f.read().replace(b"\0", b" ").decode(errors="replace")
        except (OSError, ValueError, IndexError):
            continue
        if parent == pid:
            found.append((int(entry), command))
    return found


def wait_for(pid: int, word: str, proc, timeout: float = 60.0) -> int:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        assert proc.poll() is None, proc.communicate()
        for child, command in children(pid):
            if word in command:
                return child
        time.sleep(0.02)
    raise AssertionError(f"no child process with {word!r} in its command line")


def test_killing_the_resource_tracker_says_one_line_at_most_and_the_batch_finishes(tmp_path):
    manifest = tmp_path / "jobs.jsonl"
    manifest.write_text("".join(json.dumps(
        {"command": "walk", "model": "capsule", "frames": 6, "size": "48x36",
         "out": f"w{k}.gif"}) + "\n" for k in range(JOBS)))
    proc = subprocess.Popen([sys.executable, "-m", "skinrender", "batch", "--workers", "2",
                             "--report", str(tmp_path / "report.json"), str(manifest)],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    try:
        tracker = wait_for(proc.pid, "resource_tracker", proc)
        os.kill(tracker, signal.SIGKILL)
        worker = wait_for(proc.pid, "spawn_main", proc)
        time.sleep(0.5)                   # it loads OpenGL, takes a job
        os.kill(worker, signal.SIGKILL)   # a new worker is spawned, the tracker gone
        _, stderr = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, stderr
    lines = stderr.strip().splitlines()
    assert lines[-1].startswith(f"skinrender: batch: {JOBS} done, 0 failed"), stderr
    assert len(lines) <= 2, stderr                 # the summary and one line at most
    report = json.loads((tmp_path / "report.json").read_text())
    assert [job["status"] for job in report["jobs"]] == ["done"] * JOBS
    assert all((tmp_path / f"w{k}.gif").is_file() for k in range(JOBS))
