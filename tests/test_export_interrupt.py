"""``skinrender export`` stopped by a real SIGINT over an earlier export: after every
trial, either the earlier files are untouched byte for byte and the exit is 130, or the
new files are complete (the same bytes as an export left alone) and the exit is 0. A stop
held while the export ran (it landed in a library's code) refuses the publishing."""

from __future__ import annotations

import random
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from click.testing import CliRunner

from skinrender.cli import main

from .conftest import ROOT
from .faulted import HELPER

OLD_MODEL, NEW_MODEL = "capsule", "fish"
TRIALS = 5                  # per output kind; the delays come from a seeded generator
LATEST = 0.6                # seconds: past the end of a fish export on this machine


def export_files(folder: Path, model: str, name: str) -> dict[str, bytes]:
    """Export ``model`` to ``folder/name`` in this process; the files written, by name."""
    folder.mkdir(parents=True, exist_ok=True)
    result = CliRunner().invoke(main, ["export", "--model", model, str(folder / name)])
    assert result.exit_code == 0, result.output
    return contents(folder)


def contents(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


@pytest.fixture(scope="module", params=["out.glb", "out.gltf"])
def exports(request, tmp_path_factory):
    """(name, the old model's files, the new model's files) exported in process."""
    name = request.param
    base = tmp_path_factory.mktemp(name.replace(".", "-"))
    old = export_files(base / "old", OLD_MODEL, name)
    new = export_files(base / "new", NEW_MODEL, name)
    assert old.keys() == new.keys() and old != new
    if name.endswith(".gltf"):
        assert sorted(old) == ["out.bin", "out.gltf"]
    return name, old, new


def start_export(folder: Path, name: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "skinrender", "export", "--model",
                             NEW_MODEL, str(folder / name)], cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def check_all_or_nothing(proc: subprocess.Popen, stderr: str, folder: Path, old, new,
                         when: str) -> None:
    assert "Traceback" not in stderr, f"{when}: {stderr}"
    found = contents(folder)
    if proc.returncode == 130:
        assert stderr.strip() == "skinrender: interrupted, no output written", when
        assert found == old, f"{when}: exit 130, but the earlier export was replaced"
    else:
        assert proc.returncode == 0, f"{when}: exit {proc.returncode}: {stderr}"
        assert found == new, f"{when}: exit 0, but the new export is not complete"


def test_a_sigint_at_random_moments_keeps_the_old_export_or_writes_the_new(exports,
                                                                        tmp_path):
    name, old, new = exports
    delays = random.Random(f"issue 16 {name}")
    outcomes = set()
    for trial in range(TRIALS):
        folder = tmp_path / str(trial)
        folder.mkdir()
        for file, data in old.items():
            (folder / file).write_bytes(data)
        delay = delays.uniform(0.05, LATEST)
        proc = start_export(folder, name)
        time.sleep(delay)
        proc.send_signal(signal.SIGINT)       # if it is still running
        _, stderr = proc.communicate(timeout=60)
        check_all_or_nothing(proc, stderr, folder, old, new, f"SIGINT at {delay:.3f} s")
        outcomes.add(proc.returncode)
        shutil.rmtree(folder)
    assert 130 in outcomes, "no trial stopped the export: the delays miss its run"


@pytest.mark.parametrize("moment", ["import:numpy", "import:skinrender.exporting.meshes"])
def test_a_stop_held_during_the_export_writes_nothing(exports, tmp_path, moment):
    """The signal lands inside an import (library code: it is only recorded, and
    honoured at the next safe point); the export must not put its files in place."""
    name, old, _ = exports
    for file, data in old.items():
        (tmp_path / file).write_bytes(data)
    proc = subprocess.run([sys.executable, str(HELPER), moment, "INT", "export", "--model",
                           NEW_MODEL, str(tmp_path / name)], cwd=ROOT, capture_output=True,
                          text=True, timeout=60)
    assert "fault_at: never came" not in proc.stderr
    assert proc.returncode == 130, proc.stderr
    assert proc.stderr.strip() == "skinrender: interrupted, no output written"
    assert contents(tmp_path) == old, "the earlier export was replaced"
