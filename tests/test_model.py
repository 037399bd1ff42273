"""Loading model folders: the bundled capsule, the real-world corpus, cross-checks."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

from skinrender.errors import FormatError, SkinrenderError
from skinrender.formats import read_dmat, write_dmat
from skinrender.loading import bundled_model_names, bundled_models_dir, load_model, resolve_model
from .helpers import dense_weights, mesh


@pytest.fixture
def capsule_copy(tmp_path):
    folder = tmp_path / "capsule"
    shutil.copytree(resolve_model("capsule"), folder)
    return folder


def test_bundled_capsule_loads_and_is_a_valid_rig():
    model = load_model("capsule")
    assert "capsule" in bundled_model_names()
    assert model.joint_count >= 3 and model.pose_count >= 3
    assert np.all(model.skeleton.parents < np.arange(model.joint_count))
    assert np.all((dense_weights(model) > 0).sum(axis=1) <= 4)
    np.testing.assert_allclose(dense_weights(model).sum(axis=1), 1.0)
    np.testing.assert_allclose(np.linalg.norm(model.key_poses, axis=2), 1.0)
    np.testing.assert_allclose(model.key_poses[0], np.tile([1.0, 0, 0, 0], (model.joint_count, 1)))


def test_capsule_poses_bend_about_90_degrees_each_way():
    model = load_model("capsule")
    def total_bend(pose):  # sum of the signed rotation angles about z along the chain
        return np.degrees(2 * np.arctan2(model.key_poses[pose][:, 3], model.key_poses[pose][:, 0])).sum()
    assert total_bend(1) == pytest.approx(90, abs=1)
    assert total_bend(2) == pytest.approx(-90, abs=1)


def test_corpus_model_keeps_every_vertex(corpus_ogre):
    model = load_model(corpus_ogre)
    assert len(mesh(model).vertices) == 28837              # unreferenced interior vertices kept
    assert len(np.unique(mesh(model).faces)) == 26155
    assert model.joint_count == 15 and int((model.skeleton.parents < 0).sum()) == 5
    assert model.joint_names[0] == "head"


def test_weights_within_tolerance_are_renormalized(capsule_copy):
    weights = read_dmat(capsule_copy / "weights.dmat")
    weights[5] *= 1.0005
    write_dmat(capsule_copy / "weights.dmat", weights)
    np.testing.assert_allclose(dense_weights(load_model(capsule_copy)).sum(axis=1), 1.0)


def test_weights_beyond_tolerance_name_the_vertex(capsule_copy):
    weights = read_dmat(capsule_copy / "weights.dmat")
    weights[17] *= 0.9
    write_dmat(capsule_copy / "weights.dmat", weights)
    with pytest.raises(FormatError, match=r"weights\.dmat: vertex 17: weights sum to 0\.9"):
        load_model(capsule_copy)


def test_pose_quaternions_are_normalized(capsule_copy):
    poses = read_dmat(capsule_copy / "pose.dmat")
    poses[:, 1] *= 3.0
    write_dmat(capsule_copy / "pose.dmat", poses)
    model = load_model(capsule_copy)
    np.testing.assert_allclose(np.linalg.norm(model.key_poses, axis=2), 1.0)
    np.testing.assert_allclose(model.key_poses[1], load_model("capsule").key_poses[1])


def test_joint_names_must_match_the_skeleton(capsule_copy):
    (capsule_copy / "joints.txt").write_text("a\nb\n")
    with pytest.raises(FormatError, match="2 names for the 4 joints"):
        load_model(capsule_copy)
    (capsule_copy / "joints.txt").unlink()
    assert load_model(capsule_copy).joint_names == ("joint0", "joint1", "joint2", "joint3")


def test_unknown_model_lists_the_bundled_ones(tmp_path):
    with pytest.raises(SkinrenderError, match="bundled: .*capsule"):
        load_model("no-such-model")
    (tmp_path / "file").write_text("x")
    with pytest.raises(SkinrenderError, match="not a model \\(expected a model folder"):
        load_model(tmp_path / "file")


def test_bundled_names_win_over_folders_in_the_current_directory(tmp_path, monkeypatch):
    shutil.copytree(resolve_model("capsule"), tmp_path / "ogre")
    monkeypatch.chdir(tmp_path)
    assert resolve_model("ogre") == bundled_models_dir() / "ogre"
    assert load_model("ogre").joint_count == 30
    assert load_model("./ogre").joint_count == 4
    assert load_model(tmp_path / "ogre").joint_count == 4
