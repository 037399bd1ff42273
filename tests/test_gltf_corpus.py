"""The real glTF files in ../shared/corpus/gltf (skipped when absent): each loads fast and
plays every clip; the fox runs in its own colours."""

from __future__ import annotations

import time

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

from skinrender.cli import main
from skinrender.loading import load_model

from .conftest import CORPUS

FILES = ["Fox.glb", "CesiumMan.glb", "RiggedFigure.glb", "RiggedSimple/RiggedSimple.gltf",
         "SimpleSkin.gltf"]


def corpus_file(name: str):
    path = CORPUS / "gltf" / name
    if not path.exists():
        pytest.skip(f"{path} is not here")
    return path


@pytest.mark.parametrize("name", FILES)
def test_loads_well_under_a_second(name):
    path = corpus_file(name)
    start = time.perf_counter()
    model = load_model(path)
    assert time.perf_counter() - start < 0.5
    assert model.parts and model.clips and all(p.skin is not None for p in model.parts)


@pytest.mark.parametrize("name", FILES)
def test_every_clip_plays(tmp_path, name):
    path = corpus_file(name)
    model = load_model(path)
    for index, clip in enumerate(model.clips):
        out = tmp_path / f"clip{index}"
        out.mkdir()
        result = CliRunner().invoke(main, ["play", "--model", str(path), "--clip", str(index),
                                           "--frames", "4", "--size", "64x48", "--backend",
                                           "osmesa", "-q", str(out)])
        assert result.exit_code == 0, result.output
        frames = [np.asarray(Image.open(p)) for p in sorted(out.iterdir())]
        assert len(frames) == 4
        assert all((f.min(axis=2) < 245).mean() > 0.01 for f in frames)   # something drawn
        assert any(np.abs(f.astype(int) - frames[0]).max() > 40 for f in frames[1:]), \
            f"clip {index} ({clip.name}) does not move"


def test_the_fox_runs_textured(tmp_path):
    path = corpus_file("Fox.glb")
    out = tmp_path / "fox.gif"
    result = CliRunner().invoke(main, ["play", "--model", str(path), "--clip", "Run", "--size",
                                       "160x120", "--backend", "osmesa", "-q", str(out)])
    assert result.exit_code == 0, result.output
    with Image.open(out) as gif:
        assert gif.n_frames == round(load_model(path).clip("Run").duration * 30)
        gif.seek(0)
        first = np.asarray(gif.convert("RGB")).astype(int)
    fox = first.min(axis=2) < 245
    r, g, b = first[..., 0], first[..., 1], first[..., 2]
    orange = fox & (r > g + 40) & (g > b + 20)
    assert orange.sum() > 0.3 * fox.sum()         # the texture's orange fur, not grey
