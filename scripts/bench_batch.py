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
# A local Ray started and stopped as `batch --ray` does it, with nothing to run.
RAY_LIFE = """
import json, time
from skinrender.batch.ray_runner import RayRunner, ray_module
runner, ray = RayRunner(None, 2), ray_module()
start = time.perf_counter()
runner._connect(ray)
started = time.perf_counter()
runner._shutdown(ray)
print(json.dumps({"init_s": started - start, "shutdown_s": time.perf_counter() - started}))
"""


def job_seconds(report: Path) -> tuple[float, float]:
    """The mean time of the workers' first jobs (the first two lines: each of the two
    workers is given one to start with) and of the later ones, in a batch report."""
    seconds = [job["seconds"] for job in json.loads(report.read_text())["jobs"]]
    return sum(seconds[:2]) / 2, sum(seconds[2:]) / len(seconds[2:])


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
    ray = [*batch, "--ray", "--report", str(work / "ray.json")]
    batch = [*batch, "--report", str(work / "local.json")]
    life = [sys.executable, "-c", RAY_LIFE]
    if os.geteuid() == 0 and subprocess.run(["unshare", "-n", "true"],
                                            capture_output=True).returncode == 0:
        private = ["unshare", "-n", "sh", "-c", 'ip link set lo up && exec "$@"', "sh"]
        ray, life = [*private, *ray], [*private, *life]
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
    jobs = {"workers2": [], "ray_workers2": []}
    for _ in range(repeat):          # interleaved, so that the machine's load hits all alike
        for label, run in runs:
            start = time.perf_counter()
            run()
            times[label].append(time.perf_counter() - start)
        jobs["workers2"].append(job_seconds(work / "local.json"))
        jobs["ray_workers2"].append(job_seconds(work / "ray.json"))
    out.update({label: min(values) for label, values in times.items()})
    for label, values in jobs.items():   # those of the fastest run
        best = min(range(repeat), key=lambda k: times[f"{label}_s"][k])
        out[f"{label}_first_job_s"], out[f"{label}_later_job_s"] = values[best]
    lives = [json.loads(subprocess.run(life, capture_output=True, text=True, check=True)
                        .stdout.strip().splitlines()[-1]) for _ in range(repeat)]
    out["ray_init_s"] = min(life["init_s"] for life in lives)
    out["ray_shutdown_s"] = min(life["shutdown_s"] for life in lives)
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
        "", f"A job, first of its worker / later: {b['workers2_first_job_s']:.2f} / "
            f"{b['workers2_later_job_s']:.2f} s with --workers 2, "
            f"{b['ray_workers2_first_job_s']:.2f} / {b['ray_workers2_later_job_s']:.2f} s "
            f"on Ray. A local Ray with nothing to run: start {b['ray_init_s']:.2f} s, stop "
            f"{b['ray_shutdown_s']:.2f} s.",
        "", f"Load average before / after: {b['load_average_before']:.1f} / "
            f"{b['load_average_after']:.1f}."])
