"""The committed bundled models equal a fresh build, byte for byte."""

from __future__ import annotations

import pytest

from skinrender.build import build_assets

from .conftest import ROOT

FILES = ["joints.txt", "mesh.obj", "pose.dmat", "skeleton.bf", "weights.dmat"]
MODEL_FILES = {"capsule": FILES, "ogre": sorted(FILES + ["colors.dmat"])}


@pytest.mark.parametrize("name", ["capsule", "ogre"])
def test_committed_model_equals_a_fresh_build(tmp_path, name):
    if name == "ogre":
        pytest.importorskip("skimage", reason="building the ogre needs the 'build' extra")
    written = build_assets(tmp_path, names=[name])
    assert written == [tmp_path / name]
    committed = ROOT / "assets" / name
    files = MODEL_FILES[name]
    assert sorted(p.name for p in committed.iterdir()) == files
    assert sorted(p.name for p in written[0].iterdir()) == files
    for file in files:
        fresh, kept = (written[0] / file).read_bytes(), (committed / file).read_bytes()
        assert fresh == kept, f"assets/{name}/{file} differs from a fresh build: " \
                              "run 'skinrender build-assets'"


def test_committed_fish_equals_a_fresh_build(tmp_path):
    written = build_assets(tmp_path, names=["fish"])
    assert written == [tmp_path / "fish.glb"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fish.glb"]
    fresh, kept = written[0].read_bytes(), (ROOT / "assets" / "fish.glb").read_bytes()
    assert fresh == kept, "assets/fish.glb differs from a fresh build: run " \
                          "'skinrender build-assets --only fish'"


def test_every_bundled_model_has_a_builder_and_a_committed_asset():
    from skinrender.build import ASSET_FILES, builders
    from skinrender.loading import bundled_models

    assert set(builders()) == set(ASSET_FILES)
    committed = {name: path.relative_to(ROOT / "assets").as_posix()
                 for name, path in bundled_models().items()}
    assert committed == ASSET_FILES


def test_only_the_ogre_needs_the_build_extra(tmp_path, monkeypatch):
    import importlib.util

    from skinrender.errors import SkinrenderError

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name in ("skimage", "scipy") else real(name, *a))
    assert build_assets(tmp_path, names=["fish", "capsule"]) == [tmp_path / "capsule",
                                                                 tmp_path / "fish.glb"]
    with pytest.raises(SkinrenderError, match="needs the 'build' extra"):
        build_assets(tmp_path / "more", names=["capsule", "ogre"])
    assert not (tmp_path / "more").exists()                 # nothing written
