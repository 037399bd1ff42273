"""``skinrender export`` of model folders: what the file holds, checked against the folder
and skinrender's own walk, read back by skinrender's glTF loader and by the Khronos
validator; determinism and speed."""

from __future__ import annotations

import time

import numpy as np
import pytest

from skinrender.exporting import export_gltf
from skinrender.gltf import load_document
from skinrender.loading import load_model
from skinrender.scene.single import walk_clip
from skinrender.rig import rest_world
from skinrender.skinning import vertex_normals

from .export_helpers import (ASSETS, FAST_OGRE, assert_valid, export, gltf_json, model_size,
                             posed_frames, strip_folder, walk_frames)

FLOAT32 = 1e-5          # of the model's size: the file holds float32


@pytest.mark.parametrize("name, frames, cycles", [("capsule", 12, 1.0), ("ogre", 60, 1.0),
                                                  ("capsule", 10, 2.5)])
def test_every_frame_of_the_clip_is_the_walks_frame(tmp_path, name, frames, cycles):
    out = tmp_path / f"{name}.glb"
    result = export("--model", name, "--frames", frames, "--cycles", cycles, "--fps", 24, out)
    assert result.exit_code == 0, result.output
    assert_valid(out)
    folder, exported = load_model(name), load_model(out)
    clip = exported.clip("walk")
    assert clip.duration == pytest.approx(frames / 24)
    keys = np.arange(frames + 1) / 24
    played = posed_frames(exported, clip, keys)
    expected = walk_frames(folder, frames, cycles)
    tolerance = FLOAT32 * model_size(folder)
    assert np.abs(played[:frames] - expected).max() < tolerance
    # The last key is the first again: the clip loops.
    assert np.abs(played[frames] - played[0]).max() < tolerance


def test_the_ogres_file_holds_the_folder_as_it_is(tmp_path):
    out = tmp_path / "ogre.glb"
    assert export("--model", "ogre", out).exit_code == 0
    folder = load_model("ogre")
    doc = gltf_json(out)
    joints = len(folder.skeleton)
    names = (ASSETS / "ogre" / "joints.txt").read_text().split()
    assert [node["name"] for node in doc["nodes"][:joints]] == names
    # The hierarchy and the rest TRS of every joint, then the skinned mesh at the root.
    for j, node in enumerate(doc["nodes"][:joints]):
        for child in node.get("children", []):
            assert folder.skeleton.parents[child] == j
        assert np.allclose(node.get("translation", [0, 0, 0]), folder.skeleton.translations[j])
        rotation = node.get("rotation", [0, 0, 0, 1])
        assert np.allclose(rotation[3:] + rotation[:3], folder.skeleton.rotations[j])
    mesh_node = len(doc["nodes"]) - 1
    assert doc["scenes"][0]["nodes"] == [0, mesh_node]
    assert doc["nodes"][mesh_node] == {"name": "ogre", "mesh": 0, "skin": 0}
    exported = load_model(out)
    part, source = exported.parts[0], folder.parts[0]
    # Every vertex, in the folder's order, float32; the smooth rest normals; the faces.
    assert np.array_equal(part.vertices, source.vertices.astype(np.float32))
    assert np.allclose(part.normals, vertex_normals(source.vertices, source.faces), atol=1e-6)
    assert np.array_equal(part.faces, source.faces)
    assert np.allclose(exported.joint_weights(part), folder.joint_weights(source), atol=1e-6)
    assert np.allclose(exported.skins[0].inverse_bind, np.linalg.inv(rest_world(folder.skeleton)),
                       atol=1e-5)
    primitive = doc["meshes"][0]["primitives"][0]
    accessors = doc["accessors"]
    assert accessors[primitive["indices"]]["componentType"] == 5123          # unsigned short
    assert accessors[primitive["attributes"]["POSITION"]]["componentType"] == 5126
    assert accessors[primitive["attributes"]["JOINTS_0"]]["componentType"] == 5121
    assert "JOINTS_1" not in primitive["attributes"]                         # 4 influences
    # The white the render puts under the ogre's colours, culled (the ogre is closed and
    # outward), and the colours as COLOR_0, linear as glTF means them.
    assert doc["materials"] == [{"name": "white", "pbrMetallicRoughness": {
        "metallicFactor": 0.0, "roughnessFactor": 0.7}}]
    assert np.allclose(part.colors, source.colors, atol=1e-6)
    assert doc["asset"]["generator"].startswith("skinrender ")


def test_clips_walk_and_one_per_key_pose(tmp_path):
    out = tmp_path / "capsule.glb"
    assert export("--model", "capsule", "--frames", 30, "--fps", 15, out).exit_code == 0
    doc, folder = gltf_json(out), load_model("capsule")
    names = [a["name"] for a in doc["animations"]]
    assert names == ["walk", "pose1", "pose2", "pose3", "pose4"]
    accessors = doc["accessors"]
    for animation in doc["animations"]:
        assert {c["target"]["path"] for c in animation["channels"]} == {"rotation"}
        assert {s["interpolation"] for s in animation["samplers"]} == {"LINEAR"}
        inputs = [accessors[s["input"]] for s in animation["samplers"]]
        keys = 31 if animation["name"] == "walk" else 1
        assert {(a["count"], a["max"][0]) for a in inputs} == {(keys, 2.0 if keys > 1 else 0.0)}
    # Only the joints that move: the capsule's root never turns.
    moving = np.flatnonzero(np.any(folder.key_poses[1:3] != folder.key_poses[0], axis=(0, 2)))
    walk_targets = sorted(c["target"]["node"] for c in doc["animations"][0]["channels"])
    assert walk_targets == moving.tolist() and 0 not in walk_targets
    exported = load_model(out)
    # The key poses come back as the model's key poses, to float32.
    assert exported.key_poses.shape == (4, len(exported.skeleton), 4)
    joints = len(folder.skeleton)
    assert np.allclose(np.abs(np.einsum("pjc,pjc->pj", exported.key_poses[:, :joints],
                                        folder.key_poses)), 1.0, atol=1e-6)
    for p in range(4):
        still = posed_frames(exported, exported.clip(f"pose{p + 1}"), [0.0])
        rotations = folder.key_poses[p][None]
        from skinrender.animation import LocalPose, Still

        expected = posed_frames(folder, Still(LocalPose.of_rotations(folder.skeleton, rotations)),
                                [0.0])
        assert np.abs(still - expected).max() < FLOAT32 * model_size(folder)


def test_several_roots_more_than_four_influences_no_names(tmp_path):
    folder = strip_folder(tmp_path / "strip", roots=2, influences=6, names=False)
    out = tmp_path / "strip.gltf"
    result = export("--model", folder, "--frames", 8, out)
    assert result.exit_code == 0, result.output
    assert_valid(out)
    doc = gltf_json(out)
    names = [node["name"] for node in doc["nodes"]]
    assert names == [f"joint{j}" for j in range(8)] + ["skeleton", "strip"]
    # The two joint trees under one untransformed common root, as glTF skins need.
    assert doc["nodes"][8] == {"name": "skeleton", "children": [0, 4]}
    assert doc["scenes"][0]["nodes"] == [8, 9]
    attributes = doc["meshes"][0]["primitives"][0]["attributes"]
    assert {"JOINTS_0", "WEIGHTS_0", "JOINTS_1", "WEIGHTS_1"} <= set(attributes)
    # An open strip is drawn from both sides, by skinrender and so by engines.
    assert doc["materials"][0]["doubleSided"] is True
    source, exported = load_model(folder), load_model(out)
    # The vertex no face uses is kept, with a stand-in unit normal.
    assert len(exported.parts[0].vertices) == 31
    assert exported.parts[0].normals[30].tolist() == [0.0, 0.0, 1.0]
    assert np.allclose(exported.joint_weights(exported.parts[0])[:, :8],
                       source.joint_weights(source.parts[0]), atol=1e-6)
    # As stored: float32 weights that sum to 1, unused slots on joint 0.
    stored = load_document(out)
    weights = np.hstack([stored.accessor(attributes[f"WEIGHTS_{s}"]) for s in (0, 1)])
    joints = np.hstack([stored.accessor(attributes[f"JOINTS_{s}"]) for s in (0, 1)])
    for kind, component in (("WEIGHTS", 5126), ("JOINTS", 5121)):    # float, unsigned byte
        assert {doc["accessors"][attributes[f"{kind}_{s}"]]["componentType"] for s in (0, 1)} \
            == {component}
    assert np.abs(weights.astype(np.float64).sum(axis=1) - 1).max() < 1e-7
    assert (weights > 0).sum(axis=1).max() == 6 and not np.any(joints[weights == 0])
    played = posed_frames(exported, exported.clip("walk"), np.arange(8) / 30)
    assert np.abs(played - walk_frames(source, 8)).max() < FLOAT32 * model_size(source)


@pytest.mark.skipif(not FAST_OGRE.exists(), reason="the shared corpus is absent")
def test_the_research_ogre_round_trips(tmp_path):
    """Five roots, 15 influences on some vertices, unreferenced interior vertices."""
    out = tmp_path / "fast.glb"
    assert export("--model", FAST_OGRE, "--frames", 20, out).exit_code == 0
    assert_valid(out)
    source, exported = load_model(FAST_OGRE), load_model(out)
    assert len(exported.parts[0].vertices) == len(source.parts[0].vertices) == 28837
    # Interior vertices, which no face uses, get a stand-in unit normal (glTF wants one).
    unused = np.setdiff1d(np.arange(28837), source.parts[0].faces)
    assert len(unused) == 28837 - 26155
    assert np.array_equal(exported.parts[0].normals[unused], np.tile([0.0, 0.0, 1.0],
                                                                     (len(unused), 1)))
    played = posed_frames(exported, exported.clip("walk"), np.arange(20) / 30)
    assert np.abs(played - walk_frames(source, 20)).max() < FLOAT32 * model_size(source)


def test_the_same_input_gives_the_same_bytes(tmp_path):
    for run in ("a", "b"):
        (tmp_path / run).mkdir()
        assert export("--model", "capsule", "--frames", 9, tmp_path / run / "c.glb").exit_code == 0
        assert export("--model", "capsule", "--frames", 9, tmp_path / run / "c.gltf").exit_code == 0
    for name in ("c.glb", "c.gltf", "c.bin"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()
    assert sorted(p.name for p in (tmp_path / "a").iterdir()) == ["c.bin", "c.glb", "c.gltf"]


def test_gltf_names_its_bin_and_both_hold_what_the_glb_holds(tmp_path):
    glb, gltf = tmp_path / "my ogre.glb", tmp_path / "my ogre.gltf"
    (tmp_path / "my ogre.bin").write_bytes(b"an earlier buffer, replaced")
    assert export("--model", "capsule", glb).exit_code == 0
    assert export("--model", "capsule", gltf).exit_code == 0
    assert_valid(glb, gltf)
    doc = gltf_json(gltf)
    assert doc["buffers"] == [{"byteLength": (tmp_path / "my ogre.bin").stat().st_size,
                               "uri": "my%20ogre.bin"}]
    a, b = load_model(glb), load_model(gltf)
    assert np.array_equal(a.parts[0].vertices, b.parts[0].vertices)
    times = np.linspace(0, 2, 7)
    assert np.array_equal(posed_frames(a, a.clip("walk"), times),
                          posed_frames(b, b.clip("walk"), times))


def test_exporting_the_ogre_takes_under_2_seconds(tmp_path):
    """Loading the folder and writing the file, as the command does (best of two)."""
    best = np.inf
    for _ in range(2):
        start = time.perf_counter()
        export_gltf(load_model("ogre"), tmp_path / "ogre.glb")
        best = min(best, time.perf_counter() - start)
    assert best < 2.0


def test_a_walk_of_the_exported_file_is_the_folders_walk(tmp_path):
    out = tmp_path / "ogre.glb"
    assert export("--model", "ogre", out).exit_code == 0
    folder, exported = load_model("ogre"), load_model(out)
    # The file's key poses make a walk again (skinrender walk --model ogre.glb).
    clip = walk_clip(exported)
    assert clip.name == "walk" and hasattr(clip, "key_poses")
    assert np.abs(walk_frames(exported, 16, 2.0) - walk_frames(folder, 16, 2.0)).max() \
        < FLOAT32 * model_size(folder)


def test_walk_keys_keep_one_hemisphere(tmp_path):
    """q and -q are one rotation; an engine interpolating component-wise (Blender) needs
    each key in the hemisphere of the one before. Here frames 2 and 3 of the walk swing a
    joint from -161.5 to +161.5 degrees: as slerp gives them, their quaternions point into
    opposite hemispheres."""
    from skinrender.formats import write_dmat
    from skinrender.quaternions import axis_angle_to_quaternion

    folder = strip_folder(tmp_path / "swing")
    angles = np.zeros((3, 8))
    angles[1:, 2] = np.radians([170.0, -170.0])
    poses = axis_angle_to_quaternion(np.broadcast_to([0.0, 0.0, 1.0], (3, 8, 3)), angles)
    write_dmat(folder / "pose.dmat", poses.reshape(3, -1).T)
    out = tmp_path / "swing.glb"
    assert export("--model", folder, "--frames", 5, "--cycles", 2, out).exit_code == 0
    assert_valid(out)
    doc, stored = gltf_json(out), load_document(out)
    (sampler,) = doc["animations"][0]["samplers"]
    keys = stored.accessor(sampler["output"])
    assert np.all(np.sum(keys[1:] * keys[:-1], axis=1) > 0)
    source, exported = load_model(folder), load_model(out)
    played = posed_frames(exported, exported.clip("walk"), np.arange(6) / 30)
    assert np.abs(played[:5] - walk_frames(source, 5, 2.0)).max() < FLOAT32 * model_size(source)
    assert np.abs(played[5] - played[0]).max() < FLOAT32 * model_size(source)


@pytest.mark.parametrize("top, component", [(65534, 5123), (65535, 5125)])
def test_indices_are_16_bit_while_they_fit(top, component):
    """65535 is glTF's primitive restart value for unsigned short: it needs 32 bits."""
    from skinrender.exporting.meshes import index_accessor
    from skinrender.gltf import GltfBuilder

    builder = GltfBuilder()
    index = index_accessor(builder, np.array([[0, 1, top]]))
    assert builder.json["accessors"][index]["componentType"] == component


def test_joint_indices_are_bytes_up_to_256_joints():
    from skinrender.exporting.meshes import influence_sets

    joints, weights = np.array([[3, 255]]), np.array([[0.25, 0.75]])
    ((small, w),) = influence_sets(joints, weights, 256)
    ((large, _),) = influence_sets(joints + 40, weights, 296)
    assert (small.dtype, large.dtype) == (np.uint8, np.uint16)
    assert small.tolist() == [[3, 255, 0, 0]] and large.tolist() == [[43, 295, 0, 0]]
    assert w.dtype == np.float32 and w.tolist() == [[0.25, 0.75, 0.0, 0.0]]
