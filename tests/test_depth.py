"""The depth readback and what is built on it, against independent references: rays cast
on the CPU through each pixel centre of the saved camera (the OpenCV convention, the top
left pixel's centre at (0.5, 0.5)), vertex depths, and ray parity for the joints."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from click.testing import CliRunner

from skinrender.animation import LocalPose, Still, Timeline
from skinrender.annotations import intrinsics, to_camera, world_to_camera
from skinrender.cli import main
from skinrender.scene.frames import Extras, Shot, render_frames
from skinrender.looks import View, draw_parts
from skinrender.loading import load_model
from skinrender.posing import Poser
from skinrender.rendering import Renderer, egl_available

from .dataset_tools import (frame_files, joined, octahedron, pixel_rays, ray_hits,
                            read_dataset, write_folder)
from .test_rendering import moved

SIZE = (64, 48)
EDGE = 0.01        # pixels whose centre is this close to a drawn edge are left out
DEPTH_RTOL = 2e-6  # the depth buffer's 24 bits, linearized in float64


def shapes():
    """A closed octahedron, a triangle in front of it and one through it (open: drawn
    from both sides), at no special angle to the camera."""
    triangle = (np.array([[0.6, 0.9, 1.2], [1.7, 0.2, 0.4], [0.9, -0.9, 1.5]]),
                np.array([[0, 1, 2]]))
    through = (np.array([[-1.4, -0.3, 0.2], [0.3, 0.4, -1.3], [0.2, -1.2, 0.9]]),
               np.array([[0, 2, 1]]))
    return joined(octahedron((0.0, 0.0, 0.0), 1.0), triangle, through)


def dataset_run(tmp_path, model, *options, backend="osmesa", size=SIZE, frames=1,
                command="walk"):
    """Run ``command`` with --depth --mask --annotations into tmp_path/out; the JSON."""
    out = tmp_path / "out"
    out.mkdir(exist_ok=True)
    args = [command, "--model", str(model), "--frames", str(frames), "--size",
            f"{size[0]}x{size[1]}", "--backend", backend, "--depth", "--mask",
            "--annotations", str(tmp_path / "ann.json"), "-q", *options, str(out)]
    if backend == "osmesa":
        result = CliRunner().invoke(main, args)
        assert result.exit_code == 0, result.output
    else:   # a process has one OpenGL platform: another backend needs its own
        done = subprocess.run([sys.executable, "-m", "skinrender", *args],
                              capture_output=True, text=True)
        assert done.returncode == 0, done.stderr
    return out, read_dataset(tmp_path / "ann.json")


def near_an_edge(record, vertices, faces, size) -> np.ndarray:
    """(H, W) bool: pixel centres within EDGE pixels of a projected triangle edge."""
    camera = to_camera(vertices, np.array(record["camera"]["world_to_camera"]))
    c = record["camera"]
    corners = np.stack([c["fx"] * camera[:, 0] / camera[:, 2] + c["cx"],
                        c["fy"] * camera[:, 1] / camera[:, 2] + c["cy"]], axis=1)
    width, height = size
    u, v = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
    centres = np.stack([u, v], axis=-1).reshape(-1, 1, 2)
    a = corners[faces].reshape(-1, 2)
    b = corners[np.roll(faces, -1, axis=1)].reshape(-1, 2)
    along = np.clip(np.einsum("pek,ek->pe", centres - a, b - a)
                    / np.einsum("ek,ek->e", b - a, b - a), 0, 1)
    gap = np.linalg.norm(centres - (a + along[..., None] * (b - a)), axis=-1)
    return (gap.min(axis=1) < EDGE).reshape(height, width)


def expected_depth(record, vertices, faces, size, back=False) -> np.ndarray:
    """(H, W) nearest hit (back-facing only, if ``back``) along each pixel centre's ray."""
    origin, directions = pixel_rays(record, size)
    depth, backs = ray_hits(origin, directions, vertices, faces)
    if back:
        depth = np.where(backs, depth, np.inf)
    nearest = depth.min(axis=1)
    return np.where(np.isfinite(nearest), nearest, 0.0).reshape(size[1], size[0])


@pytest.mark.parametrize("backend", ["osmesa", "egl"])
def test_depth_and_mask_are_the_surface_at_each_pixel_centre(tmp_path, backend):
    """Pixel (i, j) covers exactly the rays through (j + 0.5, i + 0.5) that hit a triangle,
    and its depth is that hit's camera-plane distance: the saved camera, the half-pixel
    convention, the depth's linearization and its unit all hold, on either backend."""
    if backend == "egl" and not egl_available():
        pytest.skip("EGL is not available here")
    vertices, faces = shapes()
    out, data = dataset_run(tmp_path, write_folder(tmp_path / "shapes", vertices, faces),
                            backend=backend)
    record, = data["frames"]
    _, mask, depth = frame_files(out, record)
    expected = expected_depth(record, vertices, faces, SIZE)
    sure = ~near_an_edge(record, vertices, faces, SIZE)
    assert 0.1 < (expected > 0).mean() < 0.8
    assert np.array_equal((mask == 255)[sure], (expected > 0)[sure])
    assert set(np.unique(mask)) == {0, 255}
    both = sure & (expected > 0)
    assert np.allclose(depth[both], expected[both], rtol=DEPTH_RTOL, atol=0)
    # With pixel centres at integers instead (OpenCV's own habit), most depths disagree.
    camera = record["camera"]
    shifted = expected_depth({"camera": {**camera, "cx": camera["cx"] + 0.5,
                                         "cy": camera["cy"] + 0.5}}, vertices, faces, SIZE)
    moved_off = both & (shifted > 0)
    assert (np.abs(depth[moved_off] - shifted[moved_off])
            > 100 * DEPTH_RTOL * shifted[moved_off]).mean() > 0.5


def first_frame(model, size=SIZE, backend="osmesa", extras=Extras(True, True)):
    shot = Shot(model, Still(LocalPose.rest(model.skeleton)), Timeline.still(),
                View(size, backend))
    return next(render_frames(shot, extras=extras))


def cv_record(frame, size):
    """A frame's camera as an annotations record has it."""
    fx, fy, cx, cy = intrinsics(size)
    return {"camera": {"fx": fx, "fy": fy, "cx": cx, "cy": cy,
                       "world_to_camera": world_to_camera(frame.camera.pose).tolist()}}


def rest_parts(model):
    poser = Poser(model)
    pose = LocalPose.rest(model.skeleton)
    return poser.pose_frame(poser.world(pose), pose, 0)


def two_bodies():
    """A closed octahedron at the origin and a small one between it and the camera."""
    return joined(octahedron((0, 0, 0), 1.0), octahedron(1.6 * CAMERA_SIDE, 0.3))


CAMERA_SIDE = np.array([2.0, 1.0, 2.0]) / 3        # the default view's direction


def test_the_back_pass_is_the_nearest_back_facing_surface(tmp_path):
    """Two closed octahedra, one in front of the other: the back pass holds where each
    ray first leaves a body."""
    vertices, faces = two_bodies()
    model = load_model(write_folder(tmp_path / "two", vertices, faces))
    frame = first_frame(model)
    with Renderer(draw_parts(model, View(SIZE)), SIZE, "osmesa") as renderer:
        renderer.set_camera(frame.camera.pose)
        renderer.render(rest_parts(model))
        back = renderer.depth(back=True)
    record = cv_record(frame, SIZE)
    expected = expected_depth(record, vertices, faces, SIZE, back=True)
    sure = ~near_an_edge(record, vertices, faces, SIZE)
    assert np.array_equal((back > 0)[sure], (expected > 0)[sure])
    both = sure & (expected > 0)
    assert np.allclose(back[both], expected[both], rtol=DEPTH_RTOL, atol=0)
    assert (back[both] > frame.depth[both]).all()                   # not the front
    assert np.median(back[both] / frame.depth[both]) > 1.05


def test_joints_visible_follows_ray_parity(tmp_path):
    """A joint is visible when the ray to it crosses no surface but that of the body it
    is in (none, outside every body): inside the far octahedron behind the near one, no;
    inside the near one, or beside it, yes; behind everything, no; in front, yes; behind
    the camera, no (and it has no pixel)."""
    vertices, faces = two_bodies()
    side = np.array([-1.0, 0.0, 1.0]) / np.sqrt(2)     # across the view, horizontally
    joints = [(0, 0, 0), 1.6 * CAMERA_SIDE, 0.55 * side, -2.0 * CAMERA_SIDE,
              1.4 * CAMERA_SIDE + 0.8 * side, 20 * CAMERA_SIDE]
    out, data = dataset_run(tmp_path, write_folder(tmp_path / "two", vertices, faces, joints))
    record, = data["frames"]
    assert record["joints_visible"] == [False, True, True, False, True, False]
    assert record["joints_camera"][5][2] < 0 and record["joints_pixel"][5] is None
    _, mask, _ = frame_files(out, record)
    for (u, v), inside in zip(record["joints_pixel"][:5], [True, True, True, False, False]):
        if inside:
            assert mask[int(v), int(u)] == 255


def test_depth_at_each_vertex_is_its_distance_from_the_camera_plane(tmp_path):
    """The capsule's rest pose (frame 0 of its walk) is convex: every vertex facing the
    camera is seen, and the depth at its pixel is its camera-plane distance, within the
    change of depth across the pixel."""
    model = load_model("capsule")
    out, data = dataset_run(tmp_path, "capsule", size=(160, 120), frames=2)
    record = data["frames"][0]
    _, _, depth = frame_files(out, record)
    part, = model.parts
    to_cam = np.array(record["camera"]["world_to_camera"])
    camera = to_camera(part.vertices, to_cam)
    eye = -to_cam[:3, :3].T @ to_cam[:3, 3]
    normals = Poser(model).parts[0].rest_normals
    towards = eye - part.vertices
    facing = np.einsum("vk,vk->v", normals, towards) > 0.3 * np.linalg.norm(towards, axis=1)
    c = record["camera"]
    columns = np.floor(c["fx"] * camera[:, 0] / camera[:, 2] + c["cx"]).astype(int)[facing]
    rows = np.floor(c["fy"] * camera[:, 1] / camera[:, 2] + c["cy"]).astype(int)[facing]
    padded = np.pad(depth, 1)
    window = np.stack([padded[rows + 1 + di, columns + 1 + dj]
                       for di in (-1, 0, 1) for dj in (-1, 0, 1)])
    here = depth[rows, columns]
    slope = np.where(window > 0, np.abs(window - here), 0).max(axis=0)
    assert facing.sum() > 500 and (here > 0).all()
    assert (np.abs(here - camera[facing, 2]) <= slope + 1e-5 * here).all()


@pytest.mark.parametrize("scale, shift", [(1e-3, 0.0), (1e6, 1e9)])
def test_depth_is_in_the_models_units_at_any_scale(scale, shift):
    model = load_model("capsule")
    expected = first_frame(model).depth
    depth = first_frame(moved("capsule", scale, shift)).depth
    both = (depth > 0) & (expected > 0)
    assert ((depth > 0) != (expected > 0)).mean() < 0.005
    assert np.allclose(depth[both] / scale, expected[both], rtol=1e-5)


def test_other_nodes_of_the_scene_stay_out_of_depth_and_masks():
    """A floor (any mesh node the renderer does not own) shows in the image only."""
    import pyrender

    model = load_model("capsule")
    frame = first_frame(model, extras=Extras(depth=True))
    with Renderer(draw_parts(model, View(SIZE)), SIZE, "osmesa") as renderer:
        renderer.set_camera(frame.camera.pose)
        parts = rest_parts(model)
        renderer.render(parts)
        floor = pyrender.Mesh([pyrender.Primitive(
            positions=np.array([[-50, -0.5, -50], [50, -0.5, -50], [50, -0.5, 50],
                                [-50, -0.5, 50]], np.float32),
            indices=np.array([[0, 2, 1], [0, 3, 2]]))])
        renderer.scene.add(floor)
        image = renderer.render(parts)
        depth = renderer.depth()
    assert (image != frame.image).any(axis=2).mean() > 0.1
    assert np.array_equal(depth, frame.depth)


def test_the_mask_is_what_the_image_covers():
    """Without multisampling (OSMesa), the colour pass covers exactly the pixels that
    the depth pass does: the mask is the model's silhouette in the picture."""
    for name in ("capsule", "ogre"):
        frame = first_frame(load_model(name), size=(120, 90))
        drawn = (frame.image != 255).any(axis=2)
        assert np.array_equal(drawn, frame.depth > 0), name


def test_the_depth_pass_culls_as_the_image_does_and_ignores_texture_alpha(tmp_path):
    """A single-sided quad seen from behind is in neither the image nor the depth; seen
    double-sided, in both. A MASK material's cut-out texels count as surface."""
    from .test_gltf_materials import BACK, CHECKER, UV, quad_scene

    def frame(path):
        return first_frame(load_model(path), size=(96, 72), extras=Extras(depth=True))

    plain = {"pbrMetallicRoughness": {"metallicFactor": 0}}
    single = frame(quad_scene(tmp_path, plain, faces=BACK, name="single"))
    double = frame(quad_scene(tmp_path, {**plain, "doubleSided": True}, faces=BACK,
                              name="double"))
    assert not (single.depth > 0).any() and (single.image == 255).all()
    drawn = (double.image != 255).any(axis=2)
    assert drawn.mean() > 0.1 and np.array_equal(drawn, double.depth > 0)
    holes = CHECKER.copy()
    holes[0, :, 3] = 0
    masked = frame(quad_scene(tmp_path, {"alphaMode": "MASK", "pbrMetallicRoughness": {
        "baseColorTexture": {"index": 0}, "metallicFactor": 0}}, image=holes,
        extra_attributes={"TEXCOORD_0": UV}, name="masked"))
    opaque = frame(quad_scene(tmp_path, plain, name="opaque"))
    assert (masked.image != 255).any(axis=2).sum() < 0.7 * (masked.depth > 0).sum()
    assert np.array_equal(masked.depth > 0, opaque.depth > 0)
