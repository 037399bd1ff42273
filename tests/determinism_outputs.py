"""Write one small output of every kind into a folder, each by its command run in this
process (for test_determinism.py, which runs this twice in fresh processes and compares
the bytes).

    python tests/determinism_outputs.py OUT_FOLDER BACKEND [all|renders]

``renders``: only the outputs whose pixels come from OpenGL (for a second backend); the
encoders and writers are the same whatever drew the frames.
"""

from __future__ import annotations

import sys
from pathlib import Path

S = ["--size", "64x48"]
# --floor: the three-point lights (a directional key with its shadow, two point lights),
# the case where pyrender's order of binding lights matters.
RENDERS = [
    ("walk.gif", ["walk", "--model", "capsule", "--frames", "3", *S, "--floor", "-q"]),
    ("frames/", ["walk", "--model", "capsule", "--frames", "2", *S, "--floor", "-q"]),
    ("dataset/", ["walk", "--model", "capsule", "--frames", "2", *S, "--floor", "-q",
                  "--depth", "--mask", "--views", "2", "--annotations", "{out}/dataset.json"]),
    ("pose.png", ["pose", "--model", "capsule", "--pose", "2", *S, "--floor"]),
    ("compare.png", ["compare", "--model", "capsule", *S]),
]
OTHERS = [
    ("walk.mp4", ["walk", "--model", "capsule", "--frames", "3", *S, "--floor", "-q"]),
    ("walk.webm", ["walk", "--model", "capsule", "--frames", "3", *S, "--floor", "-q"]),
    ("pose.obj", ["pose", "--model", "capsule", "--t", "0.5"]),
    ("capsule.glb", ["export", "--model", "capsule", "--frames", "4"]),
    ("fish.gltf", ["export", "--model", "fish"]),
]


def main() -> None:
    out, backend, which = Path(sys.argv[1]), sys.argv[2], sys.argv[3]
    from skinrender.cli import main as cli

    out.mkdir(parents=True, exist_ok=True)
    for name, args in RENDERS + (OTHERS if which == "all" else []):
        args = [a.format(out=out) for a in args]
        if args[0] != "export" and not name.endswith(".obj"):
            args += ["--backend", backend]
        cli.main([*args, str(out / name) + ("/" if name.endswith("/") else "")],
                 prog_name="skinrender", standalone_mode=False)


if __name__ == "__main__":
    main()
