"""The retargeting rows of `make bench`: what playing another file's motion costs a frame.

The KayKit character of ../shared/corpus/gltf-motion, at 800x600 in the default look,
plays (a) its rig's animation-only file (Running_A, bound by name: plain keyframes, no
retargeting) and (b) each BVH take of ../shared/corpus/bvh, retargeted. For each:
the posing of a frame (sampling the clip and forward kinematics, timed on batches of 64
frames as the frame loop runs them, per frame), the whole frame (posing, skinning,
upload, render and readback: `render_frames` over 60 frames after a first one, wall
time per frame), and the set-up (`motion_clip`: matching, the rest alignment, the
bending axes and the ground, once per run), each with foot locking (the default) and
without it (`foot_lock=False`, `--no-foot-lock`). What retargeting adds to a frame is the
posing difference over the same frame without it (the take's whole frame less that
difference): the render does not depend on how the pose was made, only on what the
camera frames, which differs from take to take.

    python scripts/bench_retarget.py [--quick]
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
import skinrender  # noqa: E402,F401  (sets one BLAS thread before numpy loads)

from bench_common import best_time  # noqa: E402

CORPUS = ROOT.parent / "shared" / "corpus"
CHARACTER = CORPUS / "gltf-motion" / "manny_med_mod.gltf"
ANIMATIONS = CORPUS / "gltf-motion" / "Med_MovementBasic.glb"
TAKES = ("cmu_01_01_mb", "cmu_05_20_daz", "cmu_131_01_max", "threejs_pirouette",
         "bandai1_run_normal_001")
SIZE = (800, 600)
BATCH = 64


def posing_ms(model, clip, repeat: int) -> float:
    """Sampling and forward kinematics of a batch of BATCH frames, per frame."""
    import numpy as np

    from skinrender.posing import Poser

    poser = Poser(model)
    times = np.linspace(0.0, clip.duration, BATCH)
    return best_time(lambda: poser.world(clip.sample(model.skeleton, times)), repeat) / BATCH * 1e3


def frame_ms(model, clip, frames: int) -> float:
    """Wall time per frame of the frame loop (posing to readback), the first frame left
    out (it compiles shaders and uploads textures)."""
    from skinrender.animation import Timeline
    from skinrender.scene.frames import Shot, render_frames
    from skinrender.looks import View

    shot = Shot(model, clip, Timeline(frames + 1, clip.duration / (frames + 1), clip.duration),
                View(SIZE))
    loop = render_frames(shot)
    try:
        next(loop)
        start = time.perf_counter()
        count = sum(1 for _ in loop)
        return (time.perf_counter() - start) / count * 1e3
    finally:
        loop.close()


def numbers(quick: bool = False) -> dict:
    """{"plain": {...}, "takes": {take: {...}}}, or {} without the corpus."""
    if not CHARACTER.exists() or not ANIMATIONS.exists():
        return {}
    from skinrender.loading import load_model
    from skinrender.retarget import motion_clip

    repeat, frames = (5, 20) if quick else (20, 60)
    character = load_model(CHARACTER)
    plain, _ = motion_clip(character, load_model(ANIMATIONS), "Rig_Medium|Running_A")
    out = {"plain": {"posing_ms": posing_ms(character, plain, repeat),
                     "frame_ms": frame_ms(character, plain, frames)}, "takes": {}}
    for take in TAKES:
        path = CORPUS / "bvh" / f"{take}.bvh"
        if not path.exists():
            continue
        source = load_model(path)
        start = time.perf_counter()
        unlocked, _ = motion_clip(character, source, foot_lock=False)
        middle = time.perf_counter()
        clip, _ = motion_clip(character, source)
        end = time.perf_counter()
        out["takes"][take] = {"frames": len(source.clips[0].channels[0].times),
                              "setup_s": end - middle, "unlocked_setup_s": middle - start,
                              "posing_ms": posing_ms(character, clip, repeat),
                              "unlocked_posing_ms": posing_ms(character, unlocked, repeat),
                              "frame_ms": frame_ms(character, clip, frames)}
    return out


def table(results: dict) -> str:
    if not results:
        return "(retargeting: ../shared/corpus/gltf-motion is not here)"
    plain = results["plain"]
    lines = ["| KayKit character, 800x600 | frames | set-up, s (no foot lock) | posing, "
             "ms/frame (no foot lock) | whole frame, ms | retargeting adds to a frame |",
             "|---|---|---|---|---|---|",
             f"| Running_A bound by name (no retargeting) | | | {plain['posing_ms']:.3f} | "
             f"{plain['frame_ms']:.1f} | |"]
    for take, r in results["takes"].items():
        extra = r["posing_ms"] - plain["posing_ms"]
        added = extra / (r["frame_ms"] - extra)
        lines.append(f"| {take}.bvh retargeted | {r['frames']} | {r['setup_s']:.2f} "
                     f"({r['unlocked_setup_s']:.2f}) | {r['posing_ms']:.3f} "
                     f"({r['unlocked_posing_ms']:.3f}) | {r['frame_ms']:.1f} | "
                     f"{100 * added:.2f} % |")
    lines += ["", "Posing: sampling and forward kinematics on batches of 64 frames, per frame "
              "(foot locking included, and in brackets without it); "
              "whole frame: the frame loop (posing, skinning, upload, render, readback) over "
              "60 frames (the takes' frames differ in what the camera frames: a take that "
              "travels far draws a smaller character); what retargeting adds: the posing "
              "difference over the same frame without it."]
    return "\n".join(lines)


def main() -> None:
    import argparse

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats and frames")
    args = parser.parse_args()
    print(table(numbers(args.quick)))


if __name__ == "__main__":
    main()
