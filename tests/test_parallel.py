"""--jobs N renders the same frames as one process, in order; its workers end with it."""

from __future__ import annotations

import os
import queue
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from click.testing import CliRunner

from skinrender.cli import main
from skinrender.errors import SkinrenderError
from skinrender.parallel import _receive

from .conftest import ROOT


def walk_pngs(folder, jobs: int, frames: int = 7) -> dict[str, bytes]:
    folder.mkdir()
    result = CliRunner().invoke(main, ["walk", "--frames", str(frames), "--size", "48x36",
                                       "--backend", "osmesa", "--jobs", str(jobs), "-q",
                                       str(folder)])
    assert result.exit_code == 0, result.output
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


@pytest.mark.parametrize("jobs", [2, 3])
def test_jobs_give_identical_frames(tmp_path, jobs):
    one = walk_pngs(tmp_path / "one", 1)
    many = walk_pngs(tmp_path / "many", jobs)
    assert list(one) == [f"frame_{k:04d}.png" for k in range(7)]
    assert many == one
    assert len(set(one.values())) > 3          # the frames do differ from each other


def test_more_jobs_than_frames(tmp_path):
    assert walk_pngs(tmp_path / "a", 4, frames=2) == walk_pngs(tmp_path / "b", 1, frames=2)


class FakeWorker:
    name, exitcode = "skinrender-render-1", -9

    def __init__(self, alive):
        self.alive = alive

    def is_alive(self):
        return self.alive


def test_worker_error_reaches_the_parent():
    source = queue.Queue()
    source.put(("error", "no OpenGL for offscreen rendering"))
    with pytest.raises(SkinrenderError, match="no OpenGL"):
        _receive(source, FakeWorker(True), 0)


def test_dead_worker_is_reported():
    with pytest.raises(SkinrenderError, match="stopped .*exit code -9.* before frame 5"):
        _receive(queue.Queue(), FakeWorker(False), 5)


def test_worker_out_of_memory_reaches_the_parent_as_memory_error():
    source = queue.Queue()
    source.put(("memory", "Unable to allocate 256. MiB"))
    with pytest.raises(MemoryError, match="256"):
        _receive(source, FakeWorker(True), 0)


# Workers of a real walk: they die with their parent, even one killed outright, and a
# SIGTERM ends a worker (which the parent reports as an interruption).

def process_table() -> dict[int, tuple[int, str]]:
    """pid -> (parent pid, state) of every process, from /proc."""
    table = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            text = stat.read_text()
        except OSError:
            continue
        state, ppid = text[text.rindex(")") + 2:].split()[:2]
        table[int(stat.parent.name)] = (int(ppid), state)
    return table


def alive(pid: int) -> bool:
    entry = process_table().get(pid)
    return entry is not None and entry[1] != "Z"


def start_parallel_walk(tmp_path) -> tuple[subprocess.Popen, list[int]]:
    """A long two-worker walk, once both workers render; returns it and the workers."""
    proc = subprocess.Popen([sys.executable, "-m", "skinrender", "walk", "--model", "capsule",
                             "--frames", "100000", "--size", "32x24", "--backend", "osmesa",
                             "--jobs", "2", "-q", str(tmp_path / "walk.gif")],
                            cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        assert proc.poll() is None, proc.stderr.read()
        staged = [p for p in tmp_path.iterdir() if p.name.startswith(".skinrender-")]
        if staged and staged[0].stat().st_size > 2000:       # frames from both workers
            workers = [pid for pid, (ppid, _) in process_table().items()
                       if ppid == proc.pid and "multiprocessing.spawn" in
                       Path(f"/proc/{pid}/cmdline").read_bytes().decode(errors="replace")]
            assert len(workers) == 2, workers
            return proc, workers
        time.sleep(0.05)
    proc.kill()
    pytest.fail("the walk did not start writing")


def wait_gone(pids: list[int], seconds: float) -> list[int]:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline and any(alive(p) for p in pids):
        time.sleep(0.05)
    return [p for p in pids if alive(p)]


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc")
def test_workers_die_with_a_killed_parent(tmp_path):
    proc, workers = start_parallel_walk(tmp_path)
    try:
        proc.kill()                          # SIGKILL: no cleanup of its own
        proc.wait(timeout=10)
        left = wait_gone(workers, 5.0)
        assert not left, f"workers {left} outlived their parent"
    finally:
        for pid in workers:                  # these are this test's grandchildren
            if alive(pid):
                os.kill(pid, signal.SIGKILL)
        proc.stderr.close()


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc")
def test_sigterm_ends_a_worker_and_the_walk(tmp_path):
    proc, workers = start_parallel_walk(tmp_path)
    try:
        os.kill(workers[1], signal.SIGTERM)
        assert not wait_gone(workers[1:], 5.0), "the worker ignored SIGTERM"
        _, stderr = proc.communicate(timeout=30)
        assert proc.returncode == 130, stderr
        assert stderr.strip() == "skinrender: interrupted, no output written"
        assert list(tmp_path.iterdir()) == []
        assert not wait_gone(workers, 5.0)
    finally:
        if proc.poll() is None:
            proc.kill()
        for pid in workers:
            if alive(pid):
                os.kill(pid, signal.SIGKILL)
