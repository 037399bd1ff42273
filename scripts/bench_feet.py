"""The foot-locking rows of `make bench`: how much retargeted feet skate without foot
locking and with it, and what it costs.

The KayKit character of ../shared/corpus/gltf-motion as it is, and as a short and a tall
person (its shins and feet 0.75 and 1.3 times as long: only the skeleton changes), plays
the walks and the run of ../shared/corpus/bvh. Skating: the mean speed of the
character's ankle, in its leg lengths a second, over the frames (60 a second) where the
source's ankle is planted (slower than 0.4 of the source's legs a second, within 0.1 of
them of its floor), measured from world positions (tests/retarget_measures.py, which the
tests use). Pops: the largest acceleration of any leg joint (thigh, knee, ankle, toes)
with foot locking over the largest without it. No timing here: what foot locking costs
is in scripts/bench_retarget.py's rows (posing and set-up with and without it).

    python scripts/bench_feet.py
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
import skinrender  # noqa: E402,F401  (sets one BLAS thread before numpy loads)

CORPUS = ROOT.parent / "shared" / "corpus"
CHARACTER = CORPUS / "gltf-motion" / "manny_med_mod.gltf"
TAKES = {"cmu_131_01_max": "walk", "cmu_01_01_mb": "walk, jumps", "bandai1_run_normal_001": "run"}
PEOPLE = {"short": 0.75, "as it is": 1.0, "tall": 1.3}


def numbers() -> dict:
    """{take: {person: {...}}}, or {} without the corpus."""
    if not CHARACTER.exists():
        return {}
    import numpy as np

    from skinrender.loading import load_model
    from skinrender.retarget import motion_clip
    from tests.retarget_measures import accelerations, role_nodes, skating
    from tests.retarget_rigs import resized_legs

    character = load_model(CHARACTER)
    out = {}
    for take in TAKES:
        path = CORPUS / "bvh" / f"{take}.bvh"
        if not path.exists():
            continue
        source = load_model(path)
        _, match = motion_clip(character, source, foot_lock=False)
        roles = role_nodes(match)
        legs = [roles[f"{s}_{b}"][0] for s in ("left", "right")
                for b in ("thigh", "shin", "foot", "toe") if f"{s}_{b}" in roles]
        resized = [roles[f"{s}_{b}"][0] for s in ("left", "right") for b in ("shin", "foot")]
        times = np.arange(0.0, source.clips[0].duration, 1 / 60)
        out[take] = {}
        for person, factor in PEOPLE.items():
            model = resized_legs(character, resized, factor)
            unlocked, match = motion_clip(model, source, foot_lock=False)
            locked, _ = motion_clip(model, source)
            before = skating(model, source, unlocked, source.clips[0], match)
            after = skating(model, source, locked, source.clips[0], match)
            out[take][person] = {
                "before": before["mean"], "after": after["mean"], "planted": before["planted"],
                "contacts": sum(len(leg.contacts) for leg in locked.feet.legs),
                "pops": float(accelerations(model, locked, legs, times).max()
                              / accelerations(model, unlocked, legs, times).max())}
    return out


def table(results: dict) -> str:
    if not results:
        return "(foot locking: ../shared/corpus/gltf-motion is not here)"
    lines = ["| take on the KayKit character | legs | planted | contacts | skating without, "
             "legs/s | with | less | leg joints' top acceleration |",
             "|---|---|---|---|---|---|---|---|"]
    for take, people in results.items():
        for person, r in people.items():
            lines.append(f"| {take}.bvh ({TAKES[take]}) | {person} ({PEOPLE[person]:g}) | "
                         f"{100 * r['planted']:.0f} % | {r['contacts']} | {r['before']:.3f} | "
                         f"{r['after']:.4f} | {r['before'] / max(r['after'], 1e-12):.0f}x | "
                         f"{r['pops']:.2f}x |")
    lines += ["", "Skating: the character's ankle speed where the source's is planted (60 "
              "frames a second, in the character's leg lengths a second); planted: the "
              "share of frames so; top acceleration: of any leg joint, with foot locking over "
              "without."]
    return "\n".join(lines)


def main() -> None:
    print(table(numbers()))


if __name__ == "__main__":
    main()
