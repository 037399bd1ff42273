"""Memory stays flat in the number of frames, on both backends (README, Speed)."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from skinrender.rendering import egl_available, osmesa_available

from .conftest import ROOT

# The peak of a 4N-frame walk against an N-frame one. A leak of even 0.3 MB a frame shows
# as 18 MB here; allocator noise between two such runs is well under 1 MB.
FEW, MANY = 15, 75
SLACK_MB = 8.0


def peak_rss_mb(backend: str, frames: int, out) -> float:
    """Peak resident memory of one ``walk`` process, from its own rusage."""
    proc = subprocess.Popen([sys.executable, "-m", "skinrender", "walk", "--model", "capsule",
                             "--size", "16x12", "--backend", backend, "--frames", str(frames),
                             "-q", str(out)], cwd=ROOT, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    proc.returncode = os.waitstatus_to_exitcode(status)
    assert proc.returncode == 0, proc.stderr.read()
    proc.stderr.close()
    return usage.ru_maxrss / 1024


@pytest.mark.parametrize("backend", ["osmesa", "egl"])
def test_walk_memory_is_flat_in_frames(tmp_path, backend):
    if not (osmesa_available() if backend == "osmesa" else egl_available()):
        pytest.skip(f"no {backend} here")
    few = peak_rss_mb(backend, FEW, tmp_path / "few.gif")
    many = peak_rss_mb(backend, MANY, tmp_path / "many.gif")
    assert many - few < SLACK_MB, \
        f"{backend}: peak RSS {few:.0f} MB at {FEW} frames, {many:.0f} MB at {MANY}"
