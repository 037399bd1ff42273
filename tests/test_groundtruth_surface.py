"""The triangle pass and the surface samples read from it, against the depth pass and
against rays cast on the CPU: the same pixels, the triangle each ray meets first, the
same depth."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from skinrender.groundtruth.surface import SurfaceTable, sample_surface
from skinrender.loading import load_model
from skinrender.looks import View, draw_parts
from skinrender.rendering import Renderer, egl_available, osmesa_available
from skinrender.rendering.triangles import triangle_offsets

from .conftest import ROOT
from .dataset_tools import pixel_rays, ray_hits, write_folder
from .groundtruth_backend_check import check
from .groundtruth_tools import FOX, play_run, walk_run
from .test_depth import DEPTH_RTOL, SIZE, cv_record, first_frame, near_an_edge, rest_parts, shapes


def test_triangle_offsets_number_the_parts_in_turn():
    assert triangle_offsets([3, 0, 5, 2]).tolist() == [0, 3, 3, 8]
    assert triangle_offsets([]).tolist() == []


def test_each_pixel_holds_the_triangle_its_centre_ray_meets_first(tmp_path):
    """An octahedron and two triangles through and in front of it: away from edges, the
    pass's triangle at each pixel is the first one the CPU ray through its centre hits,
    and the samples' depth is that hit's, to the depth pass's precision."""
    vertices, faces = shapes()
    model = load_model(write_folder(tmp_path / "shapes", vertices, faces))
    frame = first_frame(model)
    with Renderer(draw_parts(model, View(SIZE)), SIZE, "osmesa") as renderer:
        renderer.set_camera(frame.camera.pose)
        posed = rest_parts(model)
        renderer.render(posed)
        ids = renderer.triangles()
        table = SurfaceTable.of(renderer.parts, model)
    record = cv_record(frame, SIZE)
    origin, directions = pixel_rays(record, SIZE)
    hits, _ = ray_hits(origin, directions, vertices, faces)
    nearest = np.where(np.isfinite(hits.min(axis=1)), hits.argmin(axis=1) + 1, 0)
    sure = ~near_an_edge(record, vertices, faces, SIZE).reshape(-1)
    assert 0.1 < (nearest > 0).mean() < 0.8
    assert len(np.unique(nearest[sure])) >= 6          # several triangles, the far ones too
    assert np.array_equal(ids.reshape(-1)[sure], nearest[sure])
    samples = sample_surface(ids, table, posed, frame.camera.pose)
    expected = hits.min(axis=1).reshape(SIZE[1], SIZE[0])
    both = (ids > 0) & sure.reshape(ids.shape)
    assert np.allclose(samples.depth_image()[both], expected[both], rtol=DEPTH_RTOL, atol=0)
    assert np.allclose(samples.weights.sum(axis=1), 1.0)
    points = np.einsum("pk,pkj->pj", samples.weights,
                       np.asarray(vertices)[faces[samples.triangles]])
    assert np.allclose(points @ np.array(record["camera"]["world_to_camera"])[:3, :3].T
                       + np.array(record["camera"]["world_to_camera"])[:3, 3],
                       samples.points, atol=1e-9)


@pytest.fixture(scope="module")
def runs():
    made = {"ogre": walk_run("ogre", frames=8), "fish": play_run("fish")}
    if FOX.exists():
        made["fox"] = play_run(FOX, clip="Run", orbit=True)
    yield made
    for run in made.values():
        run.close()


@pytest.mark.parametrize("name", ["ogre", "fish", "fox"])
def test_the_triangle_pass_covers_the_depth_pass_and_its_points_have_its_depth(runs, name):
    """Every pixel the depth pass covers, and no other, holds a triangle; the point on it
    through the pixel's centre has the depth pass's depth (24 bits, linearized), except
    on triangles seen nearly edge-on, where the GPU's float32 corners move the plane by
    their rounding over the cosine (within 1e-4 there)."""
    if name not in runs:
        pytest.skip("no corpus Fox here")
    for k in (0, 3):
        frame = runs[name].frame(k)
        surface = frame.depth > 0
        assert surface.mean() > 0.05
        assert np.array_equal(frame.ids > 0, surface)
        ours = frame.samples.depth_image()
        normals, rays = frame.samples.face_normals, frame.samples.rays
        cos = np.abs(np.einsum("pk,pk->p", normals, rays)) / np.linalg.norm(normals, axis=1) \
            / np.linalg.norm(rays, axis=1)
        square = frame.samples.image(cos) > 0.05
        assert (surface & ~square).mean() < 0.01 * surface.mean()
        assert np.allclose(ours[square], frame.depth[square], rtol=DEPTH_RTOL, atol=0)
        assert np.allclose(ours[surface], frame.depth[surface], rtol=1e-4, atol=0)
        # Pixel centres lie in (or, by the rasterizer's rounding, a hair outside) their
        # triangles.
        assert frame.samples.weights.min() > -0.01 and frame.samples.weights.max() < 1.01


def test_the_triangle_pass_culls_as_the_colour_pass_does(tmp_path):
    """A single-sided quad seen from behind covers nothing; double-sided, its pixels."""
    from .test_gltf_materials import BACK, quad_scene

    plain = {"pbrMetallicRoughness": {"metallicFactor": 0}}
    for material, drawn in ((plain, False), ({**plain, "doubleSided": True}, True)):
        model = load_model(quad_scene(tmp_path, material, faces=BACK, name=f"q{drawn}"))
        frame = first_frame(model, size=(96, 72))
        with Renderer(draw_parts(model, View((96, 72))), (96, 72), "osmesa") as renderer:
            renderer.set_camera(frame.camera.pose)
            renderer.render(rest_parts(model))
            ids = renderer.triangles()
        assert (ids > 0).any() == drawn
        assert np.array_equal(ids > 0, frame.depth > 0)


# EGL's case runs in a process of its own (one OpenGL platform a process): its start-up
# and imports are most of its seconds.
@pytest.mark.parametrize("backend", ["osmesa", pytest.param("egl", marks=pytest.mark.slow)])
def test_both_backends_cover_the_same_pixels_and_composite_as_the_gpu_blends(backend):
    """On each backend (one a process): the triangle pass (an R32UI attachment) covers
    the depth pass's pixels with its depth (triangles seen edge-on aside); a frame over a background image of one
    colour is, to one level, the frame the GPU draws with that colour as its clear colour
    (EGL's multisampled edges, the floor's fade and 2x2 supersampling included), which
    pasting the frame over the image by the mask is not."""
    if not (osmesa_available() if backend == "osmesa" else egl_available()):
        pytest.skip(f"no {backend} here")
    if backend == "osmesa":          # this process's own
        found = check(backend)
    else:
        proc = subprocess.run([sys.executable, str(ROOT / "tests" / "groundtruth_backend_check.py"),
                               backend], cwd=ROOT, capture_output=True, text=True, timeout=120)
        assert proc.returncode == 0, proc.stderr
        found = json.loads(proc.stdout)
    for name, result in found["coverage"].items():
        assert result["same_pixels"] and result["covered"] > 500, (name, result)
        assert result["depth_rtol"] < DEPTH_RTOL, (name, result)
    for case, result in found["composite"].items():
        assert result["max_gap"] <= 1, (case, result)
    naive = [result["naive_gap"] for result in found["composite"].values()]
    assert min(naive[1:]) > 50 and (backend == "osmesa" or naive[0] > 50), found
