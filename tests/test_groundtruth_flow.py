"""Flow from the skinned surface: warping the next frame back through it reproduces the
frame, forward then backward comes back, an orbiting camera's motion is in it, and the
neighbours past either end follow the timeline."""

from __future__ import annotations

import numpy as np
import pytest

from skinrender.annotations import intrinsics, to_camera, world_to_camera
from skinrender.groundtruth.flow import flow_image, neighbours

from .dataset_tools import write_folder
from .groundtruth_tools import (FOX, all_four_covered, back_projected, bilinear, pixel_grid,
                                play_run, walk_run)
from .test_depth import shapes


@pytest.fixture(scope="module")
def fish():
    run = play_run("fish", size=(160, 120), orbit=True)
    yield run
    run.close()


@pytest.fixture(scope="module")
def fox():
    if not FOX.exists():
        pytest.skip("no corpus Fox here")
    run = play_run(FOX, size=(160, 120), clip="Run", orbit=True)
    yield run
    run.close()


def warp_errors(run, k: int) -> tuple[float, float, float]:
    """Mean absolute difference (0-255) from frame k of frame k + 1 sampled through frame
    k's forward flow, and of frame k + 1 as it is, over frame k's surface where the flow
    lands inside frame k + 1's; and the share of that surface compared."""
    here, there = run.frame(k), run.frame(k + 1)
    flow = flow_image(here.samples, there.posed, there.camera)
    surface = here.ids > 0
    assert np.isfinite(flow[surface]).all() and not flow[~surface].any()
    u, v = pixel_grid(surface.shape)
    landed = surface & all_four_covered(there.ids > 0, u + flow[..., 0], v + flow[..., 1])
    warped = bilinear(there.image, u + flow[..., 0], v + flow[..., 1])
    with_flow = np.abs(warped - here.image)[landed].mean()
    without = np.abs(there.image.astype(float) - here.image)[surface].mean()
    return with_flow, without, landed.sum() / surface.sum()


@pytest.mark.parametrize("name", ["fish", "fox"])
def test_warping_the_next_frame_through_the_flow_gives_the_frame(request, name):
    """The textured fish swimming and the Fox running, each under an orbiting camera:
    frame k + 1 warped through frame k's forward flow (bilinear) is far nearer frame k
    than frame k + 1 itself (at 160x120, a sixth to a tenth of the difference; what is
    left is occlusion, shading that moves with the light and the sampling's blur)."""
    run = request.getfixturevalue(name)
    for k in (2, 9):
        with_flow, without, compared = warp_errors(run, k)
        assert compared > 0.8
        assert without > 20
        assert with_flow < 0.25 * without, (k, with_flow, without)


@pytest.mark.parametrize("name", ["fish", "fox"])
def test_forward_then_backward_returns_within_half_a_pixel(request, name):
    """Each point of frame k moved by the forward flow, then by frame k + 1's backward flow
    read there (bilinearly, where the four pixels read are surface), is back within half a
    pixel of where it started, almost everywhere (not where frame k + 1 hides it)."""
    run = request.getfixturevalue(name)
    for k in (2, 9):
        here, there = run.frame(k), run.frame(k + 1)
        forward = flow_image(here.samples, there.posed, there.camera)
        backward = flow_image(there.samples, here.posed, here.camera)
        u, v = pixel_grid(here.ids.shape)
        tu, tv = u + forward[..., 0], v + forward[..., 1]
        landed = (here.ids > 0) & all_four_covered(there.ids > 0, tu, tv)
        back = bilinear(backward, tu, tv)
        miss = np.linalg.norm(forward + back, axis=-1)[landed]
        moved = np.linalg.norm(forward, axis=-1)[landed]
        assert np.median(moved) > 1.0                        # the flow is not trivial
        assert (miss < 0.5).mean() > 0.95, (k, (miss < 0.5).mean())
        assert np.median(miss) < 0.05


def test_an_orbiting_cameras_motion_is_the_flow_of_a_still_model(tmp_path):
    """Shapes that hold still under a camera that orbits: the flow is where the depth
    map's own point (back-projected) projects through the next frame's camera."""
    vertices, faces = shapes()
    run = walk_run(write_folder(tmp_path / "shapes", vertices, faces), frames=24, orbit=True)
    try:
        here, there = run.frame(5), run.frame(6)
        flow = flow_image(here.samples, there.posed, there.camera)
    finally:
        run.close()
    surface = here.depth > 0
    points = back_projected(here.depth)[surface]
    to_here, to_there = world_to_camera(here.camera), world_to_camera(there.camera)
    world = (points - to_here[:3, 3]) @ to_here[:3, :3]
    seen = to_camera(world, to_there)
    fx, fy, cx, cy = intrinsics(run.size)
    u, v = pixel_grid(surface.shape)
    expected = np.stack([fx * seen[:, 0] / seen[:, 2] + cx - u[surface],
                         fy * seen[:, 1] / seen[:, 2] + cy - v[surface]], axis=-1)
    assert np.median(np.linalg.norm(expected, axis=1)) > 2.0
    assert np.abs(flow[surface] - expected).max() < 0.01


def test_neighbours_past_the_ends_follow_the_timeline():
    """Frame -1 and frame N are posed at start - step and start + N step: a whole walk
    cycle's frame N is its frame 0 again and its frame -1 its frame N - 1."""
    assert neighbours(0) == (-1, 1)
    run = walk_run("capsule", frames=10)
    try:
        window = run.window
        for past, again in ((10, 0), (-1, 9)):
            for a, b in zip(window.posed(past), window.posed(again)):
                assert np.allclose(a.vertices, b.vertices, atol=1e-9)
        assert not np.allclose(window.posed(1)[0].vertices, window.posed(0)[0].vertices)
    finally:
        run.close()


def test_a_clip_holds_its_ends_for_the_neighbours_past_them(fish):
    """A clip played from its start: frame -1 holds its first values; frame N is its end
    (the fish's 36 frames at 30 fps span its 1.2 s) and frames past it hold its last
    values, as the clip does when played."""
    clip, timeline, poser = fish.shot.clip, fish.shot.timeline, fish.poser
    n = timeline.frames
    assert timeline.times([n])[0] == pytest.approx(clip.duration)

    def posed_at(time):
        pose = clip.sample(poser.model.skeleton, np.array([time]))
        return poser.pose_frame(poser.world(pose), pose, 0)

    for frame, time in ((-1, 0.0), (n + 2, clip.duration)):
        for a, b in zip(fish.window.posed(frame), posed_at(time)):
            assert np.array_equal(a.vertices, b.vertices)
    for a, b in zip(fish.window.posed(n), posed_at(clip.duration)):
        assert np.allclose(a.vertices, b.vertices, atol=1e-5)
    assert not all(np.allclose(a.vertices, b.vertices)
                   for a, b in zip(fish.window.posed(n), posed_at(0.0)))


def test_flow_is_the_same_bytes_run_to_run(fish):
    here, there = fish.frame(4), fish.frame(5)
    again = fish.frame(4)
    first = flow_image(here.samples, there.posed, there.camera)
    assert first.dtype == np.float32 and first.shape == (120, 160, 2)
    assert first.tobytes() == flow_image(again.samples, there.posed, there.camera).tobytes()


@pytest.fixture(scope="module")
def rendered_fish():
    """The fish's frames as skinrender.render gives them (its flow from the GPU's surface
    pass), and the same frames rendered without flow."""
    import skinrender
    options = dict(clip=0, size=(160, 120), camera="orbit", backend="osmesa", frames=14)
    with_flow = list(skinrender.render("fish", flow=True, mask=True, **options))
    without = list(skinrender.render("fish", **options))
    return with_flow, without


def test_the_rendered_flow_warps_the_next_frame_onto_the_frame(rendered_fish):
    """What a user gets: frame k + 1 warped through frame k's flow_forward is frame k
    (within a quarter of the difference of the two frames), and frame k + 1 warped back
    through its flow_backward lands where frame k's forward flow came from."""
    frames, _ = rendered_fish
    for k in (2, 9):
        here, there = frames[k], frames[k + 1]
        surface = here.mask
        assert not here.flow_forward[~surface].any() and np.isfinite(here.flow_forward).all()
        u, v = pixel_grid(surface.shape)
        tu, tv = u + here.flow_forward[..., 0], v + here.flow_forward[..., 1]
        landed = surface & all_four_covered(there.mask, tu, tv)
        assert landed.sum() > 0.8 * surface.sum()
        warped = bilinear(there.image, tu, tv)
        with_flow = np.abs(warped - here.image)[landed].mean()
        without = np.abs(there.image.astype(float) - here.image)[surface].mean()
        assert without > 20 and with_flow < 0.25 * without, (k, with_flow, without)
        miss = np.linalg.norm(here.flow_forward + bilinear(there.flow_backward, tu, tv),
                              axis=-1)[landed]
        assert (miss < 0.5).mean() > 0.95


def test_asking_for_flow_leaves_the_images_as_they_are(rendered_fish):
    with_flow, without = rendered_fish
    assert len(with_flow) == len(without) == 14
    for a, b in zip(with_flow, without):
        assert np.array_equal(a.image, b.image)
        assert b.flow_forward is None


def whole_frame(monkeypatch):
    """The surface pass cleared and read over the whole picture, as before its box."""
    import skinrender.rendering.surface_pass as surface_pass

    monkeypatch.setattr(surface_pass, "screen_box", lambda positions, clip, size: (0, 0, *size))


def surface_outputs(run, k: int, camera=None) -> dict:
    here = run.frame(k)
    if camera is not None:
        run.renderer.set_camera(camera)
        run.renderer.render(here.posed)
        here.camera = camera
    neighbours_ = [(run.window.posed(j), here.camera) for j in (k - 1, k + 1)]
    return run.renderer.surface(here.posed, *neighbours_, normals=True, triangles=True)


@pytest.mark.parametrize("placement", ["framed", "cut by the edges"])
def test_the_surface_pass_read_in_its_box_is_the_whole_pictures(fish, monkeypatch,
                                                                 placement):
    """Only the box the parts can cover is read back; every output, everywhere in the
    picture, is what a readback of the whole picture gives, also where the frame cuts
    the model (a point behind the camera reads the whole picture: the next test)."""
    camera = None
    if placement != "framed":
        camera = fish.window.camera(fish.cameras[0], 3).copy()
        centre = np.concatenate([p.vertices for p in fish.window.posed(3)]).mean(axis=0)
        eye = camera[:3, 3]
        camera[:3, 3] = centre + (eye - centre) * 0.25
    boxed = surface_outputs(fish, 3, camera)
    if placement == "cut by the edges":       # the model does cross the picture's edges
        covered = boxed["triangles"] > 0
        assert covered[:, 0].any() or covered[0].any() or covered[-1].any()
    with monkeypatch.context() as m:
        whole_frame(m)
        whole = surface_outputs(fish, 3, camera)
    assert boxed.keys() == whole.keys() == {"forward", "backward", "normals", "triangles"}
    assert boxed["triangles"].any()
    for name in whole:
        np.testing.assert_array_equal(boxed[name], whole[name], err_msg=name)


def test_a_box_holds_every_projected_vertex_and_nothing_off_screen():
    from skinrender.rendering.surface_pass import MARGIN, screen_box

    rng = np.random.default_rng(7)
    clip = np.array([[1.5, 0, 0, 0], [0, 2.0, 0, 0], [0, 0, -1.0, -0.2], [0, 0, -1.0, 0]])
    points = rng.uniform([-0.5, -0.4, -3.0], [0.5, 0.4, -2.0], size=(200, 3))
    x0, y0, x1, y1 = screen_box([points[:50], points[50:]], clip, (320, 240))
    w = -points[:, 2]
    x = (points[:, 0] * 1.5 / w + 1) * 160
    y = (points[:, 1] * 2.0 / w + 1) * 120
    assert x0 <= x.min() - MARGIN + 1 and x.max() + MARGIN - 1 <= x1
    assert y0 <= y.min() - MARGIN + 1 and y.max() + MARGIN - 1 <= y1
    assert x1 - x0 <= x.max() - x.min() + 2 * MARGIN + 2
    assert screen_box([points + (100.0, 0, 0)], clip, (320, 240)) is None     # off to the side
    behind = points.copy()
    behind[0, 2] = 1.0
    assert screen_box([behind], clip, (320, 240)) == (0, 0, 320, 240)
    assert screen_box([np.empty((0, 3))], clip, (320, 240)) is None
