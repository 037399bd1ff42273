"""Run by tests/test_variation.py in processes of their own: a seeded run of the fish,
2 frames in 2 random views, over a folder of background images, with the key light
varied, and its flow, normals and parts; prints the SHA-256 of every array.

    python tests/variation_check.py SEED BACKGROUND_FOLDER
"""

from __future__ import annotations

import hashlib
import json
import sys

import numpy as np

from skinrender.groundtruth.flow import PoseWindow, flow_image
from skinrender.groundtruth.normals import normals_image
from skinrender.groundtruth.parts import default_parts
from skinrender.groundtruth.surface import SurfaceTable, sample_surface
from skinrender.loading import load_model
from skinrender.looks import View, make_renderer
from skinrender.scene.single import play_shot
from skinrender.posing import Poser
from skinrender.variation import BackgroundImages, random_views, varied
from skinrender.variation.views import directions

SIZE = (64, 48)


def run(seed: int, folder: str) -> dict:
    model = load_model("fish")
    views = random_views(seed, 2)
    shot = play_shot(model, model.clips[0], View(SIZE, "osmesa", directions=directions(views)))
    poser = Poser(model)
    cameras = shot.framed_cameras(poser)
    window = PoseWindow(poser, shot.clip, shot.timeline)
    backgrounds = BackgroundImages(folder)
    out = {"views": views}
    with make_renderer(model, shot.view) as renderer:
        table = SurfaceTable.of(renderer.parts, model)
        parts = default_parts(model)
        base = renderer.lighting
        for k in (0, 1):
            for v, camera in enumerate(cameras):
                renderer.set_lighting(varied(base, seed, v))
                file = backgrounds.choose(seed, k, v)
                renderer.set_background(backgrounds.image(file, renderer.render_size))
                pose = window.camera(camera, k)
                renderer.set_camera(pose)
                image = renderer.render(window.posed(k))
                samples = sample_surface(renderer.triangles(), table, window.posed(k), pose)
                arrays = [image, normals_image(samples, table, window.posed(k)),
                          parts.image(samples),
                          flow_image(samples, window.posed(k + 1), window.camera(camera, k + 1))]
                digest = hashlib.sha256(b"".join(np.ascontiguousarray(a).tobytes()
                                                 for a in arrays)).hexdigest()
                out[f"{k}/{v}"] = [file.name, digest]
    return out


if __name__ == "__main__":
    print(json.dumps(run(int(sys.argv[1]), sys.argv[2])))
