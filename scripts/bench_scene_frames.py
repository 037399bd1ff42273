"""The scenes' frames in `make bench` (scripts/bench_scene.py has the placement math's and
the cameras' rows): at 800x600, what a frame of a scene of 1, 2, 5 and
10 ogres costs (each character skinned once per frame; the issue's bound is 10x one
character's frame for 10), with the instances and annotations beside the image; and how
long a crowd of 15 takes to place (drawn and placed, models already loaded; the bound is
1 s). Also runs alone:

    python scripts/bench_scene_frames.py [--frames 6]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
import skinrender  # noqa: E402  (one BLAS thread before numpy loads)

from bench_common import SIZE, machine  # noqa: E402

COUNTS = (1, 2, 5, 10)
CORPUS = ROOT.parent / "shared" / "corpus"


def scene_of(count: int):
    """``count`` ogres in a row, 2 m apart, each at its own point of the walk."""
    return skinrender.Scene([{"model": "ogre", "position": [2.0 * k, 0.0],
                              "start": 0.1 * k} for k in range(count)])


def frame_ms(count: int, frames: int, extras: dict) -> float:
    """Milliseconds per frame of a scene of ``count`` ogres (iterated, nothing written;
    the first frame, which sets up the renderer, left out)."""
    with skinrender.render(scene_of(count), size=SIZE, frames=frames + 1, **extras) as run:
        iterator = iter(run)
        next(iterator)
        start = time.perf_counter()
        for _ in iterator:
            pass
        return 1000.0 * (time.perf_counter() - start) / frames


def placement_ms() -> float | None:
    """Milliseconds to draw and place a crowd of 15 (the corpus's manny and its BVH
    takes, loaded and retargeted beforehand), or None without the corpus or the
    placement math."""
    manny = CORPUS / "gltf-motion" / "manny_med_mod.gltf"
    if not manny.exists():
        return None
    try:
        from skinrender.scene import crowd  # noqa: F401
    except ImportError:
        return None
    from skinrender.api.scene import scene_loader
    from skinrender.scene.crowds import draw_crowd
    from skinrender.scene.spec import CrowdSpec, SceneSpec

    loader = scene_loader()
    spec = SceneSpec(crowd=CrowdSpec(15, (str(manny),), str(CORPUS / "bvh"), 2))
    draw_crowd(spec, loader)                   # loads and retargets, once
    start = time.perf_counter()
    draw_crowd(spec, loader)
    return 1000.0 * (time.perf_counter() - start)


def numbers(frames: int = 10, repeat: int = 3) -> dict:
    """The rows: each the best of ``repeat`` runs of ``frames`` frames, the scene sizes
    interleaved (so that a busy moment of the machine spoils one run, not one row)."""
    results = {"size": list(SIZE), "frames": frames, "machine": machine(), "frame_ms": {},
               "frame_ms_truth": {}}
    truth = {"instances": True, "annotations": True}
    for _ in range(repeat):
        for count in COUNTS:
            for key, extras in (("frame_ms", {}), ("frame_ms_truth", truth)):
                ms = frame_ms(count, frames, extras)
                results[key][count] = min(results[key].get(count, ms), ms)
    results["crowd_15_placement_ms"] = placement_ms()
    return results


def table(results: dict) -> str:
    one, one_truth = results["frame_ms"][1], results["frame_ms_truth"][1]
    rows = ["| characters | ms / frame | x one | with instances + annotations | x one |",
            "|---:|---:|---:|---:|---:|"]
    for count in COUNTS:
        ms, truth = results["frame_ms"][count], results["frame_ms_truth"][count]
        rows.append(f"| {count} | {ms:.1f} | {ms / one:.2f} | {truth:.1f} | "
                    f"{truth / one_truth:.2f} |")
    placed = results["crowd_15_placement_ms"]
    rows.append("")
    rows.append("crowd of 15 placed in " + ("(no corpus or placement math)" if placed is None
                                            else f"{placed:.0f} ms"))
    return "\n".join(rows)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=6)
    args = parser.parse_args()
    print(table(numbers(args.frames)))


if __name__ == "__main__":
    main()
