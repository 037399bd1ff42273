"""A dataset written to a full disk (issue 16, item 8), on a real 3 MB tmpfs: whichever
write runs out of space (a frame, its depth or mask, the annotations file, its close),
the command ends with one line ``PATH: cannot write: No space left on device`` and exit
1, and leaves nothing behind (no temporary file, no staging folder); or, given room, it
writes the whole dataset. The same in a batch job, after the batch ends.

Mounting needs root (and a system that allows it): the tests skip, saying so, where
``mount -t tmpfs`` is refused; the mount goes in a finally.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys

import pytest
from click.testing import CliRunner

from skinrender.cli import main

from .conftest import ROOT

PAGE = 4096          # tmpfs counts whole pages
FRAMES = ["--model", "capsule", "--frames", "2", "--size", "32x24", "--backend", "osmesa",
          "-q", "--depth", "--mask"]
FILLER = "filler"
MOST_PAGES = 24      # the dataset takes 7 pages with Mesa 22-24's capsule


@pytest.fixture(scope="module")
def tmpfs(tmp_path_factory):
    """A fresh 3 MB tmpfs, unmounted after the module's tests."""
    mount = tmp_path_factory.mktemp("tmpfs")
    try:
        done = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=3m,mode=0755", "tmpfs",
                               str(mount)], capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.TimeoutExpired) as e:
        pytest.skip(f"cannot run mount ({e})")
    if done.returncode != 0:
        pytest.skip(f"mount -t tmpfs is not allowed here: {done.stderr.strip()}")
    try:
        yield mount
    finally:
        # Lazy: a file still held open in it (a failing test) must not keep it mounted.
        subprocess.run(["umount", "-l", str(mount)], capture_output=True, timeout=30)


def leave_free(mount, free: int) -> None:
    """Empty the mount, then fill it but for ``free`` bytes."""
    for entry in os.scandir(mount):
        if entry.is_dir(follow_symlinks=False):
            shutil.rmtree(entry.path)
        else:
            os.unlink(entry.path)
    stat = os.statvfs(mount)
    with open(mount / FILLER, "wb") as f:
        f.write(b"\0" * (stat.f_bavail * stat.f_frsize - free))


def test_a_dataset_on_a_full_disk_says_one_line_and_leaves_nothing(tmp_path, tmpfs):
    """Free space page by page, from none to enough: every run fails cleanly or writes
    it all; the sweep meets the annotations file's close and the frames' writes."""
    failed_at, outcomes = set(), []
    for pages in range(0, MOST_PAGES):
        leave_free(tmpfs, pages * PAGE)
        result = CliRunner().invoke(main, ["walk", *FRAMES, "--annotations",
                                           str(tmpfs / "ann.json"), str(tmpfs / "ds") + "/"])
        left = sorted(os.listdir(tmpfs))
        where = f"{pages} pages free"
        assert result.exception is None or isinstance(result.exception, SystemExit), \
            f"{where}: {result.exception!r}"
        if result.exit_code == 0:
            assert left == ["ann.json", "ds", FILLER], where
            names = sorted(os.listdir(tmpfs / "ds"))
            assert names == sorted(f"frame_{k:04d}{end}" for k in range(2)
                                   for end in (".png", "_depth.npy", "_mask.png")), where
            assert len(json.loads((tmpfs / "ann.json").read_text())["frames"]) == 2
            outcomes.append("written")
            break                        # more room changes nothing
        assert result.exit_code == 1, f"{where}: {result.output}"
        line = result.stderr.strip()
        assert len(line.splitlines()) == 1, f"{where}: {result.stderr}"
        assert line.startswith(f"skinrender: error: {tmpfs}/"), line
        assert line.endswith(": cannot write: No space left on device"), line
        assert left == [FILLER], f"{where}: left behind {left}"
        failed_at.add(os.path.basename(line.split(": ")[2]))
        outcomes.append("failed")
    assert outcomes[0] == "failed" and outcomes[-1] == "written", outcomes
    assert "ann.json" in failed_at, failed_at           # its close (all frames staged)
    assert {"frame_0000.png", "frame_0000_depth.npy", "frame_0001.png"} <= failed_at, failed_at


@pytest.mark.slow      # a batch: its worker process starts and loads OpenGL (3 s)
def test_a_batch_job_on_a_full_disk_fails_in_one_line_and_leaves_nothing(tmp_path, tmpfs):
    """Three datasets, room for about one and a half: each job that runs out of space
    fails with the one line, and once the batch is over only what it wrote is there."""
    leave_free(tmpfs, 12 * PAGE)
    lines = [{"command": "walk", "model": "capsule", "frames": 2, "size": "32x24",
              "depth": True, "mask": True, "annotations": str(tmpfs / f"ann{k}.json"),
              "out": str(tmpfs / f"ds{k}") + "/"} for k in range(3)]
    manifest = tmp_path / "jobs.jsonl"
    manifest.write_text("".join(json.dumps(line) + "\n" for line in lines))
    proc = subprocess.run([sys.executable, "-m", "skinrender", "batch", "--workers", "1",
                           "--report", str(tmp_path / "report.json"), str(manifest)],
                          cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert "Traceback" not in proc.stderr, proc.stderr
    report = json.loads((tmp_path / "report.json").read_text())
    statuses = [job["status"] for job in report["jobs"]]
    assert statuses[0] == "done" and "failed" in statuses, proc.stderr
    written = [FILLER]
    for k, job in enumerate(report["jobs"]):
        if job["status"] == "done":
            written += [f"ann{k}.json", f"ds{k}"]
        else:
            assert job["error"].startswith(f"{tmpfs}/"), job["error"]
            assert job["error"].endswith(": cannot write: No space left on device")
            assert f"{manifest}:{k + 1}: {job['error']}" in proc.stderr
    assert sorted(os.listdir(tmpfs)) == sorted(written), "left behind after the batch"


def files_open_in(folder) -> list[str]:
    """What this process holds open inside ``folder`` (deleted files included)."""
    held = []
    for fd in os.listdir("/proc/self/fd"):
        try:
            target = os.readlink(f"/proc/self/fd/{fd}")
        except OSError:
            continue
        if target.startswith(f"{folder}/"):
            held.append(target)
    return held


@pytest.mark.parametrize("suffix", [".mp4", ".webm"])
def test_a_video_on_a_full_disk_lets_go_of_its_file(tmpfs, suffix):
    """A video that runs out of space, before its header, among its frames or at its
    trailer, says the one line, leaves nothing and holds no file open (a batch worker
    lives on: a deleted file held open keeps its space taken)."""
    failed = 0
    for pages in range(0, 12):              # the video takes about 3 pages
        leave_free(tmpfs, pages * PAGE)
        out = tmpfs / f"walk{suffix}"
        result = CliRunner().invoke(main, ["walk", "--model", "capsule", "--frames", "30",
                                           "--size", "320x240", "--backend", "osmesa", "-q",
                                           str(out)])
        where = f"{pages} pages free"
        assert files_open_in(tmpfs) == [], where
        if result.exit_code == 0:
            assert sorted(os.listdir(tmpfs)) == sorted([out.name, FILLER]), where
            break
        failed += 1
        assert result.exit_code == 1, f"{where}: {result.output}"
        assert result.stderr.strip() == \
            f"skinrender: error: {out}: cannot write: No space left on device", where
        assert os.listdir(tmpfs) == [FILLER], where
    assert failed >= 2 and result.exit_code == 0, (failed, result.output)
