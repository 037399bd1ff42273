"""The floor: at the lowest point that any frame reaches, so that the feet touch it and
never sink; the key light's shadow on it where the light puts it, on both backends; a
node of its own that a pass can leave out; at any scale and place."""

from __future__ import annotations

import dataclasses
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from skinrender.scene.frames import render_frames, shot_floor
from skinrender.looks import View, draw_parts
from skinrender.loading import load_model
from skinrender.scene.single import key_pose_shot, walk_shot
from skinrender.posing import Poser
from skinrender.rendering import YFOV, Renderer, egl_available
from skinrender.rendering.lights import THREE_POINT, Lighting, direction_to

from .conftest import GOLDEN_SIZE, ROOT
from .helpers import still
from .test_rendering import moved

SMALL = (160, 120)


@pytest.fixture(scope="module")
def ogre():
    return load_model("ogre")


def test_the_floor_touches_the_lowest_foot_in_every_frame(ogre):
    shot = walk_shot(ogre, 24, 1.0, View(SMALL, floor=True))
    poser = Poser(ogre)
    floor = shot_floor(shot, poser, [shot.framed_camera(poser)])
    pose = shot.clip.sample(ogre.skeleton, shot.timeline.times())
    world = poser.world(pose)
    dominant = np.array(ogre.joint_names)[ogre.joint_weights(ogre.parts[0]).argmax(axis=1)]
    height = np.ptp(ogre.parts[0].vertices[:, 1])
    gaps = []
    for frame in range(24):
        vertices = poser.pose_frame(world, pose, frame)[0].vertices
        lowest = int(np.argmin(vertices[:, 1]))
        gaps.append(vertices[lowest, 1] - floor.centre[1])
        assert dominant[lowest].startswith(("ankle_", "toes_")), dominant[lowest]
    gaps = np.array(gaps)
    assert gaps.min() == 0.0                      # the lowest point of the clip is on it
    assert (gaps >= 0).all()                      # nothing ever sinks into it
    # The homework's walk swings the legs about a pelvis that stays put (no root motion),
    # so mid-stride the lower foot rises a little; it stays within 1.5 % of the height.
    assert gaps.max() < 0.015 * height
    camera = shot.framed_camera(poser)
    assert np.allclose(floor.centre[[0, 2]], camera.centre[[0, 2]])
    # The floor does not move the camera: it frames the model alone.
    without = walk_shot(ogre, 24, 1.0, View(SMALL)).framed_camera(poser)
    assert np.array_equal(camera.centre, without.centre) and camera.distance == without.distance


def test_any_subset_of_frames_gets_the_whole_clips_floor(ogre):
    """--jobs workers render every N-th frame: each must put the floor where one process
    does, at the lowest point of the whole clip, not of its own frames."""
    shot = walk_shot(ogre, 6, 1.0, View((64, 48), "osmesa", floor=True))
    every = [frame.image for frame in render_frames(shot)]
    assert np.array_equal(next(render_frames(shot, only=[3])).image, every[3])


def project(points: np.ndarray, camera_pose: np.ndarray, size) -> np.ndarray:
    """(N, 3) world points -> (N, 2) pixel column, row in an image of size (w, h)."""
    local = (points - camera_pose[:3, 3]) @ camera_pose[:3, :3]
    depth = -local[:, 2]
    tan_y = np.tan(YFOV / 2)
    width, height = size
    x = local[:, 0] / (depth * tan_y * width / height)
    y = local[:, 1] / (depth * tan_y)
    return np.stack([(x + 1) / 2 * width, (1 - y) / 2 * height], axis=1)


def splat(pixels: np.ndarray, size, grow: int) -> np.ndarray:
    """(H, W) bool: the pixels hit, grown by ``grow`` pixels in every direction."""
    width, height = size
    mask = np.zeros((height, width), dtype=bool)
    cols, rows = np.floor(pixels).astype(int).T
    inside = (cols >= 0) & (cols < width) & (rows >= 0) & (rows < height)
    mask[rows[inside], cols[inside]] = True
    return grown(mask, grow)


def shrunk(mask: np.ndarray, by: int) -> np.ndarray:
    return ~grown(~mask, by)


def grown(mask: np.ndarray, by: int) -> np.ndarray:
    out = mask.copy()
    for _ in range(by):
        step = out.copy()
        step[1:] |= out[:-1]
        step[:-1] |= out[1:]
        step[:, 1:] |= out[:, :-1]
        step[:, :-1] |= out[:, 1:]
        out = step
    return out


def test_the_shadow_lies_where_the_key_light_puts_it(ogre):
    """Rendered with and without the key light's shadow (nothing else differs), the
    darker floor pixels are where the posed model, pushed along the light onto the floor,
    lands in the picture: under the model, on the side away from the light."""
    shot = key_pose_shot(ogre, 2, View(SMALL, "osmesa", floor=True))
    poser = Poser(ogre)
    camera = shot.framed_camera(poser)
    floor = shot_floor(shot, poser, [camera])
    pose = shot.clip.sample(ogre.skeleton, shot.timeline.times())
    posed = poser.pose_frame(poser.world(pose), pose, 0)
    parts = draw_parts(ogre, shot.view)
    camera_pose = camera.pose(0.0)
    no_shadow = Lighting("no shadow", tuple(dataclasses.replace(light, shadow=False)
                                            for light in THREE_POINT.lights),
                         THREE_POINT.ambient)

    def render(lighting, with_floor):
        with Renderer(parts, SMALL, "osmesa", lighting=lighting,
                      floor=floor if with_floor else None) as renderer:
            renderer.set_camera(camera_pose)
            return renderer.render(posed).astype(int)

    shadowed, plain, bare = render(THREE_POINT, True), render(no_shadow, True), \
        render(THREE_POINT, False)
    model = grown(bare.min(axis=2) < 250, 1)
    shadow = ((plain - shadowed).sum(axis=2) > 30) & ~model
    towards = direction_to(THREE_POINT.key, camera_pose)
    vertices = posed[0].vertices
    on_floor = vertices - ((vertices[:, 1] - floor.centre[1]) / towards[1])[:, None] * towards
    landed = project(on_floor, camera_pose, SMALL)
    # Its inside (its rim is a pixel or two wide either way), and its surroundings.
    expected = shrunk(splat(landed, SMALL, 1), 2) & ~model
    near_expected = splat(landed, SMALL, 3)
    assert shadow.sum() > 200
    assert (shadow & near_expected).sum() > 0.97 * shadow.sum()     # only where it falls
    assert (shadow & expected).sum() > 0.97 * expected.sum()         # and all of it
    # Away from the light: from the model's foot on the floor, the shadow's centre lies
    # along the light's direction turned round, as the picture shows it.
    base = np.array([camera.centre[0], floor.centre[1], camera.centre[2]])
    away = -np.array([towards[0], 0.0, towards[2]])
    start, end = project(np.stack([base, base + away]), camera_pose, SMALL)
    rows, cols = np.nonzero(shadow)
    assert np.dot([cols.mean(), rows.mean()] - start, end - start) > 0
    assert (plain[shadow].mean() - shadowed[shadow].mean()) > 20


def test_the_floor_is_a_node_a_pass_can_leave_out(ogre):
    shot = key_pose_shot(ogre, 2, View(SMALL, "osmesa", floor=True))
    poser = Poser(ogre)
    camera = shot.framed_camera(poser)
    pose = shot.clip.sample(ogre.skeleton, shot.timeline.times())
    posed = poser.pose_frame(poser.world(pose), pose, 0)
    parts = draw_parts(ogre, shot.view)
    with Renderer(parts, SMALL, "osmesa", lighting=THREE_POINT) as renderer:
        renderer.set_camera(camera.pose(0.0))
        bare = renderer.render(posed)
    with Renderer(parts, SMALL, "osmesa", lighting=THREE_POINT,
                  floor=shot_floor(shot, poser, [camera])) as renderer:
        renderer.set_camera(camera.pose(0.0))
        with_floor = renderer.render(posed)
        renderer.floor_visible = False
        model_only = renderer.render(posed)
        renderer.floor_visible = True
        again = renderer.render(posed)
    background = bare.min(axis=2) == 255
    assert (with_floor[background].min(axis=1) < 250).mean() > 0.2   # the floor shows
    # All of it, in front of the model and behind: the clip planes hold the floor too.
    floor = shot_floor(shot, poser, [camera])
    radius, angle = np.meshgrid(np.linspace(0, 0.5, 40), np.linspace(0, 2 * np.pi, 200))
    disc = floor.centre + floor.radius * np.stack(
        [(radius * np.cos(angle)).ravel(), np.zeros(radius.size),
         (radius * np.sin(angle)).ravel()], axis=1)
    seen = splat(project(disc, camera.pose(0.0), SMALL), SMALL, 0) & ~grown(~background, 2)
    assert seen.sum() > 2000
    assert (with_floor[seen].min(axis=1) < 250).mean() > 0.99
    assert (model_only[background] == 255).all()                       # only the model
    assert np.array_equal(again, with_floor)


@pytest.mark.parametrize("scale, shift", [(1e-3, 0.0), (1e6, 1e6), (1.0, 1e6)])
def test_floor_and_shadow_at_any_scale_and_place(scale, shift):
    reference = load_model("capsule")
    rotations = reference.key_poses[1]
    expected = still(reference, rotations, (96, 72), floor=True).astype(int)
    image = still(moved("capsule", scale, shift), rotations, (96, 72), floor=True).astype(int)
    assert (expected.min(axis=2) < 200).mean() > 0.02          # capsule and shadow show
    assert np.sqrt(np.mean((image - expected) ** 2)) < 2.0


def pose_png(tmp_path, backend: str, *options: str) -> np.ndarray:
    out = tmp_path / f"{backend}.png"
    result = subprocess.run([sys.executable, "-m", "skinrender", "pose", "--pose", "2",
                             "--size", "160x120", "--backend", backend, *options, str(out)],
                            cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    return np.asarray(Image.open(out).convert("RGB")).astype(int)


@pytest.mark.slow
@pytest.mark.skipif(not egl_available(), reason="no EGL display here")
def test_floor_and_shadow_work_on_both_backends(tmp_path):
    osmesa = pose_png(tmp_path, "osmesa", "--floor", "--ssaa", "2")
    egl = pose_png(tmp_path, "egl", "--floor", "--ssaa", "2")
    dark_floor = (osmesa.max(axis=2) < 170) & (osmesa.std(axis=2) < 3)   # grey shadow
    assert dark_floor.sum() > 100
    assert np.abs(egl - osmesa).mean() < 0.5


@pytest.mark.parametrize("name, pose, look", [
    ("ogre_floor_pose2", 2, {"floor": True}),
    ("ogre_floor_ssaa2_pose3", 3, {"floor": True, "ssaa": 2}),
])
def test_golden_floor(golden, ogre, name, pose, look):
    from skinrender.animation import pose_rotations

    golden(name, still(ogre, pose_rotations(ogre.key_poses, pose), GOLDEN_SIZE, "osmesa",
                       **look))


def test_the_shadow_lookup_is_made_one_bilinear_lookup():
    """pyrender's own mesh.frag still holds the 3 x 3 lookup that shadows.py replaces (an
    update that changes it would silently bring back the floor's old cost)."""
    from pathlib import Path

    import pyrender

    from skinrender.rendering.shadows import BILINEAR_LOOKUP, PCF_LOOKUP, bilinear_shadows

    source = (Path(pyrender.__file__).parent / "shaders" / "mesh.frag").read_text()
    assert source.count(PCF_LOOKUP) == 1                   # in shadow_calc, for all lights
    assert PCF_LOOKUP not in bilinear_shadows(source)
    assert bilinear_shadows(source).count(BILINEAR_LOOKUP) == 1


def test_the_lights_turn_with_the_camera():
    """The rig is placed from the camera: seen from the camera, every light comes from
    the same direction whichever way the orbit looks (and the key from above, on the
    camera's left)."""
    from skinrender.rendering import CameraPath

    orbit = CameraPath(np.array([0.0, 1.0, 0.0]), 5.0, orbit=True)
    for light in THREE_POINT.lights:
        seen = [orbit.pose(phase)[:3, :3].T @ direction_to(light, orbit.pose(phase))
                for phase in np.linspace(0, 2 * np.pi, 7)]
        assert np.allclose(seen, seen[0], atol=1e-9)
    key = orbit.pose(1.0)[:3, :3].T @ direction_to(THREE_POINT.key, orbit.pose(1.0))
    assert key[0] < 0 and key[1] > 0.5 and key[2] > 0       # left, above, in front
