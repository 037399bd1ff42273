"""What the looks cost (part of `make bench`; `python scripts/bench.py --only looks` alone).

Per backend, in a process of its own (a process has one OpenGL platform): the ogre's walk
rendered in each look of LOOKS at 800x600, a renderer per look made as the walk makes it,
the looks taken in turn frame by frame, so that the machine's other load falls on all of
them alike; the median ms of a frame's upload + render + readback (+ downsampling) per
look. Then the same frames from EGL and OSMesa compared, look by look: the mean absolute
difference (0-255) and the share of pixels off by more than 16 in some channel; and the
OSMesa frames' GIF encoding time (the median ms a frame; a picture of more than 256
colours is median-cut quantized).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SIZE = (800, 600)
# (label, View fields); "grey" is the picture before colours, the floor and SSAA.
LOOKS = [("--material grey", {"material": "grey"}),
         ("default (own colours, three-point light)", {}),
         ("--ssaa 2", {"ssaa": 2}),
         ("--ssaa 3", {"ssaa": 3}),
         ("--floor", {"floor": True}),
         ("--floor --ssaa 2 (make demo)", {"floor": True, "ssaa": 2})]
BACKENDS = ("egl", "osmesa")
OFF_BY = 16


def render_looks(folder: str, backend: str, frames: int, out: str) -> None:
    """Child process: time every look on ``backend``; the frames go to ``out`` (.npz),
    the medians (ms) to stdout as JSON."""
    import numpy as np

    from skinrender.scene.frames import shot_floor
    from skinrender.loading import load_model
    from skinrender.looks import View, make_renderer
    from skinrender.scene.single import walk_shot
    from skinrender.posing import Poser

    model = load_model(folder)
    shots = [walk_shot(model, frames, 1.0, View(SIZE, backend, **fields))
             for _label, fields in LOOKS]
    poser = Poser(model)
    cameras = [shot.framed_camera(poser) for shot in shots]
    renderers = [make_renderer(model, shot.view, shot_floor(shot, poser, [camera])
                               if shot.view.floor else None)
                 for shot, camera in zip(shots, cameras)]
    times = shots[0].timeline.times()
    phases = shots[0].timeline.phases()
    spent = [[] for _ in LOOKS]
    images = [[] for _ in LOOKS]
    # The renderers end with the process (os._exit, below): closing one EGL renderer
    # terminates the display that all of them share, and pyrender's finalizers at exit
    # print errors.
    for k in range(-1, frames):          # frame -1 warms every renderer up
        pose = shots[0].clip.sample(model.skeleton, times[max(k, 0):max(k, 0) + 1])
        posed = poser.pose_frame(poser.world(pose), pose, 0)
        for look, (renderer, camera) in enumerate(zip(renderers, cameras)):
            start = time.perf_counter()
            renderer.set_camera(camera.pose(phases[max(k, 0)]))
            image = renderer.render(posed)
            if k >= 0:
                spent[look].append(time.perf_counter() - start)
                images[look].append(image)
    np.savez_compressed(out, *[np.stack(frames_) for frames_ in images])
    print(json.dumps([float(np.median(s)) * 1e3 for s in spent]), flush=True)


def look_numbers(folder: Path, frames: int = 10) -> dict:
    """{"looks": [label, ...], backend: [ms per look], "difference": [per look]}."""
    import numpy as np

    out = {"looks": [label for label, _ in LOOKS], "size": f"{SIZE[0]}x{SIZE[1]}",
           "frames": frames}
    with tempfile.TemporaryDirectory() as tmp:
        for backend in BACKENDS:
            npz = Path(tmp) / f"{backend}.npz"
            result = subprocess.run([sys.executable, __file__, str(folder), backend,
                                     str(frames), str(npz)], cwd=ROOT, capture_output=True,
                                    text=True, env={"PYOPENGL_PLATFORM": backend,
                                                    **_environment()})
            if result.returncode != 0:
                raise RuntimeError(f"looks on {backend} failed: {result.stderr}")
            out[backend] = json.loads(result.stdout.strip().splitlines()[-1])
        egl, osmesa = (np.load(Path(tmp) / f"{b}.npz") for b in BACKENDS)
        differences = []
        for look in range(len(LOOKS)):
            a = egl[f"arr_{look}"].astype(np.int16)
            b = osmesa[f"arr_{look}"].astype(np.int16)
            diff = np.abs(a - b)
            differences.append({"mean_abs": float(diff.mean()),
                                "share_off": float((diff.max(axis=-1) > OFF_BY).mean())})
        out["difference"] = differences
        out["gif_ms"] = [gif_ms(osmesa[f"arr_{look}"]) for look in range(len(LOOKS))]
    return out


def gif_ms(frames) -> float:
    """Median ms of GifFrameEncoder.encode over (N, H, W, 3) frames, in order."""
    import numpy as np

    from skinrender.output import GifFrameEncoder

    encoder = GifFrameEncoder()
    spent = []
    for frame in frames:
        start = time.perf_counter()
        encoder.encode(frame)
        spent.append(time.perf_counter() - start)
    return float(np.median(spent[1:])) * 1e3


def _environment() -> dict:
    return {k: v for k, v in os.environ.items() if k != "PYOPENGL_PLATFORM"}


def look_table(numbers: dict) -> str:
    """Markdown: per look, ms per frame on EGL and OSMesa and how far the two differ."""
    lines = [f"| look ({numbers['size']}, ogre walk) | EGL, ms/frame | OSMesa, ms/frame | "
             f"EGL vs OSMesa: mean abs diff (pixels off by > {OFF_BY}) | GIF encoding, "
             "ms/frame |",
             "|---|---|---|---|---|"]
    for i, label in enumerate(numbers["looks"]):
        d = numbers["difference"][i]
        lines.append(f"| {label} | {numbers['egl'][i]:.1f} | {numbers['osmesa'][i]:.1f} | "
                     f"{d['mean_abs']:.2f} ({100 * d['share_off']:.2f} %) | "
                     f"{numbers['gif_ms'][i]:.1f} |")
    return "\n".join(lines)


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    import skinrender  # noqa: F401  (one BLAS thread before numpy loads)

    render_looks(sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4])
    os._exit(0)
