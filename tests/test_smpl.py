"""SMPL, SMPL-H and SMPL-X body models: posed as the smplx package poses them (to 1e-6 m,
against its vertices for synthetic models with the real files' keys, shapes and dtypes),
the original chumpy pickles read without chumpy, --betas, and bad files as one line."""

from __future__ import annotations

import os
import pickle
import pickletools
import sys

import numpy as np
import pytest
from click.testing import CliRunner

import skinrender
from skinrender.cli import main
from skinrender.errors import FormatError
from skinrender.people.body import body_from_arrays
from skinrender.people.smpl import forward, hand_poses

from .smpl_helpers import TOLERANCE, people_files, smplx_output, synthetic  # noqa: F401


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args], prog_name="skinrender")


def posed_frames(model, motion, fps: float, frames: int) -> tuple[np.ndarray, str]:
    """(F, V, 3) the model's vertices at each of the motion's frames, and the name of the
    body that played it: the motion resolved once as every command resolves it (its
    shape and gender, the clip), posed by the Poser every command poses with; frame 0
    also through ``skinrender.mesh``, the whole path from the files."""
    from skinrender.api.motion import resolve_motion
    from skinrender.posing import Poser

    resolved = resolve_motion(model, motion)
    played = resolved.model_for(model)
    pose = resolved.clip.sample(played.skeleton, np.arange(frames) / fps)
    vertices = np.stack([parts[0].vertices for parts in Poser(played).pose_frames(pose)])
    np.testing.assert_array_equal(skinrender.mesh(model, motion=motion, at=0.0).vertices,
                                  vertices[0])
    return vertices, played.name


def test_smplh_body_plays_an_amass_motion_as_smplx_poses_it(people_files):
    expected = smplx_output("smplh_amass", synthetic().synthetic_body("smplh", 2))
    model = skinrender.load(people_files / "smplh")
    vertices, name = posed_frames(model, people_files / "walk_smplh.npz", 120.0, 4)
    assert name == "SMPL-H female"
    every = int(expected["every"])
    assert np.abs(vertices[:, ::every] - expected["vertices"]).max() < TOLERANCE


@pytest.mark.slow      # two SMPL-X files of 230 MB read
def test_smplx_body_of_the_motions_gender_plays_it_as_smplx_poses_it(people_files):
    expected = smplx_output("smplx_amass", synthetic().synthetic_body("smplx", 13))
    model = skinrender.load(people_files / "smplx")
    assert model.name == "SMPL-X neutral"        # the folder's default, before the motion
    vertices, name = posed_frames(model, people_files / "walk_smplx.npz", 60.0, 4)
    assert name == "SMPL-X male"                 # the motion's gender chose SMPLX_MALE.npz
    every = int(expected["every"])
    assert np.abs(vertices[:, ::every] - expected["vertices"]).max() < TOLERANCE


def test_joints_follow_smplx(people_files):
    expected = smplx_output("smplh_amass", synthetic().synthetic_body("smplh", 2))
    model = skinrender.load(people_files / "smplh")
    for k in (0, 3):
        posed = skinrender.mesh(model, motion=people_files / "walk_smplh.npz", at=k / 120.0)
        assert np.abs(posed.joints_world - expected["joints"][k]).max() < TOLERANCE


def test_forward_pass_with_hand_pca_mean_and_expression():
    """smplx's own conventions: 6 PCA components a hand, the hands' mean pose added
    (flat_hand_mean False), 10 expression coefficients a frame."""
    arrays = synthetic().synthetic_body("smplx", 3)
    expected = smplx_output("smplx_pca", arrays)
    given = {k[len("input_"):]: expected[k] for k in expected if k.startswith("input_")}
    body = body_from_arrays("SMPLX_NEUTRAL.npz", arrays, "neutral")
    left, right = hand_poses(body, given["left_hand_pose"], given["right_hand_pose"],
                             use_pca=True, flat_hand_mean=False)
    frames = len(left)
    full = np.concatenate([given["global_orient"][:, None],
                           given["body_pose"].reshape(frames, -1, 3),
                           given["jaw_pose"][:, None], given["leye_pose"][:, None],
                           given["reye_pose"][:, None], left, right], axis=1)
    vertices, joints = forward(body, full, betas=given["betas"][0],
                               expression=given["expression"], trans=given["transl"])
    every = int(expected["every"])
    assert np.abs(vertices[:, ::every] - expected["vertices"]).max() < TOLERANCE
    assert np.abs(joints - expected["joints"]).max() < TOLERANCE
    # Without the hands' mean the hands are elsewhere: the convention matters.
    flat = hand_poses(body, given["left_hand_pose"], given["right_hand_pose"], use_pca=True)
    full[:, 25:] = np.concatenate(flat, axis=1)
    wrong, _ = forward(body, full, betas=given["betas"][0], expression=given["expression"],
                       trans=given["transl"])
    assert np.abs(wrong[:, ::every] - expected["vertices"]).max() > 1e-3


def test_chumpy_pickle_loads_without_chumpy_or_scipy(people_files):
    path = people_files / "smpl" / "SMPL_NEUTRAL.pkl"
    opcodes = {op.name for op, _, _ in pickletools.genops(path.read_bytes())}
    text = path.read_bytes()
    # A pickle as Python 2 wrote them: str as BINSTRING, chumpy and scipy classes by name.
    assert {"BINSTRING", "SHORT_BINSTRING", "GLOBAL", "BUILD"} <= opcodes
    assert b"chumpy.ch\nCh\n" in text and b"scipy.sparse.csc\ncsc_matrix\n" in text
    loaded_before = set(sys.modules)
    model = skinrender.load(path)
    assert not {m for m in set(sys.modules) - loaded_before
                if m.split(".")[0] in ("chumpy", "scipy")}
    arrays = synthetic().synthetic_body("smpl")
    body = model.body
    assert body.family == "smpl" and model.joint_count == 24
    np.testing.assert_array_equal(body.v_template, arrays["v_template"])
    np.testing.assert_array_equal(body.J_regressor, arrays["J_regressor"])   # from CSC
    np.testing.assert_array_equal(body.posedirs, arrays["posedirs"])
    np.testing.assert_array_equal(body.weights, arrays["weights"])
    np.testing.assert_array_equal(body.faces, arrays["f"])
    expected = smplx_output("smpl_plain", arrays)
    given = {k[len("input_"):]: expected[k] for k in expected if k.startswith("input_")}
    frames = len(given["global_orient"])
    full = np.concatenate([given["global_orient"][:, None],
                           given["body_pose"].reshape(frames, -1, 3)], axis=1)
    vertices, _ = forward(body, full, betas=given["betas"][0], trans=given["transl"])
    assert np.abs(vertices[:, ::int(expected["every"])] - expected["vertices"]).max() < TOLERANCE


def test_a_pickle_that_names_other_code_is_refused(tmp_path):
    class Runs:
        def __reduce__(self):
            import os

            return (os.system, ("echo owned",))

    path = tmp_path / "SMPL_MALE.pkl"
    path.write_bytes(pickle.dumps({"v_template": Runs()}, protocol=2))
    with pytest.raises(FormatError, match=r"SMPL_MALE\.pkl: .*refused to load (posix|nt)\.system"):
        skinrender.load(path)


def test_betas_shape_the_body(people_files):
    betas = [0.5, -1.0, 2.0]
    model = skinrender.load(people_files / "smplh", betas=",".join(map(str, betas)))
    arrays = synthetic().synthetic_body("smplh", 2)
    body = body_from_arrays("x.npz", arrays, "female")
    expected, _ = forward(body, np.zeros((1, 52, 3)), betas=np.array(betas))
    rest = skinrender.mesh(model)
    assert np.abs(rest.vertices - expected[0]).max() < 1e-9
    result = run("info", "--model", people_files / "smplh", "--betas", "0.5,-1,2")
    assert result.exit_code == 0, result.output
    assert "betas (--betas): 0.5, -1, 2" in result.output
    assert "(model folder)" not in result.output and "body model" in result.output


def test_betas_win_over_the_motions(people_files):
    model = skinrender.load(people_files / "smplh", betas=[1.0])
    posed = skinrender.mesh(model, motion=people_files / "walk_smplh.npz", at=0.0)
    motion = synthetic().synthetic_amass("smplh")
    body = body_from_arrays("x.npz", synthetic().synthetic_body("smplh", 2), "female")
    expected, _ = forward(body, motion["poses"][:1].reshape(1, -1, 3), betas=np.array([1.0]),
                          trans=motion["trans"][:1])
    # forward takes smplx's rotation angle |r + 1e-8|, the Poser the exact one: 1e-8 m apart.
    assert np.abs(posed.vertices - expected[0]).max() < 1e-7
    # Not the motion's own shape, which smplx's vertices have.
    smplx = smplx_output("smplh_amass", synthetic().synthetic_body("smplh", 2))
    assert np.abs(posed.vertices[::int(smplx["every"])] - smplx["vertices"][0]).max() > 1e-3


def test_the_motions_gender_picks_the_folders_body(people_files, tmp_path):
    from skinrender.api.motion import resolve_motion

    model = skinrender.load(people_files / "smplh")
    motion = synthetic().synthetic_amass("smplh")
    for gender, played, noticed in (("male", "SMPL-H male", False),
                                    ("neutral", "SMPL-H female", True)):
        path = tmp_path / f"{gender}.npz"
        np.savez(path, **{**motion, "gender": np.array(gender)})
        resolved = resolve_motion(model, path)
        body = resolved.model_for(model)
        assert body.name == played
        assert any("no neutral body model" in n for n in body.notices) == noticed
        assert str(people_files / "smplh" / f"SMPLH_{played.split()[1].upper()}.npz") in \
            {os.fspath(p) for p in body.inputs}
    seed = 12                                   # SMPLH_MALE.npz's
    male = body_from_arrays("x.npz", synthetic().synthetic_body("smplh", seed), "male")
    posed = skinrender.mesh(model, motion=tmp_path / "male.npz", at=0.0)
    expected, _ = forward(male, motion["poses"][:1].reshape(1, -1, 3), betas=motion["betas"],
                          trans=motion["trans"][:1])
    assert np.abs(posed.vertices - expected[0]).max() < 1e-7


@pytest.mark.parametrize("model, betas, words", [
    ("ogre", "1,2", "shape a SMPL, SMPL-H or SMPL-X body model"),
    (None, ",".join(["0.1"] * 17), "17 coefficients"),
    (None, "1,x", "is not numbers separated by commas"),
    (None, "1,nan", "finite"),
])
def test_bad_betas_are_usage_errors(people_files, model, betas, words):
    result = run("info", "--model", model or people_files / "smplh", "--betas", betas)
    assert result.exit_code == 2, result.output
    assert words in result.output and "Traceback" not in result.output


@pytest.mark.parametrize("change, key, words", [
    (lambda a: a.pop("posedirs"), "posedirs", "not a SMPL, SMPL-H or SMPL-X body model"),
    (lambda a: a.update(posedirs=a["posedirs"][..., :-9]), "posedirs", "expected 6890 x 3 x 459"),
    (lambda a: a.update(weights=a["weights"][:, :50]), "weights", "50 joints"),
    (lambda a: a.update(f=a["f"] + 7000), "f", "outside the 6890 vertices"),
    (lambda a: a.pop("hands_meanl"), "hands_meanl", "which a SMPL-H model has"),
    (lambda a: a.update(v_template=np.where(np.arange(6890)[:, None] == 5, np.nan,
                                            a["v_template"])), "v_template", "not finite"),
])
def test_bad_body_files_are_one_line_naming_the_file_and_key(tmp_path, change, key, words):
    arrays = synthetic().synthetic_body("smplh", 2)
    change(arrays)
    path = tmp_path / "SMPLH_MALE.npz"
    np.savez(path, **arrays)
    result = run("info", "--model", path)
    assert result.exit_code == 1, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"skinrender: error: {path}: {key}: ")
    assert words in lines[0]
