"""Running commands with a fault at an exact moment (through fault_at.py) over existing
outputs, for the interruption and out-of-memory tests."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from .conftest import ROOT

HELPER = Path(__file__).with_name("fault_at.py")
OLD = b"the previous output\n"
COMMANDS = {  # name: (arguments, output name or pattern or None)
    "pose": (["pose", "--model", "capsule", "--pose", "2", "--size", "64x48",
              "--backend", "osmesa"], "out.png"),
    "compare": (["compare", "--model", "capsule", "--size", "64x48", "--backend", "osmesa"],
                "out.png"),
    "walk": (["walk", "--model", "capsule", "--frames", "6", "--size", "32x24",
              "--backend", "osmesa", "-q"], "out.gif"),
    "walk-mp4": (["walk", "--model", "capsule", "--frames", "6", "--size", "32x24",
                  "--backend", "osmesa", "-q"], "out.mp4"),
    "walk-jobs2": (["walk", "--model", "capsule", "--frames", "6", "--size", "32x24",
                    "--backend", "osmesa", "-q", "--jobs", "2"], "out.gif"),
    "walk-frames": (["walk", "--model", "capsule", "--frames", "3", "--size", "32x24",
                     "--backend", "osmesa", "-q"], "walk_%d.png"),
    "info": (["info", "--model", "capsule"], None),
}


def run_faulted(folder: Path, command: str, moment: str, fault: str):
    """Run a command with a fault (see fault_at.py) at ``moment`` over an existing output
    (three frames for a pattern) in ``folder``; returns the finished process and the
    outputs' paths."""
    arguments, name = COMMANDS[command]
    outs = []
    if name is not None:
        outs = [folder / name] if "%" not in name else [folder / (name % k) for k in range(3)]
        for out in outs:
            out.write_bytes(OLD)
        arguments = [*arguments, str(folder / name)]
    proc = subprocess.run([sys.executable, str(HELPER), moment, fault, *arguments],
                          cwd=ROOT, capture_output=True, text=True, timeout=120,
                          start_new_session=True)
    assert "fault_at: never came" not in proc.stderr, f"{moment} never came"
    assert "Traceback" not in proc.stderr, proc.stderr
    return proc, outs


def names(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir())
