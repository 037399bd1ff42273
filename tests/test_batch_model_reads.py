"""A batch reads model files only as the commands do, through the one bounded reader
(issue 16, item 6): a manifest line whose model is a FIFO, or a link to /dev/zero, fails
at once with the commands' one line ("not a regular file"), and the batch goes on; the
workers' model cache reads nothing itself."""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys

import pytest

from skinrender.batch.cache import ModelCache

from .conftest import ROOT

MEMORY_CAP = 8 << 30       # address space of the processes under test: a read of
                           # /dev/zero fails there instead of filling the machine
NOT_REGULAR = "not a regular file (a device, FIFO or socket)"


def capped() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_CAP, MEMORY_CAP))


@pytest.fixture
def strange_models(tmp_path):
    """fifo.glb (a FIFO nobody writes to) and zero.gltf (a link to /dev/zero)."""
    os.mkfifo(tmp_path / "fifo.glb")
    os.symlink("/dev/zero", tmp_path / "zero.gltf")
    return tmp_path / "fifo.glb", tmp_path / "zero.gltf"


def test_the_model_cache_refuses_a_fifo_and_a_device_at_once(strange_models):
    code = ("import sys\nfrom skinrender.batch.cache import ModelCache\n"
            "from skinrender.errors import FormatError\ncache = ModelCache()\n"
            "for name in sys.argv[1:]:\n"
            "    try:\n        cache.load(name)\n"
            "    except FormatError as e:\n        print(e)\n")
    proc = subprocess.run([sys.executable, "-c", code, *map(str, strange_models)],
                          cwd=ROOT, capture_output=True, text=True, timeout=30,
                          preexec_fn=capped)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.splitlines() == [f"{path}: {NOT_REGULAR}" for path in strange_models]


def test_the_model_cache_reads_only_through_the_loader(tmp_path, monkeypatch):
    """Its signature of a model is what the loader recorded and the files' stat: no
    open() of its own (which would wait on a FIFO)."""
    import builtins

    from skinrender.exporting import export_gltf
    from skinrender.loading import load_model

    export_gltf(load_model("capsule"), tmp_path / "cap.gltf")
    opened = []
    real_open = builtins.open
    monkeypatch.setattr(builtins, "open", lambda *a, **k: opened.append(a[0]) or
                        real_open(*a, **k))
    cache = ModelCache()
    first = cache.load(str(tmp_path / "cap.gltf"))
    assert cache.load(str(tmp_path / "cap.gltf")) is first and cache.loads == 1
    assert not [p for p in opened if str(tmp_path) in str(p)], opened
    assert [os.path.basename(r.path) for r in first.inputs] == ["cap.gltf", "cap.bin"]


def test_a_batch_with_a_fifo_and_a_dev_zero_model_fails_those_lines_and_finishes(
        tmp_path, strange_models):
    fifo, zero = strange_models
    lines = [{"command": "pose", "model": fifo.name, "size": "32x24", "out": "a.png"},
             {"command": "pose", "model": zero.name, "size": "32x24", "out": "b.png"},
             {"command": "pose", "model": "capsule", "size": "32x24", "out": "c.png"}]
    manifest = tmp_path / "jobs.jsonl"
    manifest.write_text("".join(json.dumps(line) + "\n" for line in lines))
    try:
        proc = subprocess.run([sys.executable, "-m", "skinrender", "batch", "--workers", "1",
                               str(manifest)], cwd=ROOT, capture_output=True, text=True,
                              timeout=60, preexec_fn=capped)
    except subprocess.TimeoutExpired:
        pytest.fail("the batch hangs on a FIFO named as a model")
    assert proc.returncode == 1, proc.stderr
    assert proc.stderr.splitlines() == [
        f"skinrender: error: {manifest}:1: {fifo}: {NOT_REGULAR}",
        f"skinrender: error: {manifest}:2: {zero}: {NOT_REGULAR}",
        proc.stderr.splitlines()[-1]]
    assert proc.stderr.splitlines()[-1].startswith("skinrender: batch: 1 done, 2 failed")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.png", "fifo.glb", "jobs.jsonl",
                                                          "zero.gltf"]
