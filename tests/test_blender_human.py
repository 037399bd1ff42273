"""Blender plays an exported person: `skinrender export --model human` with a motion,
imported by Blender's own glTF importer (`make blender`; skipped without it), is where
skinrender poses it at every compared frame (the deformed mesh's bounds within 2 mm)."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

import skinrender

from .conftest import CORPUS
from .test_blender_reference import BLENDER

HERE = Path(__file__).resolve().parent
pytestmark = pytest.mark.skipif(BLENDER is None, reason="no Blender: run 'make blender' (bpy in "
                                ".venv-blender) or set SKINRENDER_BLENDER_PYTHON")
FRAMES = (0, 13, 40, 97)


def test_blender_plays_an_exported_person_as_skinrender_poses_it(tmp_path):
    take = CORPUS / "bvh" / "cmu_131_01_max.bvh"
    if not take.exists():
        pytest.skip(f"{take} is not here")
    person = skinrender.load("human", body="random", seed=3)
    out = tmp_path / "walk.glb"
    skinrender.export(person, out, motion=take)
    proc = subprocess.run([BLENDER, str(HERE / "blender_gltf.py"), str(out),
                           *map(str, FRAMES)], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    report = json.loads(proc.stdout.strip().splitlines()[-1])
    assert report["bones"] == list(person.joint_names) and report["actions"] == ["cmu_131_01_max"]
    for frame, (low, high) in zip(FRAMES, report["bounds"]):
        vertices = skinrender.mesh(person, motion=take, at=frame / report["fps"]).vertices
        np.testing.assert_allclose(low, vertices.min(axis=0), atol=2e-3, err_msg=str(frame))
        np.testing.assert_allclose(high, vertices.max(axis=0), atol=2e-3, err_msg=str(frame))
