"""Crowd placement: no two footprints ever overlap, the same generator gives the same crowd,
an impossible crowd says so, and headings turn +z towards +x."""

import time

import numpy as np
import pytest

from skinrender.errors import SkinrenderError
from skinrender.scene.crowd import CrowdError, default_area, place_crowd

FRAMES = 90                       # 3 s at 30 frames a second


def line(speed: float, angle: float, frames: int = FRAMES) -> np.ndarray:
    """(F, 2) a straight walk from the start at ``speed`` m/s, ``angle`` degrees off +z."""
    t = np.arange(frames) / 30.0
    a = np.radians(angle)
    return speed * t[:, None] * np.array([np.sin(a), np.cos(a)])


def circle(radius: float, speed: float, frames: int = FRAMES) -> np.ndarray:
    """(F, 2) a walk round a circle through the start, setting off along +z."""
    phase = speed * (np.arange(frames) / 30.0) / radius
    return np.stack([radius * (1 - np.cos(phase)), radius * np.sin(phase)], -1)


def walkers(count: int) -> tuple[np.ndarray, list[np.ndarray]]:
    """Adults and a few children, standing, walking straight in different directions at
    different speeds, and walking in circles."""
    radii, paths = [], []
    for i in range(count):
        radii.append(0.5 if i % 4 else 0.3)
        if i % 3 == 0:
            paths.append(line(0.6 + 0.25 * i, 37.0 * i))
        elif i % 3 == 1:
            paths.append(circle(1.0 + 0.4 * i, 1.2))
        else:
            paths.append(np.zeros((FRAMES, 2)) if i % 2 else line(2.0, -90 + 11 * i))
    return np.array(radii), paths


def world_tracks(positions, headings, paths) -> np.ndarray:
    """(N, F, 2) every character's root on the floor, computed from the documented
    convention alone: heading h turns +z to (sin h, cos h), about y."""
    out = []
    for start, heading, path in zip(positions, headings, paths):
        h = np.radians(heading)
        forward = np.array([np.sin(h), np.cos(h)])        # where the path's +z goes
        right = np.array([np.cos(h), -np.sin(h)])         # where the path's +x goes
        out.append(start + path[:, :1] * right + path[:, 1:] * forward)
    return np.array(out)


def closest_gaps(tracks: np.ndarray, radii: np.ndarray) -> float:
    """The least distance - (r_i + r_j) over every pair of characters and every frame."""
    least = np.inf
    for i in range(len(tracks)):
        for j in range(i + 1, len(tracks)):
            d = np.linalg.norm(tracks[i] - tracks[j], axis=-1)
            least = min(least, float((d - radii[i] - radii[j]).min()))
    return least


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_crowd_of_15_never_overlaps_at_any_frame(seed):
    radii, paths = walkers(15)
    positions, headings = place_crowd(radii, paths, np.random.default_rng(seed))
    assert positions.shape == (15, 2) and headings.shape == (15,)
    assert ((headings >= 0) & (headings < 360)).all()
    side = default_area(radii, np.stack(paths))
    assert (np.abs(positions) <= side / 2).all()
    assert closest_gaps(world_tracks(positions, headings, paths), radii) >= -1e-12
    # and it is a crowd, not characters scattered far apart: someone comes near someone
    assert closest_gaps(world_tracks(positions, headings, paths), radii) < 2.0


def test_a_tight_crowd_is_placed_without_overlap():
    radii, paths = walkers(12)
    positions, headings = place_crowd(radii, paths, np.random.default_rng(5), area=7.0,
                                      max_tries=20000)
    assert closest_gaps(world_tracks(positions, headings, paths), radii) >= -1e-12
    assert (np.abs(positions) <= 3.5).all()


def test_the_same_generator_gives_the_same_crowd():
    radii, paths = walkers(15)
    first = place_crowd(radii, paths, np.random.default_rng(42))
    again = place_crowd(radii, paths, np.random.default_rng(42))
    other = place_crowd(radii, paths, np.random.default_rng(43))
    assert all(np.array_equal(a, b) for a, b in zip(first, again))
    assert not np.array_equal(first[0], other[0])


def test_an_impossible_crowd_says_so_quickly():
    radii, paths = np.full(6, 3.0), [np.zeros((FRAMES, 2))] * 6
    start = time.perf_counter()
    with pytest.raises(CrowdError) as caught:
        place_crowd(radii, paths, np.random.default_rng(0), area=4.0, max_tries=500)
    assert time.perf_counter() - start < 5.0            # a sanity bound, not a benchmark
    message = str(caught.value)
    assert "1 of 6 characters placed" in message
    assert "500 tries" in message and "4 m square" in message
    assert "fewer characters" in message and "larger area" in message
    assert isinstance(caught.value, SkinrenderError) and "\n" not in message


def test_walkers_that_would_collide_on_their_way_are_kept_apart():
    # two walkers crossing a small square: starting apart is not enough
    paths = [line(2.0, 0.0), line(2.0, 0.0)]
    radii = np.array([0.5, 0.5])
    for seed in range(20):
        positions, headings = place_crowd(radii, paths, np.random.default_rng(seed), area=3.0)
        assert closest_gaps(world_tracks(positions, headings, paths), radii) >= -1e-12


def test_headings_turn_z_towards_x():
    # one character alone: whatever heading it draws, its path goes that way
    path = line(1.0, 0.0)                                 # along +z at heading 0
    positions, headings = place_crowd(np.array([0.5]), [path], np.random.default_rng(9))
    h = np.radians(headings[0])
    end = positions[0] + 3 * (FRAMES - 1) / 90 * np.array([np.sin(h), np.cos(h)])
    tracks = world_tracks(positions, headings, [path])
    np.testing.assert_allclose(tracks[0, -1], end, atol=1e-12)
    from skinrender.scene.crowd import turned
    np.testing.assert_allclose(turned(path, np.array([90.0]))[0, -1], [path[-1, 1], 0],
                               atol=1e-12)                # +z at heading 90 goes along +x
    np.testing.assert_allclose(turned(path, np.array([-90.0]))[0, -1], [-path[-1, 1], 0],
                               atol=1e-12)
    sideways = np.stack([np.linspace(0, 1, 5), np.zeros(5)], -1)   # along +x at heading 0
    np.testing.assert_allclose(turned(sideways, np.array([90.0]))[0, -1], [0, -1],
                               atol=1e-12)                # +x at heading 90 goes along -z


def test_placement_checks_the_placed_against_the_new_at_every_frame():
    # a character that stands and one that walks 9 m: the walker must not pass through
    paths = [np.zeros((FRAMES, 2)), line(3.0, 0.0)]
    radii = np.array([0.5, 0.5])
    for seed in range(30):
        positions, headings = place_crowd(radii, paths, np.random.default_rng(seed), area=2.5)
        tracks = world_tracks(positions, headings, paths)
        assert closest_gaps(tracks, radii) >= -1e-12


@pytest.mark.parametrize("args, words", [
    ((np.array([0.5, -1]), [np.zeros((3, 2))] * 2), "radii"),
    ((np.array([0.5, 0.5]), [np.zeros((3, 2))]), "2 radii but 1 paths"),
    ((np.array([0.5, 0.5]), [np.zeros((3, 2)), np.zeros((4, 2))]), "path 1 has 4 frames"),
    ((np.array([0.5]), [np.zeros((3, 3))]), "path 0 must be (F, 2)"),
])
def test_bad_arguments_are_refused(args, words):
    with pytest.raises(ValueError) as caught:
        place_crowd(*args, np.random.default_rng(0))
    assert words in str(caught.value)


def test_an_empty_crowd_is_empty():
    positions, headings = place_crowd(np.empty(0), [], np.random.default_rng(0))
    assert positions.shape == (0, 2) and headings.shape == (0,)


def test_the_default_area_grows_with_the_crowd_and_its_walks():
    radii, paths = walkers(15)
    small = default_area(radii[:5], np.stack(paths[:5]))
    large = default_area(radii, np.stack(paths))
    assert large > small
    still = default_area(radii, np.zeros((15, FRAMES, 2)))
    reach = max(np.linalg.norm(p, axis=-1).max() for p in paths)
    np.testing.assert_allclose(large - still, reach)
