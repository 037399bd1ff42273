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


@pytest.mark.slow
def test_a_manifest_through_a_ray_cluster_writes_what_the_commands_write(tmp_path,
                                                                         batch_reference):
    problem = namespace_problem()
    if problem:
        pytest.skip(problem)
    path = write_manifest(tmp_path)
    temp = tempfile.mkdtemp(prefix="sr-ray-", dir="/tmp")    # Ray's socket paths are short
    try:
        proc = subprocess.run(["unshare", "-n", sys.executable,
                               str(ROOT / "tests" / "ray_cluster.py"), temp, str(tmp_path),
                               str(path), "--report", "report.json", "--workers", "2",
                               "--gpus-per-worker", "0.5"],
                              cwd=ROOT, capture_output=True, text=True, timeout=300)
    finally:
        shutil.rmtree(temp, ignore_errors=True)
    assert proc.returncode == 1, proc.stderr                   # the broken model
    assert "skinrender: batch: 13 done, 1 failed (" in proc.stderr, proc.stderr
    made, expected = outputs(tmp_path / "out"), outputs(batch_reference)
    assert sorted(made) == sorted(expected)
    assert [name for name in made if not same_output(made[name], expected[name])] == []
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["counts"] == {"done": 13, "failed": 1, "skipped": 0, "interrupted": 0,
                                "not run": 0}
    broken = [row for row in report["jobs"] if row["status"] == "failed"]
    assert [row["line"] for row in broken] == [7]
    assert broken[0]["error"].startswith(str(tmp_path / "rigs" / "broken" / "weights.dmat"))
    assert all(row["attempts"] == 1 for row in report["jobs"])
