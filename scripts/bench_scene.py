"""The scene rows of `make bench`: placing a crowd (issue 25 asks for 15 characters
within 1 s) and computing a scene camera for a long shot.

The crowd: a 10 s shot at 30 frames a second (300 frames); adults (footprint radius
0.5 m) and children (0.3 m), a third walking straight at 1 to 1.6 m/s in their own
directions, a third walking circles of 2 to 5 m, a third standing; placed in the default
area, in a tight square (many rejections; some seeds cannot place it) and in one too
small (mostly the time to say so); the median and the slowest of 7 runs, each from its
own seed, and how many of them placed the crowd. The cameras: every camera type for 100,000 frames (under an hour at 30 frames a
second), the track and its matrices.

    python scripts/bench_scene.py
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
import skinrender  # noqa: E402,F401  (sets one BLAS thread before numpy loads)

from bench_common import best_time, machine  # noqa: E402

FRAMES, FPS = 300, 30
CROWDS = [(15, None), (50, None), (15, 6.0), (15, 4.0)]   # (characters, square side or default)
CAMERA_FRAMES = 100_000


def crowd(count: int, rng) -> tuple:
    """(N,) radii and N (F, 2) paths of a plausible crowd."""
    import numpy as np

    t = np.arange(FRAMES) / FPS
    radii, paths = [], []
    for i in range(count):
        radii.append(0.3 if rng.random() < 0.2 else 0.5)
        kind = i % 3
        if kind == 0:
            speed, angle = rng.uniform(1.0, 1.6), rng.uniform(-np.pi, np.pi)
            paths.append(speed * t[:, None] * [np.sin(angle), np.cos(angle)])
        elif kind == 1:
            radius, speed = rng.uniform(2.0, 5.0), rng.uniform(1.0, 1.6)
            phase = speed * t / radius
            paths.append(np.stack([radius * (1 - np.cos(phase)), radius * np.sin(phase)], -1))
        else:
            paths.append(np.zeros((FRAMES, 2)))
    return np.array(radii), paths


def numbers(repeat: int = 3) -> dict:
    import numpy as np

    from skinrender.scene.cameras import camera_matrices, camera_path
    from skinrender.scene.crowd import CrowdError, place_crowd

    out = {"crowd": {}, "cameras": {}}
    for count, area in CROWDS:
        radii, paths = crowd(count, np.random.default_rng(count))
        seconds, placed = [], 0
        for seed in range(7):
            start = time.perf_counter()
            try:
                place_crowd(radii, paths, np.random.default_rng(seed), area=area)
                placed += 1
            except CrowdError:
                pass
            seconds.append(time.perf_counter() - start)
        label = f"{count} characters, " + (f"{area:g} m square" if area else "default area")
        out["crowd"][label] = {"median_s": float(np.median(seconds)),
                               "slowest_s": max(seconds), "placed": placed, "runs": 7}
    times = np.arange(CAMERA_FRAMES) / FPS
    hips = np.stack([1.2 * times, 0.95 + 0.04 * np.sin(4 * np.pi * times), 0.3 * times], -1)
    keys = [{"time": float(k), "eye": [np.sin(k), 1.5, 5 + np.cos(k)], "target": [0, 1, 0]}
            for k in range(0, int(times[-1]) + 1, 5)]
    for spec in ({"type": "fixed", "eye": [0, 1.5, 5], "target": [0, 1, 0]},
                 {"type": "orbit", "centre": [0, 1, 0], "radius": 5},
                 {"type": "follow", "character": 0},
                 {"type": "path", "keys": keys}):
        def run(spec=spec):
            camera_matrices(camera_path(spec, times, hips))
        out["cameras"][spec["type"]] = best_time(run, repeat)
    return out


def table(results: dict) -> str:
    lines = [f"| crowd placement ({FRAMES} frames) | median, s | slowest, s | placed |",
             "|---|---|---|---|"]
    lines += [f"| {label} | {r['median_s']:.3f} | {r['slowest_s']:.3f} | "
              f"{r['placed']} of {r['runs']} |" for label, r in results["crowd"].items()]
    lines += ["", f"| scene camera, {CAMERA_FRAMES:,} frames (track and matrices) | s |",
              "|---|---|"]
    lines += [f"| {kind} | {seconds:.3f} |" for kind, seconds in results["cameras"].items()]
    return "\n".join(lines)


if __name__ == "__main__":
    print(table(numbers()))
    print(f"\nMachine: {machine()}.")
