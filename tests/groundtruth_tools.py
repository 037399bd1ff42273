"""What the ground-truth tests share: a shot's frames rendered with their triangle ids,
depth and surface samples, and independent references (bilinear warping, back-projected
depth)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from skinrender.annotations import intrinsics
from skinrender.groundtruth.flow import PoseWindow
from skinrender.groundtruth.surface import SurfaceTable, sample_surface
from skinrender.loading import load_model
from skinrender.looks import View, make_renderer
from skinrender.scene.single import play_shot, walk_shot
from skinrender.posing import Poser

from .conftest import CORPUS

FOX = CORPUS / "gltf" / "Fox.glb"


@dataclass
class Rendered:
    """One frame: its PosedParts, camera pose, image, triangle ids, depth, samples."""

    posed: list
    camera: np.ndarray
    image: np.ndarray
    ids: np.ndarray
    depth: np.ndarray
    samples: object


class Run:
    """A shot's frames on demand (any k, past either end too), one renderer."""

    def __init__(self, model, shot, size, backend="osmesa"):
        self.model, self.shot = model, shot
        self.poser = Poser(model)
        self.window = PoseWindow(self.poser, shot.clip, shot.timeline)
        self.cameras = shot.framed_cameras(self.poser)
        self.renderer = make_renderer(model, shot.view)
        self.table = SurfaceTable.of(self.renderer.parts, model)
        self.size = size

    def frame(self, k: int, view: int = 0) -> Rendered:
        posed = self.window.posed(k)
        camera = self.window.camera(self.cameras[view], k)
        self.renderer.set_camera(camera)
        image = self.renderer.render(posed)
        ids = self.renderer.triangles()
        depth = self.renderer.depth()
        return Rendered(posed, camera, image, ids, depth,
                        sample_surface(ids, self.table, posed, camera))

    def close(self):
        self.renderer.close()


def play_run(path, size=(160, 120), clip=0, orbit=False, backend="osmesa", **view) -> Run:
    model = load_model(path)
    shot = play_shot(model, model.clip(clip), View(size, backend, orbit=orbit, **view))
    return Run(model, shot, size, backend)


def walk_run(name, frames=12, size=(160, 120), orbit=False, **view) -> Run:
    model = load_model(name)
    shot = walk_shot(model, frames, 1.0, View(size, "osmesa", orbit=orbit, **view))
    return Run(model, shot, size)


def bilinear(image: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``image`` (H, W, ...) sampled at pixel coordinates (u, v) (the top-left pixel's
    centre at (0.5, 0.5)), bilinearly, clamped at the borders."""
    h, w = image.shape[:2]
    x = np.clip(u - 0.5, 0, w - 1)
    y = np.clip(v - 0.5, 0, h - 1)
    x0, y0 = np.floor(x).astype(int), np.floor(y).astype(int)
    x1, y1 = np.minimum(x0 + 1, w - 1), np.minimum(y0 + 1, h - 1)
    fx, fy = x - x0, y - y0
    if image.ndim == 3:
        fx, fy = fx[..., None], fy[..., None]
    image = image.astype(np.float64)
    return (image[y0, x0] * (1 - fx) * (1 - fy) + image[y0, x1] * fx * (1 - fy)
            + image[y1, x0] * (1 - fx) * fy + image[y1, x1] * fx * fy)


def all_four_covered(mask: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Whether all four pixels that bilinear sampling at (u, v) reads are in ``mask``."""
    h, w = mask.shape
    x, y = u - 0.5, v - 0.5
    x0, y0 = np.floor(x).astype(int), np.floor(y).astype(int)
    inside = (x0 >= 0) & (y0 >= 0) & (x0 + 1 < w) & (y0 + 1 < h)
    x0, y0 = np.clip(x0, 0, w - 2), np.clip(y0, 0, h - 2)
    return inside & mask[y0, x0] & mask[y0, x0 + 1] & mask[y0 + 1, x0] & mask[y0 + 1, x0 + 1]


def pixel_grid(shape):
    """(H, W) u and v of every pixel centre."""
    v, u = np.mgrid[0:shape[0], 0:shape[1]] + 0.5
    return u, v


def back_projected(depth: np.ndarray) -> np.ndarray:
    """(H, W) depth -> (H, W, 3) camera-space points through the pixel centres."""
    height, width = depth.shape
    fx, fy, cx, cy = intrinsics((width, height))
    u, v = pixel_grid(depth.shape)
    return np.stack([(u - cx) / fx * depth, (v - cy) / fy * depth, depth], axis=-1)
