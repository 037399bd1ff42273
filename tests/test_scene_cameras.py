"""The scene cameras: every type checked value by value, and where each puts the camera."""

import re
from pathlib import Path

import numpy as np
import pytest

from skinrender.rendering.camera import look_at
from skinrender.scene.camera_curves import smoothed
from skinrender.scene.cameras import (CameraTrack, SceneValueError, camera_matrices,
                                      camera_path, check_camera)

KEYS = [{"time": 0.5, "eye": [0, 1.6, 5], "target": [0, 1, 0], "fov": 30},
        {"time": 1.0, "eye": [4, 2, 3], "target": [0.5, 1, 0]},
        {"time": 2.5, "eye": [5, 1, -2], "target": [1, 0.5, 0], "fov": 60},
        {"time": 3.0, "eye": [-1, 3, -4], "target": [1, 1, 1], "fov": 50}]
PATH = {"type": "path", "keys": KEYS, "fov": 45}


def ndc(track: CameraTrack, points: np.ndarray, aspect: float) -> np.ndarray:
    """(F, 2) where (F, 3) points show in each frame, -1 to 1 across and up the picture,
    from the camera matrices and the field of view (a pinhole camera looking down -z)."""
    poses = camera_matrices(track)
    local = np.einsum("fji,fj->fi", poses[:, :3, :3], points - poses[:, :3, 3])
    depth = -local[:, 2]
    assert (depth > 0).all(), "the point is behind the camera"
    tan_y = np.tan(np.radians(track.fov_y) / 2)
    return np.stack([local[:, 0] / (depth * tan_y * aspect), local[:, 1] / (depth * tan_y)], -1)


def walk(times, velocity, start=(0.0, 0.0, 0.0)):
    """(F, 3) hips travelling at a constant (3,) velocity, bobbing 4 cm twice a second."""
    hips = np.asarray(start) + times[:, None] * np.asarray(velocity, dtype=float)
    hips[:, 1] += 0.95 + 0.04 * np.sin(4 * np.pi * times)
    return hips


# --- checking -------------------------------------------------------------------------

BAD = [
    ([], "/camera", "an object"),
    ({}, "/camera", "no \"type\" (one of fixed, orbit, follow, path)"),
    ({"type": "dolly"}, "/camera/type", "unknown camera type 'dolly' (one of fixed, orbit"),
    ({"type": "fixed", "eye": [0, 1, 2]}, "/camera", "no 'target' (required: type, eye"),
    ({"type": "fixed", "eye": [0, 1, 2], "target": [0, 0, 0], "zoom": 2}, "/camera/zoom",
     "unknown field 'zoom' (known: eye, fov, target, type)"),
    ({"type": "fixed", "eye": [0, 1], "target": [0, 0, 0]}, "/camera/eye", "three numbers"),
    ({"type": "fixed", "eye": [0, "1", 2], "target": [0, 0, 0]}, "/camera/eye/1", "a number"),
    ({"type": "fixed", "eye": [0, 1, 2], "target": [0, float("nan"), 0]}, "/camera/target/1",
     "finite"),
    ({"type": "fixed", "eye": [0, 1, 2], "target": [0, 1, 2]}, "/camera/target", "is the eye"),
    ({"type": "fixed", "eye": [0, 5, 0], "target": [0, 1, 0]}, "/camera/target",
     "straight above or below"),
    ({"type": "fixed", "eye": [0, 1, 2], "target": [0, 0, 0], "fov": 180}, "/camera/fov",
     "(0, 180)"),
    ({"type": "fixed", "eye": [0, 1, 2], "target": [0, 0, 0], "fov": 0}, "/camera/fov",
     "(0, 180)"),
    ({"type": "fixed", "eye": [0, 1, 2], "target": [0, 0, 0], "fov": True}, "/camera/fov",
     "a number, not true"),
    ({"type": "orbit", "centre": [0, 1, 0], "radius": 0}, "/camera/radius", "> 0"),
    ({"type": "orbit", "radius": 3}, "/camera", "no 'centre'"),
    ({"type": "orbit", "centre": [0, 1, 0], "radius": 3, "height": float("inf")},
     "/camera/height", "finite"),
    ({"type": "orbit", "centre": [0, 1, 0], "radius": 3, "degrees_per_second": None},
     "/camera/degrees_per_second", "a number, not null"),
    ({"type": "follow", "character": -1}, "/camera/character", "whole number >= 0"),
    ({"type": "follow", "character": 1.0}, "/camera/character", "whole number >= 0"),
    ({"type": "follow", "character": 0, "smoothing": -0.1}, "/camera/smoothing", ">= 0"),
    ({"type": "follow", "character": 0, "offset": [0, 0, 0]}, "/camera/offset", "zero"),
    ({"type": "follow", "character": 0, "offset": [0, 3, 0]}, "/camera/offset", "straight up"),
    ({"type": "path", "keys": []}, "/camera/keys", "at least 1 key"),
    ({"type": "path", "keys": {}}, "/camera/keys", "a list"),
    ({"type": "path", "keys": [KEYS[0], 3]}, "/camera/keys/1", "an object"),
    ({"type": "path", "keys": [KEYS[0], KEYS[1], {**KEYS[2], "time": 1.0}]},
     "/camera/keys/2/time", "1.0 is not after the previous key's 1.0"),
    ({"type": "path", "keys": [KEYS[0], {**KEYS[1], "time": 0.2}]}, "/camera/keys/1/time",
     "must increase"),
    ({"type": "path", "keys": [KEYS[0], {"time": 1, "eye": [0, 1, 0]}]}, "/camera/keys/1",
     "no 'target'"),
    ({"type": "path", "keys": [KEYS[0], {**KEYS[1], "fov": -3}]}, "/camera/keys/1/fov",
     "(0, 180)"),
    ({"type": "path", "keys": [{**KEYS[0], "roll": 3}]}, "/camera/keys/0/roll",
     "known: eye, fov, target, time"),
    ({"type": "path", "keys": [{**KEYS[0], "a/b": 3}]}, "/camera/keys/0/a~1b", "unknown"),
]


@pytest.mark.parametrize("spec, where, words", BAD)
def test_a_bad_camera_is_refused_at_its_pointer(spec, where, words):
    with pytest.raises(SceneValueError) as caught:
        check_camera(spec)
    assert caught.value.pointer == where
    assert words in caught.value.problem
    assert str(caught.value) == f"{where}: {caught.value.problem}"
    assert isinstance(caught.value, ValueError)


def test_the_pointer_starts_where_the_caller_says():
    with pytest.raises(SceneValueError, match=r"^/shots/2/camera/keys/0/time: a number"):
        check_camera({"type": "path", "keys": [{**KEYS[0], "time": "0"}]}, "/shots/2/camera")


def test_a_follow_camera_follows_a_character_that_is_there():
    check_camera({"type": "follow", "character": 2}, characters=3)
    with pytest.raises(SceneValueError, match="character 3 is not in the scene: it has 3"):
        check_camera({"type": "follow", "character": 3}, characters=3)


@pytest.mark.parametrize("spec", [
    {"type": "fixed", "eye": [0, 1.5, 4], "target": [0, 1, 0]},
    {"type": "orbit", "centre": [0, 1, 0], "radius": 4, "height": 0.5,
     "degrees_per_second": -10, "fov": 60},
    {"type": "follow", "character": 0, "offset": [1, 1, 3], "smoothing": 0, "fov": 30},
    PATH, {"type": "path", "keys": KEYS[:1]},
])
def test_good_cameras_pass(spec):
    check_camera(spec)


# --- the camera of each type --------------------------------------------------------------

def test_a_fixed_camera_stays_and_looks_at_its_target():
    times = np.linspace(3.0, 5.0, 7)
    track = camera_path({"type": "fixed", "eye": [1, 2, 5], "target": [0, 1, 0]}, times)
    assert track.eye.shape == track.target.shape == (7, 3) and track.fov_y.shape == (7,)
    assert (track.eye == [1, 2, 5]).all() and (track.target == [0, 1, 0]).all()
    assert (track.fov_y == 40).all() and (track.up == [0, 1, 0]).all()
    poses = camera_matrices(track)
    assert poses.shape == (7, 4, 4)
    looking = -poses[:, :3, 2]                          # the camera looks down its -z
    expected = np.array([-1.0, -1, -5]) / np.linalg.norm([1, 1, 5])
    np.testing.assert_allclose(looking, np.broadcast_to(expected, (7, 3)), atol=1e-15)
    assert (poses[:, :3, 1] @ [0, 1, 0] > 0).all()      # its y is the world's up side
    np.testing.assert_allclose(ndc(track, track.target, 4 / 3), 0, atol=1e-12)


def test_the_matrices_are_look_at_each_frame_bit_for_bit():
    track = camera_path(PATH, np.linspace(0, 3.5, 40))
    poses = camera_matrices(track)
    for f in (0, 13, 39):
        assert np.array_equal(poses[f], look_at(track.eye[f], track.target[f]))


def test_an_orbit_starts_in_front_turns_towards_x_and_comes_round():
    spec = {"type": "orbit", "centre": [1, 1, -2], "radius": 3, "height": 0.5,
            "degrees_per_second": 45}
    period = 360 / 45
    times = np.array([0.0, period / 4, period / 2, period, 2.5 * period])
    track = camera_path(spec, times)
    np.testing.assert_allclose(track.eye[0], [1, 1.5, 1], atol=1e-12)       # +z of the centre
    np.testing.assert_allclose(track.eye[1], [4, 1.5, -2], atol=1e-12)      # then +x
    np.testing.assert_allclose(track.eye[2], [1, 1.5, -5], atol=1e-12)
    np.testing.assert_allclose(track.eye[3], track.eye[0], atol=1e-12)      # one turn
    np.testing.assert_allclose(track.eye[4], track.eye[2], atol=1e-12)
    assert (track.target == [1, 1, -2]).all()
    many = camera_path(spec, np.linspace(0, 20, 101))
    across = np.hypot(*(many.eye - [1, 1, -2])[:, [0, 2]].T)
    np.testing.assert_allclose(across, 3, rtol=1e-12)
    backwards = camera_path({**spec, "degrees_per_second": -45}, times[1:2])
    np.testing.assert_allclose(backwards.eye[0], [-2, 1.5, -2], atol=1e-12)


def test_smoothing_is_the_recurrence_over_uneven_steps():
    rng = np.random.default_rng(3)
    times = np.cumsum(rng.uniform(0.001, 0.2, 777)) + 1e3
    values = rng.normal(size=(777, 3)) + [1e6, 0, -5e5]
    got = smoothed(times, values, 0.3)
    expected = np.empty_like(values)
    expected[0] = values[0]
    for k in range(1, len(times)):
        a = np.exp(-(times[k] - times[k - 1]) / 0.3)
        expected[k] = a * expected[k - 1] + (1 - a) * values[k]
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-9)
    assert np.array_equal(smoothed(times, values, 0.0), values)


def test_smoothing_a_long_clip_does_not_overflow():
    times = np.arange(200_000) / 60.0                  # nearly an hour, τ tiny beside it
    values = np.stack([np.sin(times), times, np.ones_like(times)], -1)
    got = smoothed(times, values, 0.01)
    assert np.isfinite(got).all()
    np.testing.assert_allclose(got[-1], values[-1], atol=0.01)


@pytest.mark.parametrize("aspect", [4 / 3, 16 / 9, 9 / 16])
@pytest.mark.parametrize("velocity", [(1.4, 0, 0), (0, 0, -1.4), (1.0, 0, 1.0), (7.0, 0, 0)])
def test_a_follow_camera_keeps_a_straight_walk_in_the_middle_third(velocity, aspect):
    times = np.arange(0, 10, 1 / 30) + 2.0
    hips = walk(times, velocity, start=(3, 0, -1))
    spec = {"type": "follow", "character": 0}
    track = camera_path(spec, times, hips, aspect=aspect)
    assert np.abs(ndc(track, hips, aspect)).max() <= 1 / 3
    np.testing.assert_allclose(track.eye - track.target, [[0, 1, 4]] * len(times))
    # the camera travels with the walk: by the end it is as far along as the hips
    assert np.linalg.norm(track.target[-1] - hips[-1]) < 0.5 * np.linalg.norm(hips[-1] - hips[0])


@pytest.mark.parametrize("spec", [
    {"type": "follow", "character": 0},
    {"type": "follow", "character": 0, "offset": [2, 0.5, 1.5], "smoothing": 2.0, "fov": 25},
    {"type": "follow", "character": 0, "offset": [-0.5, 2, -2], "smoothing": 0.1, "fov": 70},
])
def test_a_follow_camera_keeps_a_circling_walk_in_the_middle_third(spec):
    times = np.arange(0, 20, 1 / 24)
    angle = 0.5 * times                                  # a 3 m circle at 1.5 m/s
    hips = np.stack([3 * np.sin(angle), 0.95 + 0.04 * np.sin(4 * np.pi * times),
                     3 * np.cos(angle) - 3], -1)
    track = camera_path(spec, times, hips)
    assert np.abs(ndc(track, hips, 4 / 3)).max() <= 1 / 3


def test_a_follow_camera_smooths_and_is_causal():
    times = np.arange(0, 6, 1 / 30)
    hips = walk(times, (1.2, 0, 0))
    smooth = camera_path({"type": "follow", "character": 0, "smoothing": 0.5}, times, hips)
    exact = camera_path({"type": "follow", "character": 0, "smoothing": 0}, times, hips)
    assert np.array_equal(exact.target, hips)
    assert np.ptp(np.diff(smooth.target[60:, 1])) < 0.2 * np.ptp(np.diff(hips[60:, 1]))
    later = hips.copy()
    later[100:] += [0, 0, 2]                              # what happens later
    changed = camera_path({"type": "follow", "character": 0}, times, later)
    assert np.array_equal(changed.target[:100], smooth.target[:100])
    assert not np.array_equal(changed.target[100:], smooth.target[100:])


def test_a_follow_camera_needs_the_hips():
    with pytest.raises(ValueError, match="hips"):
        camera_path({"type": "follow", "character": 0}, np.arange(3.0))
    with pytest.raises(ValueError, match=r"\(3, 3\)"):
        camera_path({"type": "follow", "character": 0}, np.arange(3.0), np.zeros((4, 3)))


def test_a_path_goes_through_every_key_at_its_time():
    key_times = np.array([k["time"] for k in KEYS])
    track = camera_path(PATH, np.concatenate([[-1.0, 0.0], key_times, [7.0]]))
    eyes = np.array([k["eye"] for k in KEYS], dtype=float)
    targets = np.array([k["target"] for k in KEYS], dtype=float)
    fovs = np.array([k.get("fov", 45) for k in KEYS], dtype=float)
    np.testing.assert_allclose(track.eye[2:-1], eyes, rtol=0, atol=1e-12)
    np.testing.assert_allclose(track.target[2:-1], targets, rtol=0, atol=1e-12)
    np.testing.assert_allclose(track.fov_y[2:-1], fovs, rtol=0, atol=1e-12)
    for i in (0, 1):                                      # before the first key: held
        assert np.array_equal(track.eye[i], eyes[0]) and track.fov_y[i] == 30
    assert np.array_equal(track.eye[-1], eyes[-1]) and track.fov_y[-1] == 50
    poses = camera_matrices(track)[2:-1]
    for pose, key in zip(poses, KEYS):
        assert np.array_equal(pose, look_at(key["eye"], key["target"]))


def test_a_path_is_c1_through_its_keys():
    h = 1e-7              # one-sided differences agree to h · f'' where the curve is C1
    for key in KEYS:
        t = key["time"]
        track = camera_path(PATH, np.array([t - h, t, t + h]))
        for curve in (track.eye, track.target, track.fov_y[:, None]):
            before = (curve[1] - curve[0]) / h
            after = (curve[2] - curve[1]) / h
            scale = 1 + np.abs(before).max()
            np.testing.assert_allclose(before, after, rtol=0, atol=1e-3 * scale)
    # nowhere does the velocity jump: its largest step between samples halves with the
    # sampling step (a kink would keep it)
    jumps = []
    for samples in (3501, 7001):
        times = np.linspace(0, 3.5, samples)
        velocity = np.diff(camera_path(PATH, times).eye, axis=0) / np.diff(times)[:, None]
        jumps.append(np.abs(np.diff(velocity, axis=0)).max())
    assert jumps[1] < 0.55 * jumps[0]


def test_a_path_does_not_overshoot_its_keys():
    times = np.linspace(0.5, 3.0, 2001)
    track = camera_path(PATH, times)
    assert track.fov_y.min() >= 30 - 1e-12 and track.fov_y.max() <= 60 + 1e-12
    for seg in range(len(KEYS) - 1):                      # each coordinate stays between keys
        inside = (times >= KEYS[seg]["time"]) & (times <= KEYS[seg + 1]["time"])
        low = np.minimum(KEYS[seg]["eye"], KEYS[seg + 1]["eye"])
        high = np.maximum(KEYS[seg]["eye"], KEYS[seg + 1]["eye"])
        assert (track.eye[inside] >= low - 1e-12).all()
        assert (track.eye[inside] <= high + 1e-12).all()


def test_a_single_key_is_a_fixed_camera():
    track = camera_path({"type": "path", "keys": KEYS[:1]}, np.linspace(-2, 9, 5))
    assert (track.eye == KEYS[0]["eye"]).all() and (track.fov_y == 30).all()


def test_a_path_that_passes_over_its_target_is_refused():
    keys = [{"time": 0, "eye": [-2, 3, 0], "target": [0, 0, 0]},
            {"time": 1, "eye": [2, 3, 0], "target": [0, 0, 0]}]
    with pytest.raises(SceneValueError, match=r"^/camera/keys: at 0.5 s between the keys"):
        camera_path({"type": "path", "keys": keys}, np.linspace(0, 1, 11))


def test_every_type_is_computed_for_many_frames_at_once():
    times = np.arange(100_000) / 30.0
    hips = walk(times, (1.0, 0, 0.5))
    for spec in ({"type": "fixed", "eye": [0, 1, 4], "target": [0, 1, 0]},
                 {"type": "orbit", "centre": [0, 1, 0], "radius": 4}, PATH,
                 {"type": "follow", "character": 0}):
        track = camera_path(spec, times, hips)
        assert track.eye.shape == track.target.shape == (100_000, 3)
        assert track.fov_y.shape == (100_000,)
        assert camera_matrices(track).shape == (100_000, 4, 4)


def test_the_pages_example_runs():
    page = Path(__file__).resolve().parent.parent / "docs" / "scene-cameras-and-crowds.md"
    code = re.search(r"```python\n(.*?)```", page.read_text(), re.S)[1]
    exec(compile(code, str(page), "exec"), {})
