"""Run by tests/test_batch_contexts.py in a process of its own (one OpenGL backend a
process): renders of a kept context, job after job at changing sizes and models, against
fresh contexts; prints JSON.

    python tests/batch_contexts_check.py BACKEND JOBS
"""

from __future__ import annotations

import json
import sys

import numpy as np

from skinrender.looks import View
from skinrender.loading import load_model
from skinrender.scene.single import bind_pose_shot, render_still
from skinrender.rendering import choose_backend, contexts

SIZES = [(64, 48), (96, 72), (80, 60)]
MODELS = ["capsule", "fish"]          # the fish is textured: its texture goes too


def rss_mb() -> float:
    with open("/proc/self/status") as status:
        for line in status:
            if line.startswith("VmRSS"):
                return int(line.split()[1]) / 1024
    raise RuntimeError("no VmRSS")


def main(backend: str, jobs: int) -> None:
    choose_backend(backend)
    models = {name: load_model(name) for name in MODELS}

    def still(k: int) -> np.ndarray:
        name, size = MODELS[k % 2], SIZES[k % 3]
        return render_still(bind_pose_shot(models[name], View(size=size, backend=backend)))

    fresh = {k: still(k) for k in range(6)}       # every (model, size) pair, own contexts
    contexts.keep()
    differing, rss = [], {}
    for k in range(jobs):
        if not np.array_equal(still(k), fresh[k % 6]):
            differing.append(k)
        if k + 1 in (10, jobs):
            rss[k + 1] = rss_mb()
    print(json.dumps({"differing": differing, "rss_mb": rss}))


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]))
