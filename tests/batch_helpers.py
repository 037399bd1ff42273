"""Shared by the batch tests: a dozen jobs of every command (and a broken model's) as a
manifest and as command lines, and what the single commands write for them."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

from skinrender.cli import main
from skinrender.loading import bundled_models

S = "48x36"
# (output, the manifest line's options, the same job as a command line); OUT is added.
JOBS = [
    ("walk.gif", {"command": "walk", "model": "capsule", "frames": 4, "size": S},
     ["walk", "--model", "capsule", "--frames", "4", "--size", S]),
    ("walk_dqs.gif", {"command": "walk", "model": "capsule", "frames": 3, "size": S,
                      "method": "dqs", "camera": "orbit", "skeleton": True, "cycles": 2},
     ["walk", "--model", "capsule", "--frames", "3", "--size", S, "--method", "dqs",
      "--camera", "orbit", "--skeleton", "--cycles", "2"]),
    ("frames/", {"command": "walk", "model": "capsule", "frames": 3, "size": S},
     ["walk", "--model", "capsule", "--frames", "3", "--size", S]),
    ("walk_%02d.png", {"command": "walk", "model": "capsule", "frames": 2, "size": S,
                       "weights": True},
     ["walk", "--model", "capsule", "--frames", "2", "--size", S, "--weights"]),
    ("walk.mp4", {"command": "walk", "model": "capsule", "frames": 4, "size": S, "fps": 24,
                  "crf": 30},
     ["walk", "--model", "capsule", "--frames", "4", "--size", S, "--fps", "24", "--crf", "30"]),
    ("fish.gif", {"command": "play", "model": "fish", "frames": 3, "size": S},
     ["play", "--model", "fish", "--frames", "3", "--size", S]),
    ("fish_idle.gif", {"command": "play", "model": "fish", "clip": "idle", "fps": 2,
                       "size": S, "weights": "tail1"},
     ["play", "--model", "fish", "--clip", "idle", "--fps", "2", "--size", S,
      "--weights", "tail1"]),
    ("pose2.png", {"command": "pose", "model": "capsule", "pose": 2, "size": S},
     ["pose", "--model", "capsule", "--pose", "2", "--size", S]),
    ("half_back.obj", {"command": "pose", "model": "capsule", "t": -0.5},
     ["pose", "--model", "capsule", "--t", "-0.5"]),
    ("fish_at.png", {"command": "pose", "model": "fish", "clip": 1, "at": 1.5, "size": S},
     ["pose", "--model", "fish", "--clip", "1", "--at", "1.5", "--size", S]),
    ("capsule.glb", {"command": "export", "model": "capsule", "frames": 6},
     ["export", "--model", "capsule", "--frames", "6"]),
    ("capsule.gltf", {"command": "export", "model": "capsule", "fps": 12},
     ["export", "--model", "capsule", "--fps", "12"]),
    ("compare.png", {"command": "compare", "model": "capsule", "size": "64x48"},
     ["compare", "--model", "capsule", "--size", "64x48"]),
    # Both tell the note that --frames applies to model folders: the batch tells it once.
    ("fish.glb", {"command": "export", "model": "fish", "frames": 6},
     ["export", "--model", "fish", "--frames", "6"]),
    ("fish2.glb", {"command": "export", "model": "fish", "frames": 6},
     ["export", "--model", "fish", "--frames", "6"]),
]
BROKEN = ("broken.gif", {"command": "walk", "model": "rigs/broken", "frames": 2, "size": S})


def write_manifest(folder: Path, extra=()) -> Path:
    """The dozen jobs (and a broken model's) as a manifest in ``folder``, outputs in out/."""
    (folder / "out" / "frames").mkdir(parents=True)
    broken = folder / "rigs" / "broken"
    shutil.copytree(bundled_models()["capsule"], broken)
    (broken / "weights.dmat").write_text("1 2\n0.5 0.5\n")
    lines = [dict(entry, out=f"out/{name}") for name, entry, _ in JOBS]
    lines.insert(6, dict(BROKEN[1], out=f"out/{BROKEN[0]}"))
    path = folder / "manifest.jsonl"
    path.write_text("".join(json.dumps(line) + "\n" for line in [*lines, *extra]))
    return path


def batch(*args):
    return CliRunner().invoke(main, ["batch", *map(str, args)])


def outputs(folder: Path) -> dict[str, Path]:
    """Every file under ``folder``, by its path relative to it."""
    return {str(p.relative_to(folder)): p for p in sorted(folder.rglob("*")) if p.is_file()}


def same_output(a: Path, b: Path) -> bool:
    """Images by their decoded frames, anything else byte for byte."""
    if a.suffix in (".gif", ".png"):
        with Image.open(a) as x, Image.open(b) as y:
            if getattr(x, "n_frames", 1) != getattr(y, "n_frames", 1):
                return False
            for k in range(getattr(x, "n_frames", 1)):
                x.seek(k)
                y.seek(k)
                if not np.array_equal(np.asarray(x.convert("RGB")),
                                      np.asarray(y.convert("RGB"))):
                    return False
            return True
    return a.read_bytes() == b.read_bytes()


@pytest.fixture(scope="session")
def batch_reference(tmp_path_factory) -> Path:
    """Each job run alone by its command, as someone would type it."""
    folder = tmp_path_factory.mktemp("single") / "out"
    (folder / "frames").mkdir(parents=True)
    for name, _, args in JOBS:
        result = CliRunner().invoke(main, [*args, str(folder / name)])
        assert result.exit_code == 0, (args, result.output)
    return folder
