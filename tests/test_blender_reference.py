"""Blender's BVH importer as the reference: every joint where Blender puts it.

Blender (the ``bpy`` module) needs numpy < 2 and is 840 MB installed, so it is not a test
dependency: ``make blender`` puts it in ``.venv-blender`` (or set SKINRENDER_BLENDER_PYTHON
to a Python that imports bpy), and these tests skip, saying so, without it. Blender runs
in a subprocess (tests/blender_bvh.py), once for all the files of a test module.

What is compared: each joint's world position at several rows of each file (the first, the
second, the middle, the last; the importer keys row k at frame 1 + k, where it holds
exactly that row), within 1e-5 of the skeleton's size (Blender keeps float32). Between
rows Blender interpolates Euler angles component by component and skinrender slerps
quaternions, as the issue asks, so only the rows themselves are compared. Files: the
corpus takes, small ones written here (every rotation order, a joint with one position
channel, several roots), and BVH files that skinrender exported from BVH, glTF and folder
models.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from skinrender.exporting.bvh import export_bvh, file_order, joint_world
from skinrender.formats.bvh import read_bvh
from skinrender.loading import load_model

from .bvh_helpers import replace, skinrender_positions
from .conftest import CORPUS, ROOT

TOLERANCE = 1e-5          # of the skeleton's size
HERE = Path(__file__).resolve().parent


def blender_python() -> str | None:
    """A Python that imports bpy: $SKINRENDER_BLENDER_PYTHON, or .venv-blender's."""
    for candidate in (os.environ.get("SKINRENDER_BLENDER_PYTHON"),
                      str(ROOT / ".venv-blender" / "bin" / "python")):
        if candidate and Path(candidate).exists():
            probe = subprocess.run([candidate, "-c", "import bpy"], capture_output=True)
            if probe.returncode == 0:
                return candidate
    return None


BLENDER = blender_python()
pytestmark = pytest.mark.skipif(BLENDER is None, reason="no Blender: run 'make blender' (bpy in "
                                ".venv-blender) or set SKINRENDER_BLENDER_PYTHON")


def blender_heads(tmp_path: Path, files: list[tuple[Path, list[int]]]) -> list[dict]:
    request = tmp_path / "request.json"
    request.write_text(json.dumps([{"file": str(f), "frames": rows} for f, rows in files]))
    proc = subprocess.run([BLENDER, str(HERE / "blender_bvh.py"), str(request)],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    line = next(x for x in proc.stdout.splitlines() if x.startswith("BLENDER-JSON "))
    return json.loads(line[len("BLENDER-JSON "):])


def rows_of(count: int) -> list[int]:
    return sorted({0, min(1, count - 1), count // 2, count - 1})


def written(tmp_path: Path) -> list[Path]:
    """Small files of our own: every rotation order on the root (whose rotation moves the
    other joints), a joint with one position channel (the rest of its OFFSET is then 0,
    in Blender as in skinrender), and a second root."""
    files = []
    for order in ("XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"):
        channels = " ".join(f"{axis}rotation" for axis in order)
        path = tmp_path / f"order_{order}.bvh"
        path.write_text(replace(5, f"CHANNELS 6 Xposition Yposition Zposition {channels}"))
        files.append(path)
    partial = replace(18, "CHANNELS 4 Yposition Xrotation Yrotation Zrotation").replace(
        " 5 0 0\n", " -1 5 0 0\n").replace(" 0 45 0\n", " -1.5 0 45 0\n").replace(
        " 60 -30 10\n", " -0.5 60 -30 10\n")
    (tmp_path / "partial.bvh").write_text(partial)
    files.append(tmp_path / "partial.bvh")
    two = replace(24, "}\nROOT Other\n{\n  OFFSET 5 0 0\n  CHANNELS 3 Zrotation Yrotation "
                  "Xrotation\n  JOINT Leaf\n  {\n    OFFSET 0 1 0\n    CHANNELS 0\n    End Site"
                  "\n    {\n      OFFSET 1 0 0\n    }\n  }\n}")
    lines = two.split("\n")
    first_row = lines.index("Frame Time: 0.5") + 1
    for i, extra in zip(range(first_row, first_row + 3), ("10 20 30", "0 90 0", "45 45 45")):
        lines[i] += " " + extra
    (tmp_path / "two_roots.bvh").write_text("\n".join(lines))
    files.append(tmp_path / "two_roots.bvh")
    return files


def compare(ours: np.ndarray, names: tuple[str, ...], theirs: dict) -> float:
    """The largest distance between skinrender's (F, J, 3) joints and Blender's heads, as a
    share of the skeleton's size; Blender's bones matched by name."""
    assert len(theirs["names"]) == len(names)
    index = [theirs["names"].index(n) for n in names]
    blender = np.array(theirs["heads"])[:, index]
    size = float(np.ptp(ours.reshape(-1, 3), axis=0).max())
    return float(np.abs(ours - blender).max() / size)


@pytest.fixture(scope="module")
def imported(tmp_path_factory):
    """Blender's reading of the corpus files and of ours, and skinrender's, at their rows."""
    tmp = tmp_path_factory.mktemp("blender")
    corpus = sorted((CORPUS / "bvh").glob("*.bvh")) if (CORPUS / "bvh").is_dir() else []
    files = corpus + written(tmp)
    requests = [(f, rows_of(read_bvh(f).frame_count)) for f in files]
    return [(f, rows, answer) for (f, rows), answer in zip(requests, blender_heads(tmp, requests))]


def test_blender_places_every_joint_where_skinrender_does(imported):
    errors = {}
    for path, rows, answer in imported:
        model = load_model(path)
        bvh = read_bvh(path)
        ours = skinrender_positions(model, np.array(rows) * bvh.frame_time)
        errors[path.name] = compare(ours, model.skeleton.names, answer)
    print("largest joint distance / skeleton size, per file:", errors)
    assert len(errors) >= 9
    assert max(errors.values()) < TOLERANCE, errors


EXPORTED = [("bvh", CORPUS / "bvh" / "cmu_131_01_max.bvh"), ("gltf", CORPUS / "gltf" / "Fox.glb"),
            ("gltf", CORPUS / "gltf" / "CesiumMan.glb"), ("folder", "ogre"), ("gltf", "fish"),
            ("motion-only gltf", CORPUS / "gltf-motion" / "Med_MovementBasic.glb")]


def test_an_exported_bvh_reads_back_in_blender_to_1e5_of_the_model(tmp_path):
    sources = [(kind, source) for kind, source in EXPORTED
               if not isinstance(source, Path) or source.exists()]
    requests, expected = [], []
    for i, (kind, source) in enumerate(sources):
        model = load_model(source)
        out = tmp_path / f"export_{i}.bvh"
        export_bvh(model, out)
        bvh = read_bvh(out)
        rows = rows_of(bvh.frame_count)
        joints, _ = file_order(model)
        clip = model.clips[0] if model.clips else None
        world = joint_world(model, clip, np.array(rows) * bvh.frame_time)[:, joints][..., :3, 3]
        requests.append((out, rows))
        expected.append((source, world, bvh.names))
    errors = {}
    for (source, world, names), answer in zip(expected, blender_heads(tmp_path, requests)):
        errors[str(source)] = compare(world, names, answer)
    print("exported, largest joint distance / model size:", errors)
    assert len(errors) >= 3
    assert max(errors.values()) < TOLERANCE, errors


if __name__ == "__main__":            # pragma: no cover  (python -m tests.test_blender_reference)
    sys.exit(pytest.main([__file__, "-q", "-s"]))
