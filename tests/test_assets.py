"""The committed bundled models equal a fresh build, byte for byte."""

from __future__ import annotations

import pytest

from skinrender.build import build_assets

from .conftest import ROOT

FILES = ["joints.txt", "mesh.obj", "pose.dmat", "skeleton.bf", "weights.dmat"]


@pytest.mark.parametrize("name", ["capsule", "ogre"])
def test_committed_model_equals_a_fresh_build(tmp_path, name):
    if name == "ogre":
        pytest.importorskip("skimage", reason="building the ogre needs the 'build' extra")
    written = build_assets(tmp_path, names=[name])
    assert written == [tmp_path / name]
    committed = ROOT / "assets" / name
    assert sorted(p.name for p in committed.iterdir()) == FILES
    assert sorted(p.name for p in written[0].iterdir()) == FILES
    for file in FILES:
        fresh, kept = (written[0] / file).read_bytes(), (committed / file).read_bytes()
        assert fresh == kept, f"assets/{name}/{file} differs from a fresh build: " \
                              "run 'skinrender build-assets'"
