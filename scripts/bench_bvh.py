"""The BVH rows of `make bench`: loading a 10,000-frame, 60-joint take (written here, target
at most 0.3 s) and the corpus's CMU take, split into reading the file and building the
model (the bones and the clip). Runs alone too: python scripts/bench_bvh.py.

Times are in-process, the best of several loads after a first one (which pays the
imports), as `play` and the others load a model once the command has started.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CMU = ROOT.parent / "shared" / "corpus" / "bvh" / "cmu_01_01_mb.bvh"
FRAMES, JOINTS = 10_000, 60
TARGET_S = 0.3


def write_take(path: Path, frames: int = FRAMES, joints: int = JOINTS) -> Path:
    """A skeleton of ``joints`` joints in five chains under a root (6 channels on the
    root, 3 on the others, ZXY) and ``frames`` rows of angles to 4 decimals."""
    import numpy as np

    lines = ["HIERARCHY", "ROOT j0", "{", "\tOFFSET 0 0 0",
             "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation"]
    per_chain, made = -(-(joints - 1) // 5), 1
    for chain in range(5):
        depth = 0
        while depth < per_chain and made < joints:
            tab = "\t" * (depth + 1)
            lines += [f"{tab}JOINT j{made}", tab + "{", f"{tab}\tOFFSET {chain - 2} 1 0.1",
                      f"{tab}\tCHANNELS 3 Zrotation Xrotation Yrotation"]
            made, depth = made + 1, depth + 1
        tab = "\t" * (depth + 1)
        lines += [tab + "End Site", tab + "{", tab + "\tOFFSET 0 1 0", tab + "}"]
        lines += ["\t" * d + "}" for d in range(depth, 0, -1)]
    lines += ["}", "MOTION", f"Frames: {frames}", "Frame Time: .0083333"]
    values = np.random.default_rng(0).uniform(-180, 180, (frames, 6 + 3 * (joints - 1)))
    row = " ".join(["%.4f"] * values.shape[1])
    lines += [row % tuple(v) for v in values.tolist()]
    path.write_text("\n".join(lines) + "\n")
    return path


def best(fn, repeat: int) -> tuple[float, float]:
    """The least wall time and the least CPU time of this process over ``repeat`` calls
    (on a busy machine the wall time also counts waiting for a core)."""
    fn()
    wall, cpu = [], []
    for _ in range(repeat):
        start, start_cpu = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
    return min(wall), min(cpu)


def load_numbers(path: Path, repeat: int) -> dict:
    from skinrender.formats.bvh_model import model_from_bvh
    from skinrender.formats.bvh import read_bvh
    from skinrender.loading import load_model

    bvh = read_bvh(path)
    return {"file": str(path), "frames": bvh.frame_count, "joints": len(bvh.names),
            "channels": int(bvh.motion.shape[1]), "megabytes": path.stat().st_size / 1e6,
            **timed("read", lambda: read_bvh(path), repeat),
            **timed("model", lambda: model_from_bvh(bvh, str(path), path.stem), repeat),
            **timed("load", lambda: load_model(path), repeat), "load_average": load_average()}


def timed(name: str, fn, repeat: int) -> dict:
    wall, cpu = best(fn, repeat)
    return {f"{name}_s": wall, f"{name}_cpu_s": cpu}


def load_average() -> float | None:
    try:
        import os

        return os.getloadavg()[0]
    except OSError:
        return None


def numbers(tmp: Path, repeat: int = 5) -> dict:
    results = {"take": load_numbers(write_take(tmp / "take_10000x60.bvh"), repeat)}
    if CMU.exists():
        results["cmu_01_01"] = load_numbers(CMU, repeat)
    return results


def table(results: dict) -> str:
    columns = [("10,000 frames x 60 joints (written here)", results["take"])]
    if "cmu_01_01" in results:
        columns.append(("CMU 01_01 (corpus)", results["cmu_01_01"]))
    rows = [("frames x joints (channels)", lambda r: f"{r['frames']} x {r['joints']} "
             f"({r['channels']})"),
            ("file, MB", lambda r: f"{r['megabytes']:.1f}"),
            ("read the file, s wall (CPU)", lambda r: f"{r['read_s']:.3f} ({r['read_cpu_s']:.3f})"),
            ("build the model (bones, clip), s wall (CPU)",
             lambda r: f"{r['model_s']:.3f} ({r['model_cpu_s']:.3f})"),
            ("load_model, s wall (CPU)", lambda r: f"{r['load_s']:.3f} ({r['load_cpu_s']:.3f})")]
    lines = ["| BVH load | " + " | ".join(name for name, _ in columns) + " |",
             "|---|" + "---|" * len(columns)]
    lines += [f"| {label} | " + " | ".join(cell(r) for _, r in columns) + " |"
              for label, cell in rows]
    take = results["take"]
    verdict = "met" if take["load_s"] <= TARGET_S else "not met"
    lines.append(f"\nThe 10,000 x 60 take loads in {take['load_s']:.3f} s, {take['load_cpu_s']:.3f} s "
                 f"of CPU (target: at most {TARGET_S} s: {verdict}; load average "
                 f"{take['load_average']:.1f} on this machine's cores during the run).")
    return "\n".join(lines)


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    with tempfile.TemporaryDirectory() as folder:
        print(table(numbers(Path(folder))))
