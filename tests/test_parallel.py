"""--jobs N renders the same frames as one process, in order."""

from __future__ import annotations

import queue

import pytest
from click.testing import CliRunner

from skinrender.cli import main
from skinrender.errors import SkinrenderError
from skinrender.parallel import _receive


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
