"""Normals: the shading normals the frame was lit with, in OpenCV camera coordinates,
facing the camera; against normals of the depth map, the vertex normals of a quad that
are not its plane's, a flat part's faces and a back face."""

from __future__ import annotations

import numpy as np
import pytest

from skinrender.annotations import intrinsics, world_to_camera
from skinrender.gltf import GltfBuilder
from skinrender.groundtruth.normals import normals_image
from skinrender.groundtruth.surface import SurfaceTable, sample_surface
from skinrender.loading import load_model
from skinrender.looks import View, draw_parts
from skinrender.rendering import Renderer

from .gltf_scenes import add_mesh, write
from .groundtruth_tools import FOX, back_projected, pixel_grid, play_run, walk_run
from .test_depth import first_frame, rest_parts

SIZE = (160, 120)


def depth_normals(depth: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(H, W, 3) unit normals of the back-projected depth map by central differences,
    facing the camera, and (H, W) where they are sound: the pixel and its four
    neighbours on the surface, with no jump in depth between them."""
    points = back_projected(depth)
    du = points[1:-1, 2:] - points[1:-1, :-2]
    dv = points[2:, 1:-1] - points[:-2, 1:-1]
    normals = np.cross(du, dv)
    normals /= np.maximum(np.linalg.norm(normals, axis=-1, keepdims=True), 1e-30)
    rays = points[1:-1, 1:-1]
    normals *= np.where(np.einsum("ijk,ijk->ij", normals, rays) > 0, -1.0, 1.0)[..., None]
    z = depth[1:-1, 1:-1]
    neighbours = [depth[1:-1, 2:], depth[1:-1, :-2], depth[2:, 1:-1], depth[:-2, 1:-1]]
    smooth = (z > 0) & np.all([(n > 0) & (np.abs(n - z) < 0.02 * z) for n in neighbours],
                              axis=0)
    out, sound = np.zeros((*depth.shape, 3)), np.zeros(depth.shape, dtype=bool)
    out[1:-1, 1:-1], sound[1:-1, 1:-1] = normals, smooth
    return out, sound


@pytest.mark.parametrize("name", ["ogre", "fish", "fox"])
def test_normals_agree_with_the_normals_of_the_depth_map(name):
    """Away from silhouettes and creases (the depth map's differences need a smooth
    neighbourhood), the shading normals and the depth map's agree: about 1 degree apart at
    the median (ogre 1.2, fish 1.1, Fox 0.9 at 160x120), over 15 degrees at a few
    percent of pixels (the Fox's flat faces meet at creases: 10 %)."""
    if name == "fox" and not FOX.exists():
        pytest.skip("no corpus Fox here")
    run = {"ogre": lambda: walk_run("ogre", frames=8, size=SIZE),
           "fish": lambda: play_run("fish", size=SIZE),
           "fox": lambda: play_run(FOX, size=SIZE, clip="Run")}[name]()
    try:
        frame = run.frame(3)
        normals = normals_image(frame.samples, run.table, frame.posed)
    finally:
        run.close()
    surface = frame.ids > 0
    assert normals.dtype == np.float32 and not normals[~surface].any()
    assert np.allclose(np.linalg.norm(normals[surface], axis=-1), 1.0, atol=1e-6)
    reference, sound = depth_normals(frame.depth)
    assert sound.sum() > 0.5 * surface.sum()
    cos = np.einsum("pk,pk->p", normals[sound], reference[sound])
    angles = np.degrees(np.arccos(np.clip(cos, -1, 1)))
    assert np.median(angles) < 2.5, np.median(angles)
    assert np.mean(angles < 15.0) > 0.85, np.mean(angles < 15.0)


def tilted_quad(tmp_path, faces, normals, double_sided=False):
    """A quad in z = 0 with the given vertex normals and a plain material."""
    b = GltfBuilder()
    b.json["materials"] = [{"pbrMetallicRoughness": {"metallicFactor": 0},
                            "doubleSided": double_sided}]
    quad = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    add_mesh(b, quad, faces, normals, material=0)
    b.json["nodes"] = [{"mesh": 0}]
    b.json["scenes"] = [{"nodes": [0]}]
    return write(b, tmp_path, f"quad{len(list(tmp_path.iterdir()))}"), quad


def quad_frame(path):
    model = load_model(path)
    frame = first_frame(model, size=(96, 72))
    with Renderer(draw_parts(model, View((96, 72))), (96, 72), "osmesa") as renderer:
        renderer.set_camera(frame.camera.pose)
        posed = rest_parts(model)
        renderer.render(posed)
        ids = renderer.triangles()
        table = SurfaceTable.of(renderer.parts, model)
    samples = sample_surface(ids, table, posed, frame.camera.pose)
    return frame, samples, normals_image(samples, table, posed)


def plane_hits(frame, shape) -> np.ndarray:
    """(H, W, 2) where each pixel centre's ray meets the plane z = 0 (world x, y)."""
    height, width = shape
    fx, fy, cx, cy = intrinsics((width, height))
    u, v = pixel_grid(shape)
    to_cam = world_to_camera(frame.camera.pose)
    rays = np.stack([(u - cx) / fx, (v - cy) / fy, np.ones_like(u)], axis=-1) @ to_cam[:3, :3]
    eye = -to_cam[:3, :3].T @ to_cam[:3, 3]
    t = -eye[2] / rays[..., 2]
    return (eye + t[..., None] * rays)[..., :2]


def test_the_normal_is_the_vertex_normals_blended_not_the_plane(tmp_path):
    """A flat quad whose vertex normals lean four ways: the normal at each pixel is theirs
    blended by where its centre's ray meets the quad (found here by plain plane algebra)
    and normalized, as the shader lit it, in camera coordinates."""
    leaning = np.array([[0.6, 0, 0.8], [0, 0.6, 0.8], [-0.6, 0, 0.8], [0, -0.6, 0.8]])
    path, quad = tilted_quad(tmp_path, [[0, 1, 2], [0, 2, 3]], leaning)
    frame, samples, normals = quad_frame(path)
    hits = plane_hits(frame, normals.shape[:2])
    x, y = hits[..., 0], hits[..., 1]
    lower = x >= y                      # triangle (0, 1, 2) below the diagonal
    weights = np.where(lower[..., None], np.stack([1 - x, x - y, y], -1),
                       np.stack([1 - y, x, y - x], -1))
    corners = np.where(lower[..., None, None], leaning[[0, 1, 2]], leaning[[0, 2, 3]])
    blended = np.einsum("ijk,ijkl->ijl", weights, corners)
    expected = blended / np.linalg.norm(blended, axis=-1, keepdims=True)
    expected = expected @ world_to_camera(frame.camera.pose)[:3, :3].T
    surface = normals.any(axis=-1)
    assert surface.mean() > 0.1
    assert np.abs(normals[surface] - expected[surface]).max() < 1e-5
    plane = world_to_camera(frame.camera.pose)[:3, 2]
    assert np.degrees(np.arccos(np.einsum("pk,k->p", normals[surface], plane))).max() > 20


def test_a_back_face_turns_its_normal_to_the_camera(tmp_path):
    """A double-sided quad seen from behind: pyrender lit it with its normal facing away;
    the normals here face the camera (n · ray <= 0), the plane's normal turned round."""
    path, _ = tilted_quad(tmp_path, [[0, 2, 1], [0, 3, 2]], [[0, 0, -1.0]] * 4,
                          double_sided=True)
    frame, samples, normals = quad_frame(path)
    surface = normals.any(axis=-1)
    assert surface.mean() > 0.1
    facing = world_to_camera(frame.camera.pose)[:3, :3] @ np.array([0, 0, 1.0])
    assert np.abs(normals[surface] - facing).max() < 1e-6
    assert (np.einsum("pk,pk->p", samples.rays, normals.reshape(-1, 3)[samples.pixels]) < 0).all()


def test_a_flat_part_has_its_faces_normals():
    """The Fox has no NORMAL: it is drawn flat, and each pixel's normal is its triangle's
    posed face normal, turned into camera coordinates."""
    if not FOX.exists():
        pytest.skip("no corpus Fox here")
    run = play_run(FOX, size=SIZE, clip="Run")
    try:
        frame = run.frame(5)
        normals = normals_image(frame.samples, run.table, frame.posed)
    finally:
        run.close()
    assert run.table.flat == (True,)
    faces = frame.posed[0].face_normals[frame.samples.triangles]
    expected = faces @ frame.samples.world_to_camera[:3, :3].T
    ours = normals.reshape(-1, 3)[frame.samples.pixels]
    assert np.abs(np.abs(np.einsum("pk,pk->p", ours, expected)) - 1).max() < 1e-6
