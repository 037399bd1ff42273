"""Run by the ground-truth tests in a process of its own (one OpenGL backend a process):
on BACKEND, whether the triangle pass covers the depth pass's pixels, how far the depth
of its barycentric points is from the depth pass, and how far a frame composited over a
background is from the same frame drawn by the GPU over that colour; prints JSON.

    python tests/groundtruth_backend_check.py BACKEND
"""

from __future__ import annotations

import json
import sys

import numpy as np

from skinrender.animation import LocalPose, Still, Timeline
from skinrender.scene.frames import Shot, shot_floor
from skinrender.groundtruth.surface import SurfaceTable, sample_surface
from skinrender.loading import load_model
from skinrender.looks import View, make_renderer
from skinrender.posing import Poser
from skinrender.rendering import choose_backend

SIZE = (96, 72)
COLOUR = (40, 90, 200)


def frame_of(name: str, backend: str, floor: bool = False, ssaa: int = 1):
    model = load_model(name)
    view = View(SIZE, backend, floor=floor, ssaa=ssaa)
    shot = Shot(model, Still(LocalPose.rest(model.skeleton)), Timeline.still(), view)
    poser = Poser(model)
    cameras = shot.framed_cameras(poser)
    pose = LocalPose.rest(model.skeleton)
    posed = poser.pose_frame(poser.world(pose), pose, 0)
    return model, view, shot, poser, cameras, posed


def coverage(name: str, backend: str) -> dict:
    model, view, _, _, cameras, posed = frame_of(name, backend)
    with make_renderer(model, view) as renderer:
        renderer.set_camera(cameras[0].pose(0.0))
        renderer.render(posed)
        ids, depth = renderer.triangles(), renderer.depth()
        table = SurfaceTable.of(renderer.parts, model)
    samples = sample_surface(ids, table, posed, cameras[0].pose(0.0))
    surface = depth > 0
    normals, rays = samples.face_normals, samples.rays
    cos = np.abs(np.einsum("pk,pk->p", normals, rays)) / np.linalg.norm(normals, axis=1) \
        / np.linalg.norm(rays, axis=1)
    square = samples.image(cos) > 0.05          # not seen edge-on (see the surface tests)
    error = np.abs(samples.depth_image()[square] - depth[square]) / depth[square]
    return {"same_pixels": bool(np.array_equal(ids > 0, surface)),
            "covered": int(surface.sum()), "depth_rtol": float(error.max())}


def composite_gap(name: str, backend: str, floor: bool, ssaa: int) -> dict:
    """Largest difference (0-255) between a frame over a uniform background image and
    the frame the GPU draws with that colour as its clear colour."""
    model, view, shot, poser, cameras, posed = frame_of(name, backend, floor, ssaa)
    floors = shot_floor(shot, poser, cameras) if floor else None
    pose = cameras[0].pose(0.0)
    with make_renderer(model, view, floors) as renderer:
        renderer.set_camera(pose)
        white = renderer.render(posed)
        width, height = renderer.render_size
        renderer.set_background(np.tile(np.array(COLOUR, np.uint8), (height, width, 1)))
        ours = renderer.render(posed)
        depth = renderer.depth()
    with make_renderer(model, view, floors) as renderer:
        renderer.scene.bg_color = [*(np.array(COLOUR) / 255.0), 1.0]
        renderer.set_camera(pose)
        gpu = renderer.render(posed)
    # The naive composite: the white frame where the model covers the pixel's centre.
    naive = np.where((depth > 0)[..., None], white, np.array(COLOUR, np.uint8))
    return {"max_gap": int(np.abs(ours.astype(int) - gpu).max()),
            "naive_gap": int(np.abs(naive.astype(int) - gpu).max())}


def check(backend: str) -> dict:
    return {"coverage": {name: coverage(name, backend) for name in ("capsule", "fish")},
            "composite": {f"{name} floor={floor} ssaa={ssaa}": composite_gap(name, backend,
                                                                           floor, ssaa)
                          for name, floor, ssaa in (("fish", False, 1), ("fish", True, 1),
                                                    ("capsule", False, 2))}}


def main() -> None:
    backend = sys.argv[1]
    choose_backend(backend)
    print(json.dumps(check(backend)))


if __name__ == "__main__":
    main()
