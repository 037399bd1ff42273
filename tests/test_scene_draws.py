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
                        lambda parts, *counts: [[i] for i in range(len(parts))])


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


def test_parts_alike_group_and_translucent_colours_stay_alone():
    from skinrender.model import GREY
    from skinrender.rendering.parts import DrawPart, draw_groups

    faces = np.array([[0, 1, 2]])
    opaque = np.ones((3, 4))
    see_through = opaque.copy()
    see_through[1, 3] = 0.5
    parts = [DrawPart(faces, GREY, colors=opaque), DrawPart(faces, GREY),
             DrawPart(faces, GREY, colors=see_through), DrawPart(faces, GREY, colors=opaque),
             DrawPart(faces, GREY)]
    # pyrender draws a primitive with translucent vertex colours among the transparent
    # ones, after every opaque one: grouped, its opaque partners would move with it.
    assert draw_groups(parts) == [[0, 3], [1, 4], [2]]


def test_a_group_holds_at_most_what_float32_indices_count(monkeypatch):
    """pyrender keeps indices as float32: a group is cut before 2^24 vertex rows."""
    import skinrender.rendering.parts as parts_module
    from skinrender.model import GREY
    from skinrender.rendering.parts import DrawPart, draw_groups

    assert parts_module.MAX_GROUP_ROWS == 1 << 24
    monkeypatch.setattr(parts_module, "MAX_GROUP_ROWS", 10)
    part = DrawPart(np.array([[0, 1, 2], [1, 2, 3]]), GREY)
    assert draw_groups([part] * 5, [4] * 5) == [[0, 1], [2, 3], [4]]
    flat = DrawPart(np.array([[0, 1, 2]]), GREY, flat=True)         # 3 rows a face
    assert draw_groups([flat] * 4, [3] * 4) == [[0, 1, 2], [3]]


def test_groups_cut_short_draw_the_same(monkeypatch):
    import skinrender.rendering.parts as parts_module

    scene = scene_of("ogre", "ogre", "ogre")
    grouped = frames_of(scene, depth=True, instances=True)
    rows = len(skinrender.load("ogre").parts[0].vertices)
    with monkeypatch.context() as m:
        m.setattr(parts_module, "MAX_GROUP_ROWS", 2 * rows)        # two ogres a group
        cut = frames_of(scene, depth=True, instances=True)
    for a, b in zip(grouped, cut):
        for name in ("image", "depth", "instances"):
            np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
