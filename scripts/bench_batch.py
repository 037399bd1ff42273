"""The batch rows of `make bench`: 8 ogre walks as separate commands, as one batch with
--workers 2, and as the same batch on a local Ray."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

from bench_common import timed_process

BATCH_JOBS, BATCH_FRAMES, BATCH_SIZE = 8, 30, "400x300"

def batch_runs(folder: Path, tmp: Path, repeat: int) -> dict:
    """8 walks of the ogre: separate `walk` commands, one batch with 2 workers, and the
    same batch as Ray actors on a new local Ray (in a private network namespace where
    one can be made, so that Ray's traffic stays on loopback; token authentication off,
    so that it writes no token into the home folder)."""
    work = tmp / "batch"
    work.mkdir(exist_ok=True)
    options = ["--model", str(folder), "--frames", str(BATCH_FRAMES), "--size", BATCH_SIZE]
    manifest = work / "m.jsonl"
    manifest.write_text("".join(json.dumps({"command": "walk", "model": str(folder),
                                            "frames": BATCH_FRAMES, "size": BATCH_SIZE,
                                            "out": f"w{k}.gif"}) + "\n"
                                for k in range(BATCH_JOBS)))
    command = [sys.executable, "-m", "skinrender"]
    batch = [*command, "batch", str(manifest), "--force", "-q", "--workers", "2"]
    ray = [*batch, "--ray"]
    if os.geteuid() == 0 and subprocess.run(["unshare", "-n", "true"],
                                            capture_output=True).returncode == 0:
        ray = ["unshare", "-n", "sh", "-c", 'ip link set lo up && exec "$@"', "sh", *ray]
    os.environ["RAY_AUTH_MODE"] = "disabled"
    os.environ["RAY_TMPDIR"] = str(work)          # the local Rays' session files go too

    def separate() -> None:
        for k in range(BATCH_JOBS):
            timed_process([*command, "walk", *options, "-q", str(work / f"s{k}.gif")])

    out = {"jobs": BATCH_JOBS, "frames": BATCH_FRAMES, "size": BATCH_SIZE,
           "load_average_before": os.getloadavg()[0]}
    runs = (("separate_s", separate), ("workers2_s", lambda: timed_process(batch)),
            ("ray_workers2_s", lambda: timed_process(ray)))
    times = {label: [] for label, _ in runs}
    for _ in range(repeat):          # interleaved, so that the machine's load hits all alike
        for label, run in runs:
            start = time.perf_counter()
            run()
            times[label].append(time.perf_counter() - start)
    out.update({label: min(values) for label, values in times.items()})
    out["load_average_after"] = os.getloadavg()[0]
    out["batch_speedup"] = out["separate_s"] / out["workers2_s"]
    out["ray_vs_workers2"] = out["ray_workers2_s"] / out["workers2_s"]
    return out


def batch_table(b: dict) -> str:
    what = f"{b['jobs']} ogre walks ({b['frames']} frames at {b['size']})"
    return "\n".join([
        f"| {what} | s | |", "|---|---|---|",
        f"| {b['jobs']} separate `walk` commands | {b['separate_s']:.1f} | |",
        f"| `batch --workers 2` | {b['workers2_s']:.1f} | x{b['batch_speedup']:.2f} the speed |",
        f"| `batch --ray --workers 2` (local Ray) | {b['ray_workers2_s']:.1f} | "
        f"x{b['ray_vs_workers2']:.2f} of --workers 2 |",
        "", f"Load average before / after: {b['load_average_before']:.1f} / "
            f"{b['load_average_after']:.1f}."])
