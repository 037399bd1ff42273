"""An interrupted walk (Ctrl-C or SIGTERM) leaves no file under the final name, no
temporary files, and says so in one short line."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def start_walk(out: Path, *options: str) -> subprocess.Popen:
    # A session of its own, so that a signal can go to the whole process group, as a
    # terminal's Ctrl-C does.
    return subprocess.Popen([sys.executable, "-m", "skinrender", "walk", "--frames", "100000",
                             "--size", "64x48", "--backend", "osmesa", *options, str(out)],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)


def wait_until_writing(proc: subprocess.Popen, folder: Path, timeout: float = 30.0) -> None:
    """Until a temporary file beside the target holds some frames."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        assert proc.poll() is None, proc.communicate()
        staged = [p for p in folder.rglob("*") if p.is_file()
                  and any(part.startswith(".") for part in p.relative_to(folder).parts)]
        if sum(p.stat().st_size for p in staged) > 2000:
            return
        time.sleep(0.05)
    proc.kill()
    pytest.fail("the walk did not start writing")


CASES = [(target, jobs, False) for target, jobs in
         [("walk.gif", "1"), ("frames", "1"), ("walk_%05d.png", "1"), ("walk.gif", "2")]]
# Ctrl-C in a terminal signals the workers too.
CASES += [("walk.gif", "1", True), ("walk.gif", "2", True)]


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
@pytest.mark.parametrize("target, jobs, group", CASES,
                         ids=[f"{t}-{j}{'-group' if g else ''}" for t, j, g in CASES])
def test_interrupted_walk_leaves_nothing(tmp_path, signum, target, jobs, group):
    out = tmp_path / target
    if target == "frames":
        out.mkdir()
    proc = start_walk(out, "--jobs", jobs)
    wait_until_writing(proc, tmp_path)
    if group:
        os.killpg(proc.pid, signum)
    else:
        proc.send_signal(signum)
    stdout, stderr = proc.communicate(timeout=30)
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr
    assert stderr.strip() == "skinrender: interrupted, no output written"
    left = sorted(p.relative_to(tmp_path).as_posix() for p in tmp_path.rglob("*"))
    assert left == (["frames"] if target == "frames" else []), left
