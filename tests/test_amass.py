"""AMASS motions: both layouts read, ``info`` of a file, on a non-SMPL humanoid
retargeted through SMPL's joint names, and files that are not AMASS (or a pose vector of
the wrong width) as one line naming the file and the key. (On SMPL-family bodies, against
smplx's vertices: tests/test_smpl.py.)"""

from __future__ import annotations

import numpy as np
import pytest
from click.testing import CliRunner

import skinrender
from skinrender.cli import main
from skinrender.formats.amass import read_amass
from skinrender.retarget import RetargetClip, motion_clip

from .retarget_measures import measure
from .retarget_rigs import MIXAMO, humanoid
from .smpl_helpers import people_files, synthetic  # noqa: F401

LIMB_DEGREES, TORSO_DEGREES = 5.0, 12.0      # tests/test_retarget.py's promise


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args], prog_name="skinrender")


def write(path, **arrays):
    np.savez(path, **arrays)
    return path


@pytest.mark.parametrize("layout, words", [
    ("smplh", ["AMASS motion", "layout    SMPL-H (52 joints a frame)", "frames    4 at 120 fps",
               "duration  0.025 s", "gender    female", "betas     16",
               "dmpls     8 a frame (soft tissue: not applied)"]),
    ("smplx", ["AMASS motion", "layout    SMPL-X (55 joints a frame)", "frames    4 at 60 fps",
               "duration  0.05 s", "gender    male", "betas     16"]),
])
def test_info_lists_layout_frames_rate_duration_and_gender(people_files, layout, words):
    result = run("info", "--model", people_files / f"walk_{layout}.npz")
    assert result.exit_code == 0, result.output
    for text in words:
        assert text in result.output


def test_both_layouts_join_in_the_familys_joint_order(tmp_path):
    arrays = synthetic().synthetic_amass("smplx")
    split = read_amass(write(tmp_path / "split.npz", **arrays))
    del arrays["root_orient"], arrays["pose_body"], arrays["pose_jaw"], arrays["pose_eye"], \
        arrays["pose_hand"]
    joined = read_amass(write(tmp_path / "joined.npz", **arrays))
    assert split.layout == joined.layout == "smplx"
    np.testing.assert_array_equal(split.poses, joined.poses)
    # BodyModel's order: root, body, jaw, eyes, then the hands (left, right).
    np.testing.assert_array_equal(split.poses[:, 24], arrays["poses"][:, 72:75])  # right eye
    np.testing.assert_array_equal(split.poses[:, 25], arrays["poses"][:, 75:78])  # left index1
    smplh = synthetic().synthetic_amass("smplh")
    motion = read_amass(write(tmp_path / "h.npz", **smplh))
    assert motion.poses.shape == (4, 52, 3) and motion.fps == 120.0
    np.testing.assert_array_equal(motion.poses[:, 22], smplh["poses"][:, 66:69])


def test_amass_on_another_humanoid_is_retargeted_through_smpls_names(people_files):
    target = humanoid(MIXAMO, arms="A", name="mixamo.glb").model
    source = skinrender.load(people_files / "walk_smplh.npz")
    clip, match = motion_clip(target, source)
    assert isinstance(clip, RetargetClip) and not match.exact
    roles = {p.role for p in match.pairs}
    assert {"hips", "left_thigh", "right_forearm", "head", "left_fingers"} <= roles
    source_clip = source.clips[0]
    times = np.linspace(0.0, source_clip.duration, 7)
    result = measure(target, source, clip, source_clip, match, times)
    worst = max(result["limbs"], key=result["limbs"].get)
    assert result["limbs"][worst] <= LIMB_DEGREES, (worst, result["limbs"][worst])
    assert result["torso"] <= TORSO_DEGREES


def test_amass_plays_on_a_bundled_model(people_files, tmp_path):
    out = tmp_path / "ogre.png"
    result = run("pose", "--model", "ogre", "--motion", people_files / "walk_smplh.npz",
                 "--at", "0.01", "--up", "z", "--size", "64x48", out)
    assert result.exit_code == 0, result.output
    assert out.stat().st_size > 0


def test_an_amass_file_is_no_model_to_draw(people_files, tmp_path):
    result = run("pose", "--model", people_files / "walk_smplh.npz", "--size", "64x48",
                 tmp_path / "x.png")
    assert result.exit_code == 1
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and "walk_smplh.npz: an AMASS motion" in lines[0]
    assert "--motion" in lines[0] and not (tmp_path / "x.png").exists()


def _smplh(**changes):
    arrays = synthetic().synthetic_amass("smplh")
    for key, value in changes.items():
        if value is None:
            arrays.pop(key)
        else:
            arrays[key] = value
    return arrays


def _smplx(**changes):
    arrays = synthetic().synthetic_amass("smplx")
    del arrays["poses"]
    for key, value in changes.items():
        if value is None:
            arrays.pop(key)
        else:
            arrays[key] = value
    return arrays


@pytest.mark.parametrize("arrays, key, words", [
    ({"foo": np.zeros(3)}, "poses", "not an AMASS motion"),
    (_smplh(trans=None), "trans", "not an AMASS motion"),
    (_smplh(poses=np.zeros((4, 150))), "poses", "a pose vector of the wrong width (expected T x 156)"),
    (_smplh(poses=np.zeros(156)), "poses", "a pose vector of the wrong width"),
    (_smplx(pose_hand=np.zeros((4, 45))), "pose_hand", "wrong width (expected 4 x 90)"),
    (_smplx(pose_eye=None), "pose_eye", "which an AMASS SMPL-X motion has"),
    (_smplx(pose_jaw=np.zeros((3, 3))), "pose_jaw", "3 frames, but 'root_orient' has 4"),
    (_smplh(trans=np.zeros((3, 3))), "trans", "shape 3 x 3, expected 4 x 3"),
    (_smplh(mocap_framerate=None), "mocap_framerate", "the frame rate is not given"),
    (_smplh(mocap_framerate=np.array(0.0)), "mocap_framerate", "0 frames per second"),
    (_smplh(poses=np.full((4, 156), np.nan)), "poses", "not finite"),
    (_smplh(gender=np.array([1, 2])), "gender", "not a word"),
])
def test_bad_motion_files_are_one_line_naming_the_file_and_key(tmp_path, people_files, arrays,
                                                               key, words):
    path = write(tmp_path / "take.npz", **arrays)
    for args in (("info", "--model", path),
                 ("info", "--model", people_files / "smplh", "--motion", path)):
        result = run(*args)
        assert result.exit_code == 1, result.output
        lines = result.output.strip().splitlines()
        assert len(lines) == 1, lines
        assert lines[0].startswith(f"skinrender: error: {path}: {key}: "), lines[0]
        assert words in lines[0]


def test_a_body_model_is_no_motion(people_files):
    result = run("info", "--model", "ogre", "--motion", people_files / "smpl" / "SMPL_NEUTRAL.pkl")
    assert result.exit_code == 1
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and "SMPL_NEUTRAL.pkl" in lines[0] and "a body model, no motion" in lines[0]


def test_a_gender_kept_as_a_pickled_object_is_read_without_pickle(tmp_path):
    """Some files keep their strings as object arrays (pickles): read by the restricted
    unpickler, which refuses any other code a pickle names."""
    arrays = _smplh(gender=np.array("female", dtype=object))
    assert read_amass(write(tmp_path / "take.npz", **arrays)).gender == "female"

    class Runs:
        def __reduce__(self):
            import os

            return (os.system, ("echo owned",))

    path = write(tmp_path / "evil.npz", **_smplh(gender=np.array([Runs()], dtype=object)))
    result = run("info", "--model", path)
    assert result.exit_code == 1 and "owned" not in result.output
    assert f"{path}: gender: an object array that is not readable (refused to load" \
        in result.output
