"""Scenes: several characters drawn together through the one frame loop. Where two
overlap, the instance and the depth at each pixel are the nearer one's (checked against
each drawn alone through the same camera); a joint behind the other character is not
visible; a scene of one is today's render to the byte."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from skinrender.animation import Timeline
from skinrender.scene.frames import Extras, Shot, render_frames
from skinrender.loading import load_model
from skinrender.looks import View
from skinrender.scene.build import default_clip
from skinrender.scene.cast import Cast, Character, placement_matrix

SIZE = (64, 48)
TRUTH = Extras(depth=True, mask=True, annotations=True, instances=True, amodal=True)


@pytest.fixture(scope="module")
def ogre():
    return load_model("ogre")


def pair(ogre, second=(-0.3, -1.5)):
    """Two ogres, the second behind the first and to its side, so they overlap."""
    clip = default_clip(ogre)
    return [Character(ogre, clip, position=(0.0, 0.0)),
            Character(ogre, clip, start=0.3, position=second, heading=40.0)]


def shot_of(characters, camera=None, frames: int = 2, set=None):
    first = characters[0]
    timeline = Timeline.walk(first.clip, frames)
    return Shot(first.model, first.clip, timeline, View(SIZE, "osmesa"), camera,
                characters=tuple(characters), set=set)


def test_a_placement_turns_about_y_then_moves_on_the_floor():
    matrix = placement_matrix((2.0, -1.0), 90.0, 2.0)
    point = matrix @ np.array([0.0, 1.0, 1.0, 1.0])       # +z turns to +x
    assert np.allclose(point[:3], [2.0 + 2.0, 2.0, -1.0])
    assert Character(None, None).placement is None


def test_overlapping_characters_are_each_nearest_where_they_show(ogre):
    characters = pair(ogre)
    shot = shot_of(characters)
    camera = shot.framed_cameras(shot.cast())[0]
    together = list(render_frames(dataclasses.replace(shot, camera=camera), extras=TRUTH))
    alone = [list(render_frames(shot_of([c], camera), extras=TRUTH)) for c in characters]
    overlap_seen = hidden_seen = False
    for k, frame in enumerate(together):
        depths = np.stack([runs[k].depth for runs in alone])          # (2, H, W)
        covered = depths > 0
        nearest = np.where(covered, depths, np.inf).argmin(axis=0) + 1
        expected = np.where(covered.any(axis=0), nearest, 0)
        # Where the two are within a hair of each other, either may win the depth test.
        tie = covered.all(axis=0) & (np.abs(depths[0] - depths[1]) < 1e-3 * depths.max())
        assert (frame.instances[~tie] == expected[~tie]).all()
        scene_depth = np.where(covered.any(axis=0), np.where(covered, depths, np.inf).min(axis=0), 0)
        assert np.allclose(frame.depth, scene_depth, rtol=1e-4, atol=1e-5)
        assert (frame.mask == (frame.instances > 0)).all()
        overlap_seen |= bool((covered.all(axis=0) & ~tie).any())
        # A joint of the back character behind the front one is not visible; one that
        # nothing covers is as visible as when it is alone.
        for me, other in ((1, 0), (0, 1)):
            mine = frame.characters[me]
            points = frame.camera.to_camera(mine.joints_world)
            pixels = np.floor(frame.camera.project(mine.joints_world)).astype(int)
            for j, ((u, v), z) in enumerate(zip(pixels, points[:, 2])):
                if not (0 <= u < SIZE[0] and 0 <= v < SIZE[1]):
                    continue
                front = depths[other][v, u]
                if 0 < front < 0.97 * z:
                    assert not mine.joints_visible[j]
                    hidden_seen = True
                elif front == 0 or front > z:
                    assert mine.joints_visible[j] == alone[me][k].joints_visible[j]
    assert overlap_seen and hidden_seen


def test_amodal_silhouettes_hold_what_shows_and_give_the_visible_fraction(ogre):
    frames = list(render_frames(shot_of(pair(ogre)), extras=TRUTH))
    fractions = []
    for frame in frames:
        for c in frame.characters:
            shows = frame.instances == c.index + 1
            assert not (shows & ~c.amodal).any()
            assert c.pixels == int(shows.sum())
            assert c.visible_fraction == pytest.approx(shows.sum() / c.amodal.sum())
        fractions.append([c.visible_fraction for c in frame.characters])
    fractions = np.array(fractions)
    assert (fractions[:, 0] == 1.0).all()           # the front one is not covered
    assert (fractions[:, 1] < 0.95).all()           # the back one is, partly
    assert (fractions[:, 1] > 0.05).all()


def test_a_scene_of_one_draws_exactly_the_model_alone(ogre):
    clip = default_clip(ogre)
    single = Shot(ogre, clip, Timeline.walk(clip, 2), View(SIZE, "osmesa"))
    scene = dataclasses.replace(single, characters=(Character(ogre, clip),))
    extras = Extras(depth=True, annotations=True)
    for a, b in zip(render_frames(single, extras=extras), render_frames(scene, extras=extras)):
        assert np.array_equal(a.image, b.image) and np.array_equal(a.depth, b.depth)
        assert np.array_equal(a.joints_world, b.joints_world)
        assert np.array_equal(a.joints_visible, b.characters[0].joints_visible)


def test_characters_that_share_a_model_share_its_poser(ogre):
    cast = Cast(pair(ogre))
    assert cast.posers[0] is cast.posers[1]
    state = cast.sample(np.array([0.0, 0.5]))
    parts = cast.posed(state, 0)
    assert len(parts) == 2 * len(ogre.parts)
    moved = placement_matrix((-0.3, -1.5), 40.0, 1.0)
    # The second is the model at its own time, then placed.
    own = Cast([Character(ogre, pair(ogre)[1].clip, start=0.3)])
    own_parts = own.posed(own.sample(np.array([0.0, 0.5])), 0)
    assert np.allclose(parts[1].vertices, own_parts[0].vertices @ moved[:3, :3].T + moved[:3, 3])
