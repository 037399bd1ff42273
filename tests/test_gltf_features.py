"""glTF features built in code: morph targets, eight influences, weight renormalization,
primitive modes, DQS on scaled joints, required extensions, and the glTF clip loader."""

from __future__ import annotations

import numpy as np
import pytest
from click.testing import CliRunner

from skinrender.animation import LocalPose
from skinrender.cli import main
from skinrender.errors import SkinrenderError
from skinrender.gltf import GltfBuilder
from skinrender.loading import load_model
from skinrender.posing import Poser

from .gltf_scenes import (add_channel, add_mesh, quat_xyzw, spec_skin, spec_world, strip,
                          write)

QUAD = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
QUAD_FACES = [[0, 1, 2], [0, 2, 3]]


def posed(model, clip=None, t: float = 0.0, method: str = "lbs"):
    poser = Poser(model, method)
    pose = LocalPose.rest(model.skeleton) if clip is None else \
        clip.sample(model.skeleton, np.array([t]))
    return poser.pose_frame(poser.world(pose), pose, 0)


def one_joint_scene(b: GltfBuilder, joint: dict | None = None) -> None:
    """Node 0: a joint (rotated 90 degrees about z); the meshes added next are skinned to it."""
    b.json["nodes"] = [{"name": "bone", "rotation": quat_xyzw([0, 0, 1], 90), **(joint or {})}]
    b.json["skins"] = [{"joints": [0]}]          # no inverse bind matrices: identities
    b.json["scenes"] = [{"nodes": [0]}]


# --- morph targets ----------------------------------------------------------------------

def morph_scene(tmp_path):
    b = GltfBuilder()
    one_joint_scene(b)
    lift = np.array([[0, 0, 1.0]] * 4)                    # target 0: the quad up by 1 in z
    stretch = QUAD * [1, 0, 0]                            # target 1: twice as wide
    tilt = np.array([[0.0, 1.0, 0.0]] * 4)                # target 0's normal delta
    add_mesh(b, QUAD, QUAD_FACES, [[0, 0, 1.0]] * 4, [[0, 0, 0, 0]] * 4, [[1, 0, 0, 0]] * 4,
             targets=[{"POSITION": lift, "NORMAL": tilt}, {"POSITION": stretch}],
             weights_default=[0.5, 0.0])
    b.json["nodes"] += [{"name": "mesh default", "mesh": 0, "skin": 0},
                        {"name": "node default", "mesh": 0, "skin": 0, "weights": [0.25, 1.0]}]
    b.json["scenes"][0]["nodes"] += [1, 2]
    clip = {"name": "breathe"}
    add_channel(b, clip, 1, "weights", [0, 1], [0.0, 0.0, 1.0, 0.5])
    b.json["animations"] = [clip]
    return write(b, tmp_path)


def test_morph_targets_apply_before_skinning(tmp_path):
    model = load_model(morph_scene(tmp_path))
    turn = spec_world([{"rotation": quat_xyzw([0, 0, 1], 90)}])[0]

    def expected(weights):
        base = QUAD + weights[0] * np.array([0, 0, 1.0]) + weights[1] * QUAD * [1, 0, 0]
        return spec_skin(base, [[0]] * 4, [[1.0]] * 4, [0], [np.eye(4)], [turn])
    mesh_default, node_default = posed(model)
    np.testing.assert_allclose(mesh_default.vertices, expected([0.5, 0.0]), atol=1e-6)
    np.testing.assert_allclose(node_default.vertices, expected([0.25, 1.0]), atol=1e-6)
    animated, untouched = posed(model, model.clip("breathe"), 0.5)
    np.testing.assert_allclose(animated.vertices, expected([0.5, 0.25]), atol=1e-6)
    np.testing.assert_allclose(untouched.vertices, node_default.vertices)
    # Normal deltas too: +z tilted by 0.5 of (0, 1, 0), then turned with the joint.
    normal = turn[:3, :3] @ (np.array([0, 0.5, 1.0]) / np.linalg.norm([0, 0.5, 1.0]))
    np.testing.assert_allclose(mesh_default.normals, np.tile(normal, (4, 1)), atol=1e-6)


def test_weights_channel_of_a_node_without_targets_is_an_error(tmp_path):
    b = GltfBuilder()
    one_joint_scene(b)
    clip = {}
    add_channel(b, clip, 0, "weights", [0, 1], [0.0, 1.0])
    b.json["animations"] = [clip]
    with pytest.raises(SkinrenderError, match=r"/animations/0/channels/0/target: .*morph targets"):
        load_model(write(b, tmp_path))


# --- influences ---------------------------------------------------------------------------

def chain_scene(joint_count: int = 8):
    """A chain of joints along x, each turned 10 degrees about z."""
    b = GltfBuilder()
    nodes = [{"name": f"j{k}", "translation": [0.0 if k == 0 else 1.0, 0, 0],
              "rotation": quat_xyzw([0, 0, 1], 10)} for k in range(joint_count)]
    for k in range(joint_count - 1):
        nodes[k]["children"] = [k + 1]
    b.json["nodes"] = nodes
    b.json["scenes"] = [{"nodes": [0, joint_count]}]
    return b, nodes


def test_eight_influences_and_renormalized_weights(tmp_path):
    b, nodes = chain_scene()
    bind = spec_world(nodes)
    inverse = np.array([np.linalg.inv(m) for m in bind])
    b.json["skins"] = [{"joints": list(range(8)),
                        "inverseBindMatrices": b.add_accessor(inverse.astype(np.float32))}]
    vertices, faces, _ = strip(rows=5, height=7.0)
    vertices = vertices[:, [1, 0, 2]]                       # along x, like the chain
    rng = np.random.default_rng(4)
    weights = rng.random((len(vertices), 8))
    weights[:3] *= 1.7 / weights[:3].sum(axis=1, keepdims=True)   # 3 vertices sum to 1.7
    weights[3:] /= weights[3:].sum(axis=1, keepdims=True)
    joints = np.tile(np.arange(8), (len(vertices), 1))
    add_mesh(b, vertices, faces, None, joints, weights)
    nodes.append({"name": "mesh", "mesh": 0, "skin": 0})
    model = load_model(write(b, tmp_path))
    assert model.parts[0].joints.shape == (len(vertices), 8)
    assert model.notices == ("3 vertices had skin weights that do not sum to 1; "
                             "renormalized (as three.js does)",)
    pose = {k: {"rotation": quat_xyzw([0, 0, 1], 10 + 5 * k)} for k in range(8)}
    clip = {"name": "curl"}
    for k in range(8):
        add_channel(b, clip, k, "rotation", [0.0], [pose[k]["rotation"]])
    b.json["animations"] = [clip]
    model = load_model(write(b, tmp_path, "curl"))
    expected = spec_skin(vertices, joints, weights.astype(np.float32), list(range(8)),
                         inverse.astype(np.float32), spec_world(nodes, pose))
    np.testing.assert_allclose(posed(model, model.clip("curl"))[0].vertices, expected,
                               atol=1e-5)


def test_the_weights_notice_reaches_stderr_once(tmp_path):
    b, nodes = chain_scene(2)
    b.json["skins"] = [{"joints": [0, 1]}]
    add_mesh(b, QUAD, QUAD_FACES, None, [[0, 1, 0, 0]] * 4, [[0.5, 0.6, 0, 0]] * 4)
    nodes.append({"mesh": 0, "skin": 0})
    path = write(b, tmp_path)
    result = CliRunner().invoke(main, ["pose", "--model", str(path), "--backend", "osmesa",
                                       "--size", "32x24", str(tmp_path / "p.png")])
    assert result.exit_code == 0, result.output
    notes = [line for line in result.stderr.splitlines() if "renormalized" in line]
    assert notes == [f"skinrender: note: {path}: 4 vertices had skin weights that do not "
                     "sum to 1; renormalized (as three.js does)"]


def test_a_joint_past_the_skin_is_an_error(tmp_path):
    b, nodes = chain_scene(2)
    b.json["skins"] = [{"joints": [0, 1]}]
    add_mesh(b, QUAD, QUAD_FACES, None, [[0, 2, 0, 0]] * 4, [[0.5, 0.5, 0, 0]] * 4)
    nodes.append({"mesh": 0, "skin": 0})
    with pytest.raises(SkinrenderError, match=r"/meshes/0/primitives/0/attributes/JOINTS_0: "
                                              r"vertex 0 uses joint 2, but the skin has 2"):
        load_model(write(b, tmp_path))


def test_an_index_past_the_vertices_is_an_error(tmp_path):
    b = GltfBuilder()
    add_mesh(b, QUAD, [[0, 1, 2], [0, 2, 4]])
    b.json["nodes"] = [{"mesh": 0}]
    b.json["scenes"] = [{"nodes": [0]}]
    with pytest.raises(SkinrenderError, match=r"/meshes/0/primitives/0/indices: index 4 "
                                              r"\(entry 5\) is past the 4 vertices"):
        load_model(write(b, tmp_path))


# --- DQS ----------------------------------------------------------------------------------

def test_dqs_on_a_scaled_joint_is_an_error_naming_it(tmp_path):
    b, nodes = chain_scene(2)
    b.json["skins"] = [{"joints": [0, 1]}]
    add_mesh(b, QUAD, QUAD_FACES, None, [[0, 1, 0, 0]] * 4, [[0.5, 0.5, 0, 0]] * 4)
    nodes.append({"mesh": 0, "skin": 0})
    clip = {"name": "grow"}
    add_channel(b, clip, 1, "scale", [0, 1], [[1, 1, 1], [1.5, 1.5, 1.5]])
    b.json["animations"] = [clip]
    path = write(b, tmp_path)
    out = tmp_path / "grow.gif"
    result = CliRunner().invoke(main, ["play", "--model", str(path), "--method", "dqs",
                                       "--backend", "osmesa", "--size", "32x24", str(out)])
    assert result.exit_code == 1
    assert "joint 'j1' (node 1) is scaled by" in result.output and "--method lbs" in result.output
    assert len(result.output.strip().splitlines()) == 1 and not out.exists()
    lbs = CliRunner().invoke(main, ["play", "--model", str(path), "--backend", "osmesa",
                                    "--size", "32x24", str(out)])
    assert lbs.exit_code == 0, lbs.output


def test_dqs_agrees_with_lbs_on_a_rigid_one_joint_skin(tmp_path):
    b = GltfBuilder()
    one_joint_scene(b)
    add_mesh(b, QUAD, QUAD_FACES, [[0, 0, 1.0]] * 4, [[0, 0, 0, 0]] * 4, [[1, 0, 0, 0]] * 4)
    b.json["nodes"].append({"mesh": 0, "skin": 0})
    b.json["scenes"][0]["nodes"].append(1)
    model = load_model(write(b, tmp_path))
    np.testing.assert_allclose(posed(model, method="dqs")[0].vertices,
                               posed(model)[0].vertices, atol=1e-12)


# --- primitive modes --------------------------------------------------------------------

def test_strips_and_fans_become_triangles_and_points_are_skipped(tmp_path):
    b = GltfBuilder()
    add_mesh(b, QUAD, [[0, 1, 3], [2, 0, 0]], mode=5)       # strip 0 1 3 2: two triangles
    add_mesh(b, QUAD, [[0, 1, 2], [3, 0, 0]], mode=6)       # fan 0 1 2 3
    add_mesh(b, QUAD, mode=0)                               # points
    # Strip and fan take 4 indices each.
    b.json["meshes"][0]["primitives"][0]["indices"] = b.add_accessor(
        np.array([0, 1, 3, 2], np.uint16))
    b.json["meshes"][1]["primitives"][0]["indices"] = b.add_accessor(
        np.array([0, 1, 2, 3], np.uint16))
    b.json["nodes"] = [{"mesh": 0}, {"mesh": 1}, {"mesh": 2}]
    b.json["scenes"] = [{"nodes": [0, 1, 2]}]
    model = load_model(write(b, tmp_path))
    strip_part, fan_part = model.parts
    np.testing.assert_array_equal(strip_part.faces, [[0, 1, 3], [1, 2, 3]])   # the spec's order
    np.testing.assert_array_equal(fan_part.faces, [[1, 2, 0], [2, 3, 0]])
    assert model.notices == ("skipped 1 primitive of points (skinrender draws triangles)",)
    # Both wind counter-clockwise seen from +z, like the quad.
    for part in model.parts:
        corners = part.vertices[part.faces]
        normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
        assert (normals[:, 2] > 0).all()


# --- extensions -------------------------------------------------------------------------

def test_a_required_extension_skinrender_lacks_is_named(tmp_path):
    b = GltfBuilder()
    add_mesh(b, QUAD, QUAD_FACES)
    b.json["nodes"] = [{"mesh": 0}]
    b.json["extensionsUsed"] = ["KHR_texture_basisu", "KHR_materials_variants"]
    b.json["extensionsRequired"] = ["KHR_texture_basisu"]
    with pytest.raises(SkinrenderError, match="extensionsRequired/0: KHR_texture_basisu "
                                              "is required but not supported"):
        load_model(write(b, tmp_path))
    b.json["extensionsRequired"] = []
    assert len(load_model(write(b, tmp_path, "optional")).parts) == 1   # optional: ignored


def test_texture_transform_moves_the_uvs(tmp_path):
    from .test_gltf_materials import textured_quad

    path = textured_quad(tmp_path, transform={"offset": [0.5, 0], "scale": [0.5, 1]})
    part = load_model(path).parts[0]
    np.testing.assert_allclose(part.texcoords[0], [[0.5, 1], [1, 1], [1, 0], [0.5, 0]])


# --- the CLI ------------------------------------------------------------------------------

def test_unknown_clip_lists_the_clips(tmp_path):
    from .gltf_scenes import rig_scene

    path = write(rig_scene()[0], tmp_path)
    for key in ("nope", "7"):
        out = tmp_path / "x.gif"
        result = CliRunner().invoke(main, ["play", "--model", str(path), "--clip", key,
                                           str(out)])
        assert result.exit_code == 2 and not out.exists()
        assert f"'{key}' is not a clip of scene; its clips are 0: move, 1: still" in result.output


def test_walk_on_a_file_without_key_poses_says_to_play(tmp_path):
    from .gltf_scenes import rig_scene

    path = write(rig_scene()[0], tmp_path)
    result = CliRunner().invoke(main, ["walk", "--model", str(path), str(tmp_path / "w.gif")])
    assert result.exit_code == 1 and "no key poses" in result.output and "play" in result.output


def test_info_describes_a_gltf_file(tmp_path):
    from .gltf_scenes import rig_scene

    path = write(rig_scene()[0], tmp_path)
    result = CliRunner().invoke(main, ["info", "--model", str(path)])
    assert result.exit_code == 0, result.output
    text = result.output
    assert "glTF 2.0" in text and "parts     4" in text and "skins     2" in text
    assert "0 legs: 2 joints: hip, knee" in text
    assert "0 move: 2 s, 4 channels, CUBICSPLINE, LINEAR, STEP" in text
    assert "ribbon /meshes/0/primitives/0: 18 vertices, 16 triangles" in text


def test_a_fifo_named_like_a_gltf_file_is_refused_without_waiting(tmp_path):
    import os

    fifo = tmp_path / "stranger.glb"
    os.mkfifo(fifo)
    with pytest.raises(SkinrenderError, match="stranger.glb: not a regular file"):
        load_model(fifo)
