"""``export`` with BVH: a model's first clip to OUT.bvh (read back by skinrender to 1e-9 of
the model's size; Blender's reading is in test_blender_reference.py), and a BVH model
to glTF (valid, and playing the same motion)."""

from __future__ import annotations

import numpy as np
import pytest

from skinrender.exporting.bvh import bvh_from_model, file_order, joint_world
from skinrender.formats.bvh_model import model_from_bvh
from skinrender.formats.bvh import parse_bvh, read_bvh
from skinrender.loading import load_model

from .bvh_helpers import SIMPLE, skinrender_positions
from .conftest import CORPUS
from .export_helpers import assert_valid, export, posed_frames

FOX = CORPUS / "gltf" / "Fox.glb"


def joints_of(model, times) -> np.ndarray:
    joints, _ = file_order(model)
    clip = model.clips[0] if model.clips else None
    return joint_world(model, clip, np.asarray(times, dtype=np.float64))[:, joints][..., :3, 3]


@pytest.mark.parametrize("source", ["ogre", "capsule", "fish", FOX], ids=str)
def test_a_model_exported_to_bvh_moves_its_joints_as_the_model_does(tmp_path, source):
    if not isinstance(source, str) and not source.exists():
        pytest.skip("no shared corpus")
    model = load_model(source)
    out = tmp_path / "motion.bvh"
    result = export("--model", source, out)
    assert result.exit_code == 0, result.output
    bvh = read_bvh(out)
    joints, parents = file_order(model)
    assert bvh.names == tuple(model.skeleton.names[n] for n in joints)
    assert bvh.parents.tolist() == parents.tolist()
    # 30 frames a second from 0 to the clip's end.
    assert bvh.frame_time == 1 / 30
    assert bvh.frame_count == round(model.clips[0].duration * 30) + 1
    back = load_model(out)
    times = np.arange(bvh.frame_count) * bvh.frame_time
    ours = joints_of(model, times)
    size = float(np.ptp(ours.reshape(-1, 3), axis=0).max())
    np.testing.assert_allclose(skinrender_positions(back, times), ours, rtol=0, atol=1e-9 * size)
    # No rest rotations in BVH: the rest pose's joints stand where the model's do.
    rest = joint_world(model, None, [0.0])[0, joints, :3, 3]
    np.testing.assert_allclose(joint_world(back, None, [0.0])[0, :, :3, 3], rest,
                               atol=1e-9 * size)
    assert out.read_bytes() == (export("--model", source, tmp_path / "again.bvh") and
                                (tmp_path / "again.bvh").read_bytes())


def test_a_bvh_exported_to_bvh_keeps_its_frames_end_sites_and_fps_option(tmp_path):
    source = tmp_path / "take.bvh"
    source.write_text(SIMPLE)
    assert export("--model", source, tmp_path / "same.bvh").exit_code == 0
    same = read_bvh(tmp_path / "same.bvh")
    original = read_bvh(source)
    assert same.frame_time == original.frame_time and same.frame_count == original.frame_count
    assert [j for j, _ in same.end_sites] == [j for j, _ in original.end_sites]
    np.testing.assert_allclose([o for _, o in same.end_sites], [o for _, o in original.end_sites])
    # Only the root moves its translation: the others get rotation channels only.
    assert same.channels[1] == ("Zrotation", "Yrotation", "Xrotation")
    assert export("--model", source, "--fps", "10", tmp_path / "ten.bvh").exit_code == 0
    ten = read_bvh(tmp_path / "ten.bvh")
    assert ten.frame_time == 0.1 and ten.frame_count == 11
    model = load_model(source)
    np.testing.assert_allclose(skinrender_positions(load_model(tmp_path / "ten.bvh"),
                                                    [0.0, 0.3, 1.0]),
                               skinrender_positions(model, [0.0, 0.3, 1.0]), atol=1e-9)


def test_export_refuses_to_write_over_its_own_model(tmp_path):
    source = tmp_path / "take.bvh"
    source.write_text(SIMPLE)
    result = export("--model", source, source)
    assert result.exit_code == 2 and "is an input of the model" in result.output
    assert source.read_text() == SIMPLE


def test_a_model_without_clips_exports_its_rest_pose_as_one_frame():
    bvh = parse_bvh("take.bvh", SIMPLE.split("0 1 0 0")[0].encode())
    exported = bvh_from_model(model_from_bvh(bvh))
    assert exported.frame_count == 1
    np.testing.assert_allclose(exported.offsets, bvh.offsets)


def test_a_bvh_model_exports_to_valid_gltf_that_plays_the_same(tmp_path):
    source = tmp_path / "take.bvh"
    source.write_text(SIMPLE)
    out = tmp_path / "take.glb"
    assert export("--model", source, out).exit_code == 0, "export failed"
    assert_valid(out)
    model, back = load_model(source), load_model(out)
    times = np.linspace(0, 1, 5)
    np.testing.assert_allclose(posed_frames(back, back.clips[0], times),
                               posed_frames(model, model.clips[0], times), atol=1e-5)
