"""The wheel carries the bundled models: an installed skinrender works outside a checkout."""

from __future__ import annotations

import os
import subprocess
import sys
import zipfile

import pytest

from .conftest import ROOT


@pytest.mark.slow
def test_wheel_installs_and_loads_bundled_models(tmp_path):
    wheels = tmp_path / "wheels"
    build = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w",
                            str(wheels), str(ROOT)], capture_output=True, text=True, timeout=300)
    if build.returncode != 0 and "hatchling" in build.stderr and "No matching" in build.stderr:
        pytest.skip("hatchling cannot be fetched here")
    assert build.returncode == 0, build.stderr
    wheel = next(wheels.glob("skinrender-*.whl"))
    names = zipfile.ZipFile(wheel).namelist()
    for model in ("capsule", "ogre"):
        for name in ("mesh.obj", "skeleton.bf", "weights.dmat", "pose.dmat", "joints.txt"):
            assert f"skinrender/assets/{model}/{name}" in names
    assert "skinrender/assets/ogre/colors.dmat" in names
    assert "skinrender/assets/fish.glb" in names
    target = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target",
                    str(target), str(wheel)], check=True, capture_output=True, timeout=120)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    env = dict(os.environ, PYTHONPATH=str(target))
    result = subprocess.run([sys.executable, "-c",
                             "import skinrender, skinrender.cli as c; print(skinrender.__file__); "
                             "c.main(['info'])"],
                            cwd=elsewhere, env=env, capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith(str(target))
    assert str(target / "skinrender" / "assets" / "ogre") in result.stdout
    fish = subprocess.run([sys.executable, "-c",
                           "import skinrender.cli as c; c.main(['info', '--model', 'fish'])"],
                          cwd=elsewhere, env=env, capture_output=True, text=True, timeout=60)
    assert fish.returncode == 0, fish.stderr
    assert str(target / "skinrender" / "assets" / "fish.glb") in fish.stdout
    assert "swim: 1.2 s" in fish.stdout and "idle: 3 s" in fish.stdout
