"""The README's people picture: six people drawn from Anny's population by `--body random`
with seeds 1 to 6, side by side at rest on one floor, through one fixed camera (so that
their statures compare), and their drawn parameters printed.

    python scripts/people_figure.py [OUT.png]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from PIL import Image

import skinrender

ROOT = Path(__file__).resolve().parent.parent
SEEDS = (1, 2, 3, 4, 5, 6)
SPACING = 0.75          # metres between neighbours


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", nargs="?", default=str(ROOT / "docs" / "images" /
                                                      "people.png"))
    args = parser.parse_args()
    people = [skinrender.load("human", body="random", seed=s) for s in SEEDS]
    offset = SPACING * (len(people) - 1) / 2
    characters = [{"model": person, "position": [SPACING * k - offset, 0.0], "heading": 0}
                  for k, person in enumerate(people)]
    camera = {"type": "fixed", "eye": [0.0, 0.4, 5.6], "target": [0.0, 0.05, 0.0],
              "fov": 30}
    scene = skinrender.Scene(characters, camera=camera)
    frame = next(iter(skinrender.render(scene, size=(900, 400), floor=True, ssaa=2)))
    Image.fromarray(np.asarray(frame.image)).save(args.out, optimize=True)
    for seed, person in zip(SEEDS, people):
        body = person.annotations["body"]
        print(f"seed {seed}: age {body['age_years']:.0f} years, stature "
              f"{body['stature']:.2f} m, mass {body['mass']:.0f} kg")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
