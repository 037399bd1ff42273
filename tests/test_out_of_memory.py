"""Running out of memory anywhere in a command: one line that says so and hints at a
smaller --size, exit 1, no output written and an existing one untouched."""

from __future__ import annotations

import resource
import subprocess
import sys

import pytest

from skinrender.rendering import egl_available

from .conftest import ROOT
from .faulted import OLD, names, run_faulted

HINT = "free some memory, or try a smaller --size or fewer --jobs"
FAULTS = [  # (command, moment, fault): a MemoryError (or OpenGL's) at that moment
    ("pose", "before:skinrender.rendering.renderer:Renderer._draw", "GLOutOfMemory"),
    ("pose", "before:PIL.Image:Image.save", "MemoryError"),            # encoding the PNG
    ("compare", "before:skinrender.compare:assemble_sheet", "MemoryError"),
    ("walk", "before:skinrender.output.gif:GifFrameEncoder.encode", "MemoryError"),  # a thread
    ("walk-frames", "before:skinrender.output.png:png_pieces", "MemoryError"),   # a frame
    ("info", "before:skinrender.loading:load_model", "MemoryError"),
]


@pytest.mark.parametrize("command, moment, fault", FAULTS,
                         ids=[f"{c}-{m.split(':')[-1]}" for c, m, _ in FAULTS])
def test_out_of_memory_is_one_line_and_writes_nothing(tmp_path, command, moment, fault):
    proc, outs = run_faulted(tmp_path, command, moment, fault)
    assert proc.returncode == 1, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("skinrender: error: out of memory"), lines
    assert lines[0].endswith(HINT)
    if fault == "GLOutOfMemory":
        assert "OpenGL (osmesa) could not allocate the 64x48 frame" in lines[0]
    assert names(tmp_path) == sorted(p.name for p in outs), "something was left behind"
    assert all(p.read_bytes() == OLD for p in outs), "an output was replaced"


@pytest.mark.slow
@pytest.mark.parametrize("jobs", ["1", "2"])
def test_a_huge_frame_under_an_address_space_limit(tmp_path, jobs):
    """The report's case: 8192x8192 under ``ulimit -v 3000000``. llvmpipe's multisampled
    EGL framebuffer does not fit; a GPU's might, and then the output is whole."""
    if not egl_available():
        pytest.skip("no EGL here")
    limit = 3_000_000 * 1024

    def limited():
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

    out = tmp_path / "big.gif"
    out.write_bytes(OLD)
    proc = subprocess.run([sys.executable, "-m", "skinrender", "walk", "--model", "capsule",
                           "--frames", "2", "--size", "8192x8192", "--backend", "egl",
                           "--jobs", jobs, "-q", str(out)], cwd=ROOT, capture_output=True,
                          text=True, timeout=300, preexec_fn=limited)
    if proc.returncode == 0:
        from PIL import Image

        with Image.open(out) as image:
            assert image.size == (8192, 8192) and image.n_frames == 2
        return
    assert proc.returncode == 1, proc.stderr
    assert proc.stderr.startswith("skinrender: error: out of memory"), proc.stderr
    assert proc.stderr.strip().endswith(HINT) and proc.stderr.count("\n") == 1
    assert names(tmp_path) == ["big.gif"] and out.read_bytes() == OLD
