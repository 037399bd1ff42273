"""The README's scene picture: one frame of a crowd beside its instance image (each
character in a colour of its own, nothing black).

    python scripts/scene_figure.py [--frame 2] [OUT.png]

Runs `skinrender scene --crowd 8 --models human,manny_med_mod.gltf --motions
../shared/corpus/bvh --seed 2 --floor --instances --frames 4 --size 400x300 --ssaa 2`
(people built by --model human, the corpus's mannequin and its BVH takes) into a
temporary folder, then reads the frame and its instances back.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from PIL import Image

ROOT = Path(__file__).resolve().parent.parent
CORPUS = ROOT.parent / "shared" / "corpus"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frame", type=int, default=2)
    parser.add_argument("out", nargs="?", default=str(ROOT / "docs" / "images" /
                                                      "scene_crowd.png"))
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run([sys.executable, "-m", "skinrender", "scene", "--crowd", "8",
                        "--models", "human," + str(CORPUS / "gltf-motion" / "manny_med_mod.gltf"),
                        "--motions", str(CORPUS / "bvh"), "--seed", "2", "--floor",
                        "--instances", "--frames", "4", "--size", "400x300", "--ssaa", "2",
                        "-q", f"{tmp}/"], check=True, cwd=ROOT)
        frame = np.asarray(Image.open(Path(tmp) / f"frame_{args.frame:04d}.png").convert("RGB"))
        instances = np.asarray(Image.open(Path(tmp) / f"frame_{args.frame:04d}_instances.png"))
    colours = np.random.default_rng(1).uniform(60, 255, (int(instances.max()) + 1, 3))
    colours[0] = 0
    picture = colours.astype(np.uint8)[instances]
    Image.fromarray(np.concatenate([frame, picture], axis=1)).save(args.out)


if __name__ == "__main__":
    main()
