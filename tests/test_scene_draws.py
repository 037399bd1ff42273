"""One draw per material: a scene's characters that share a model (or any parts of one
opaque material) are drawn as one primitive in every pass, and every output is the same
as when each part is drawn alone."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import skinrender
import skinrender.rendering.renderer as renderer_module

SIZE = (96, 72)
ARRAYS = ("image", "depth", "mask", "instances", "flow_forward", "flow_backward",
          "normals", "parts")


def scene_of(*models: str) -> skinrender.Scene:
    return skinrender.Scene([{"model": name, "position": [1.2 * k - 2.0, -0.4 * (k % 2)],
                              "heading": 25 * k} for k, name in enumerate(models)])


def frames_of(scene, **options) -> list:
    with skinrender.render(scene, size=SIZE, frames=3, backend="osmesa", **options) as run:
        return list(run)


def one_by_one(monkeypatch) -> None:
    """Every part drawn alone, as before parts were grouped."""
    monkeypatch.setattr(renderer_module, "draw_groups",
                        lambda parts: [[i] for i in range(len(parts))])


def draw_calls(monkeypatch, scene, **options) -> int:
    """Draw calls of a render of the scene (pyrender's colour and shadow passes, and
    skinrender's own passes), all frames together."""
    import OpenGL.GL
    import pyrender.renderer

    calls = [0]

    def counting(original):
        def counted(*args):
            calls[0] += 1
            return original(*args)
        return counted

    with monkeypatch.context() as m:
        m.setattr(pyrender.renderer, "glDrawElementsInstanced",
                  counting(pyrender.renderer.glDrawElementsInstanced))
        m.setattr(OpenGL.GL, "glDrawElements", counting(OpenGL.GL.glDrawElements))
        frames_of(scene, **options)
    return calls[0]


@pytest.mark.parametrize("options", [{}, {"depth": True, "instances": True, "flow": True,
                                          "normals": True, "amodal": True}])
def test_more_characters_of_one_model_add_no_draws(monkeypatch, options):
    """Four ogres and four fish draw as often as one of each: per pass, one draw per
    material (the amodal silhouettes, one character each, draw its span alone)."""
    amodal = options.get("amodal", False)
    few = draw_calls(monkeypatch, scene_of("ogre", "fish"), **options)
    many = draw_calls(monkeypatch, scene_of("ogre", "fish", "ogre", "fish", "ogre", "fish",
                                            "ogre", "fish"), **options)
    fish_draws = len({id(p.material) for p in skinrender.load("fish").parts})
    ogre_draws = len({id(p.material) for p in skinrender.load("ogre").parts})
    # The amodal pass draws each character's parts alone: one draw per part per added
    # character; nothing else grows.
    extra = 3 * 3 * (ogre_draws + fish_draws) if amodal else 0     # 3 frames, 3 more pairs
    assert many - few <= extra, (few, many)
    assert few > 0


@pytest.mark.parametrize("options", [
    {"depth": True, "mask": True, "instances": True, "amodal": True, "annotations": True},
    {"flow": True, "normals": True, "parts": True, "instances": True}])
def test_drawn_as_one_or_part_by_part_every_output_is_the_same(monkeypatch, options):
    scene = scene_of("fish", "ogre", "fish", "capsule", "ogre")
    grouped = frames_of(scene, **options)
    with monkeypatch.context() as m:
        one_by_one(m)
        alone = frames_of(scene, **options)
    assert len(grouped) == len(alone) == 3
    for a, b in zip(grouped, alone):
        for name in ARRAYS:
            x, y = getattr(a, name, None), getattr(b, name, None)
            assert (x is None) == (y is None), name
            if x is not None:
                np.testing.assert_array_equal(x, y, err_msg=name)
        for ca, cb in zip(a.characters or (), b.characters or ()):
            assert dataclasses.asdict(ca).keys() == dataclasses.asdict(cb).keys()
            np.testing.assert_array_equal(ca.joints_visible, cb.joints_visible)
            assert ca.pixels == cb.pixels
            np.testing.assert_array_equal(ca.amodal, cb.amodal)
    assert any(len(np.unique(f.instances)) == 6 for f in grouped)     # all five seen
