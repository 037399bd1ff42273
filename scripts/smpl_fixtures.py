"""Make tests/data/smpl/*.npz: the smplx package's posed vertices (a subset) and joints
for the synthetic body models of scripts/synthetic_smpl.py, which tests rebuild with
numpy alone. Needs torch and smplx (/work/torchvenv):

    /work/torchvenv/bin/python scripts/smpl_fixtures.py

AMASS's loader (human_body_prior's BodyModel) poses SMPL-H and SMPL-X as smplx's own
classes do with use_pca=False, flat_hand_mean=True and the file's 16 betas; smplx keeps
only 10 betas of a model with fewer than 300 shape directions (SMPL-H's 16), BodyModel
all of them, so SMPL-H's shape space is widened to 16 here (SHAPE_SPACE_DIM).
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np
import smplx
import torch

sys.path.insert(0, str(Path(__file__).resolve().parent))
from synthetic_smpl import synthetic_amass, synthetic_body, write_npz  # noqa: E402

OUT = Path(__file__).resolve().parent.parent / "tests" / "data" / "smpl"
EVERY = 23           # the vertices kept: every 23rd
T = torch.float64


def tensor(array):
    return torch.tensor(np.asarray(array), dtype=T)


def check_values(arrays: dict) -> dict:
    """A few of the generator's numbers, so that a test tells a drifted generator from a
    wrong forward pass."""
    return {"check_v_template": arrays["v_template"][:3],
            "check_shapedirs": arrays["shapedirs"][0, 0, :3],
            "check_posedirs": arrays["posedirs"][0, 0, :3]}


def save(name: str, output, joints: int, arrays: dict, **extra):
    vertices = output.vertices.detach().numpy()
    OUT.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(OUT / f"{name}.npz", every=np.array(EVERY),
                        vertices=vertices[:, ::EVERY],
                        joints=output.joints.detach().numpy()[:, :joints],
                        **check_values(arrays), **extra)
    print(OUT / f"{name}.npz", vertices.shape)


def smplh_amass(folder: Path):
    arrays = synthetic_body("smplh", 2)             # SMPLH_FEMALE: the motion is female's
    motion = synthetic_amass("smplh")
    smplx.SMPLH.SHAPE_SPACE_DIM = 16     # SMPL-X inherits it: put back below
    try:
        model = smplx.SMPLH(model_path=str(write_npz(folder / "smplh.npz", arrays)),
                            ext="npz", use_pca=False, flat_hand_mean=True, num_betas=16,
                            dtype=T, batch_size=len(motion["poses"]))
    finally:
        del smplx.SMPLH.SHAPE_SPACE_DIM
    poses = tensor(motion["poses"])
    output = model(global_orient=poses[:, :3], body_pose=poses[:, 3:66],
                   left_hand_pose=poses[:, 66:111], right_hand_pose=poses[:, 111:156],
                   betas=tensor(motion["betas"])[None].expand(len(poses), -1),
                   transl=tensor(motion["trans"]))
    save("smplh_amass", output, 52, arrays)


def smplx_amass(folder: Path):
    arrays = synthetic_body("smplx", 13)            # SMPLX_MALE: the motion is male's
    motion = synthetic_amass("smplx")
    frames = len(motion["poses"])
    model = smplx.SMPLX(model_path=str(write_npz(folder / "smplx.npz", arrays)), ext="npz",
                        use_pca=False, flat_hand_mean=True, num_betas=16, dtype=T,
                        batch_size=frames)
    eye = tensor(motion["pose_eye"])
    hand = tensor(motion["pose_hand"])
    output = model(global_orient=tensor(motion["root_orient"]),
                   body_pose=tensor(motion["pose_body"]), jaw_pose=tensor(motion["pose_jaw"]),
                   leye_pose=eye[:, :3], reye_pose=eye[:, 3:], left_hand_pose=hand[:, :45],
                   right_hand_pose=hand[:, 45:],
                   betas=tensor(motion["betas"])[None].expand(frames, -1),
                   transl=tensor(motion["trans"]),
                   expression=torch.zeros((frames, 10), dtype=T))
    save("smplx_amass", output, 55, arrays)


def smplx_pca(folder: Path):
    """smplx's own conventions: hand PCA (6 components), the hands' mean pose added,
    10 betas and 10 expression coefficients."""
    arrays = synthetic_body("smplx", 3)
    rng = np.random.default_rng(11)
    frames = 2
    model = smplx.SMPLX(model_path=str(write_npz(folder / "smplx_pca.npz", arrays)),
                        ext="npz", use_pca=True, num_pca_comps=6, flat_hand_mean=False,
                        num_betas=10, num_expression_coeffs=10, dtype=T, batch_size=frames)
    inputs = {"global_orient": rng.normal(0, 0.4, (frames, 3)),
              "body_pose": rng.normal(0, 0.4, (frames, 63)),
              "jaw_pose": rng.normal(0, 0.2, (frames, 3)),
              "leye_pose": rng.normal(0, 0.2, (frames, 3)),
              "reye_pose": rng.normal(0, 0.2, (frames, 3)),
              "left_hand_pose": rng.normal(0, 1.0, (frames, 6)),
              "right_hand_pose": rng.normal(0, 1.0, (frames, 6)),
              "betas": np.repeat(rng.normal(0, 1.0, (1, 10)), frames, axis=0),
              "expression": rng.normal(0, 1.0, (frames, 10)),
              "transl": rng.normal(0, 0.3, (frames, 3))}
    output = model(**{k: tensor(v) for k, v in inputs.items()})
    save("smplx_pca", output, 55, arrays, **{f"input_{k}": v for k, v in inputs.items()})


def smpl_plain(folder: Path):
    """SMPL (the body the chumpy-style .pkl holds), posed from an .npz of its arrays."""
    arrays = synthetic_body("smpl")
    rng = np.random.default_rng(12)
    frames = 3
    from smplx.utils import Struct     # smplx reads SMPL from a .pkl only: given the arrays

    model = smplx.SMPL(model_path=str(folder), data_struct=Struct(**arrays), num_betas=10,
                       dtype=T, batch_size=frames)
    inputs = {"global_orient": rng.normal(0, 0.4, (frames, 3)),
              "body_pose": rng.normal(0, 0.4, (frames, 69)),
              "betas": np.repeat(rng.normal(0, 1.0, (1, 10)), frames, axis=0),
              "transl": rng.normal(0, 0.3, (frames, 3))}
    output = model(**{k: tensor(v) for k, v in inputs.items()})
    save("smpl_plain", output, 24, arrays, **{f"input_{k}": v for k, v in inputs.items()})


if __name__ == "__main__":
    with tempfile.TemporaryDirectory() as scratch:
        for make in (smplh_amass, smplx_amass, smplx_pca, smpl_plain):
            make(Path(scratch))
