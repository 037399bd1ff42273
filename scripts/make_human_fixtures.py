"""Make tests/fixtures/anny_reference.npz: Anny's own rest bodies, made by the anny
package itself, for tests/test_human.py to compare skinrender's numpy reading with.

Run it in an environment with torch and anny==0.6.2 (never skinrender's own):

    ANNY_CACHE_DIR=/tmp/anny-cache /work/torchvenv/bin/python scripts/make_human_fixtures.py

For each body (six phenotype sets) and each rig it keeps, in Anny's frame (z up,
facing -y, metres): every 7th rest vertex of ``Anny(rig=..., topology="makehuman")``,
every bone head (the rest joints) with the bone names (default_no_toes: Anny has no
preset for it, so its rig file is given to Anny as a RigConfig), the skinning weights of the kept
vertices for the cmu_mb rig, and Anny's anthropometry (height, mass, bmi) of the same
body on its triangulated ``anny`` topology, as ``anny.anthropometry.Anthropometry``
measures it.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import torch

import anny
from anny.anthropometry import Anthropometry
from anny.models.model_data import RigConfig

OUT = Path(__file__).resolve().parent.parent / "tests" / "fixtures" / "anny_reference.npz"
LABELS = ("gender", "age", "muscle", "weight", "height", "proportions")
BODIES = (
    (0.5, 0.5, 0.5, 0.5, 0.5, 0.5),
    (0.0, 0.7, 1.0, 0.2, 0.9, 0.1),
    (1.0, 0.25, 0.0, 1.0, 0.0, 1.0),
    (0.3, 0.0, 0.6, 0.8, 0.4, 0.7),
    (0.8, 1.0, 0.35, 0.05, 0.75, 0.5),
    (0.123, 0.456, 0.789, 0.321, 0.654, 0.987),
)
# skinrender's --rig -> the rig Anny takes for the same MakeHuman rig: a preset's name, or
# for default_no_toes (no preset of Anny's) its rig file with the default weights, as a
# RigConfig set up as Anny sets up its makehuman preset
STANDARD = Path(anny.__file__).parent / "data" / "mpfb2" / "rigs" / "standard"
RIGS = {"default": "makehuman",
        "default_no_toes": RigConfig(base_rig=STANDARD / "rig.default_no_toes.json",
                                     weights_filename=STANDARD / "weights.default.json",
                                     bone_orientation="blender",
                                     root_identity_orientation=True),
        "cmu_mb": "cmu_mb", "game_engine": "game_engine", "mixamo": "mixamo"}
STEP = 7


def rest(model, body):
    kwargs = {k: torch.tensor([v], dtype=torch.float64) for k, v in zip(LABELS, body)}
    with torch.no_grad():
        out = model(phenotype_kwargs=kwargs)
    return out["rest_vertices"][0].numpy(), out["rest_bone_heads"][0].numpy()


def main():
    arrays = {"bodies": np.array(BODIES), "labels": np.array(LABELS), "step": np.array(STEP)}
    meta = {}
    for ours, theirs in RIGS.items():
        model = anny.Anny(rig=theirs, topology="makehuman").to(torch.float64)
        meta[ours] = list(model.bone_labels)
        heads = []
        for b, body in enumerate(BODIES):
            vertices, joints = rest(model, body)
            heads.append(joints)
            if ours == "cmu_mb":
                arrays[f"vertices_{b}"] = vertices[::STEP]
        arrays[f"joints_{ours}"] = np.stack(heads)
        if ours == "cmu_mb":
            weights = np.zeros((len(vertices), len(meta[ours])))
            idx = model.vertex_bone_indices.numpy()
            w = model.vertex_bone_weights.numpy()
            np.add.at(weights, (np.arange(len(idx))[:, None], idx), w)
            arrays["weights_cmu_mb"] = weights[::STEP]
            arrays["vertex_count"] = np.array(len(vertices))
    measured = Anny_measures()
    arrays.update(measured)
    arrays["bone_names"] = np.array(json.dumps(meta))
    arrays["anny_version"] = np.array(anny.models.model_data.ANNY_VERSION)
    np.savez_compressed(OUT, **arrays)
    print(OUT, {k: getattr(v, "shape", None) for k, v in arrays.items()})


def Anny_measures():  # noqa: N802
    model = anny.Anny(rig="cmu_mb", topology="anny").to(torch.float64)
    measure = Anthropometry(model)
    rows = []
    for body in BODIES:
        vertices, _ = rest(model, body)
        m = measure(torch.as_tensor(vertices)[None])
        rows.append([float(m["height"][0]), float(m["mass"][0]), float(m["bmi"][0])])
    return {"anthropometry": np.array(rows)}


if __name__ == "__main__":
    main()
