"""The people rows of `make bench` (--model human): loading its data in a fresh process
(target at most 2 s), building a new person from it (target at most 50 ms: a batch of
different people never loads the data again), and `pose --model human` end to end
against `pose --model ogre` (target at most 3x). Runs alone too:
python scripts/bench_human.py.
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
LOAD_TARGET_S, BUILD_TARGET_MS, POSE_TARGET_RATIO = 2.0, 50.0, 3.0

LOAD_SCRIPT = """
import time, sys
sys.path.insert(0, {root!r})
import skinrender
start = time.perf_counter()
from skinrender.people.data import load_data, load_rig
load_data(); load_rig("cmu_mb")
print(time.perf_counter() - start)
"""


def load_seconds(repeat: int) -> float:
    """The least time, in a fresh process each, of loading the data and the default rig
    (the imports of numpy and skinrender not counted: every command pays those)."""
    runs = []
    for _ in range(repeat):
        out = subprocess.run([sys.executable, "-c", LOAD_SCRIPT.format(root=str(ROOT))],
                             capture_output=True, text=True, check=True)
        runs.append(float(out.stdout.split()[-1]))
    return min(runs)


def build_times(people: int) -> list[float]:
    """Seconds to build each of ``people`` different people (random seeds), in this
    process, after a first one that loads the data."""
    sys.path.insert(0, str(ROOT))
    from skinrender.people.human_model import build_human
    from skinrender.people.spec import human_spec

    build_human(human_spec("random", None, 10_000))
    times = []
    for seed in range(people):
        start = time.perf_counter()
        build_human(human_spec("random", None, seed))
        times.append(time.perf_counter() - start)
    return times


def pose_seconds(model: str, tmp: Path, repeat: int) -> float:
    from bench_common import timed_process

    args = [sys.executable, "-m", "skinrender", "pose", "--model", model, str(tmp / "p.png")]
    return min(timed_process(args)[0] for _ in range(repeat))


def numbers(tmp: Path, quick: bool = False) -> dict:
    repeat = 2 if quick else 3
    builds = build_times(20 if quick else 100)
    human, ogre = pose_seconds("human", tmp, repeat), pose_seconds("ogre", tmp, repeat)
    return {"load_s": load_seconds(repeat), "build_ms_median": 1e3 * statistics.median(builds),
            "build_ms_max": 1e3 * max(builds), "people": len(builds),
            "pose_human_s": human, "pose_ogre_s": ogre, "pose_ratio": human / ogre}


def table(r: dict) -> str:
    rows = [("load the data and the cmu_mb rig (fresh process), s", f"{r['load_s']:.2f}",
             f"<= {LOAD_TARGET_S:g}"),
            (f"build a new person (median / max of {r['people']}), ms",
             f"{r['build_ms_median']:.1f} / {r['build_ms_max']:.1f}", f"<= {BUILD_TARGET_MS:g}"),
            ("`pose --model human` end to end, s", f"{r['pose_human_s']:.2f}", ""),
            ("`pose --model ogre` end to end, s", f"{r['pose_ogre_s']:.2f}", ""),
            ("human / ogre", f"{r['pose_ratio']:.2f}x", f"<= {POSE_TARGET_RATIO:g}x")]
    lines = ["| people (--model human) | measured | target |", "| --- | --- | --- |"]
    return "\n".join(lines + [f"| {a} | {b} | {c} |" for a, b, c in rows])


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    with tempfile.TemporaryDirectory() as tmp:
        print(table(numbers(Path(tmp), "--quick" in sys.argv)))
