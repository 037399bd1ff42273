"""``skinrender export`` of glTF sources (the corpus, and a file built in code with morph
targets, STEP and CUBICSPLINE clips, a texture and a rigid part), key poses read back by
skinrender's glTF loader, and a second consumer: trimesh."""

from __future__ import annotations

import numpy as np
import pytest

from skinrender.animation import Channel, KeyframeClip
from skinrender.gltf.loader import key_poses
from skinrender.loading import load_model

from .conftest import CORPUS
from .export_helpers import (assert_valid, export, gltf_json, model_size, posed_frames,
                             walk_frames)
from .gltf_tools import skinned_builder

GLTF_CORPUS = sorted((CORPUS / "gltf").glob("**/*.gl*")) if (CORPUS / "gltf").exists() else []


def assert_same_clips(source, exported) -> None:
    """Clip for clip and channel for channel: the same keys, to float32."""
    assert [c.name for c in exported.clips] == [c.name for c in source.clips]
    for a, b in zip(source.clips, exported.clips):
        assert len(a.channels) == len(b.channels)
        for x, y in zip(a.channels, b.channels):
            assert (x.path, x.interpolation) == (y.path, y.interpolation)
            assert np.array_equal(x.times.astype(np.float32), y.times)
            values = x.values
            if x.path == "rotation" and x.interpolation != "CUBICSPLINE":   # q and -q alike
                values = values * np.sign(np.sum(values * y.values, axis=-1))[..., None]
            assert np.allclose(values, y.values, atol=1e-6)


def assert_same_frames(source, exported, clips=None) -> None:
    """Every clip, at keys and between them, poses the same vertices (to float32)."""
    size = model_size(source)
    for a, b in zip(source.clips, exported.clips):
        times = np.linspace(-0.1, a.duration + 0.1, 9)
        assert np.abs(posed_frames(source, a, times) - posed_frames(exported, b, times)).max() \
            < 1e-5 * size, a.name


@pytest.mark.skipif(not GLTF_CORPUS, reason="the shared corpus is absent")
def test_every_corpus_file_reexports_clean_and_plays_the_same(tmp_path):
    outs = []
    for path in GLTF_CORPUS:
        out = tmp_path / f"{path.stem}.glb"
        result = export("--model", path, out)
        assert result.exit_code == 0, result.output
        outs.append(out)
    # SimpleSkin.gltf itself fails the validator (joints outside the scene); its export not.
    assert_valid(*outs)
    for path, out in zip(GLTF_CORPUS, outs):
        # Each skinned mesh on an untransformed root node (glTF ignores its transform).
        doc = gltf_json(out)
        for n, node in enumerate(doc["nodes"]):
            assert "matrix" not in node                  # CesiumMan's matrices are TRS
            if "skin" in node:
                assert n in doc["scenes"][0]["nodes"], (path.name, n)
                assert not {"translation", "rotation", "scale", "matrix"} & set(node)
        source, exported = load_model(path), load_model(out)
        assert exported.skeleton.names[:len(source.skeleton)] == source.skeleton.names
        assert len(exported.parts) == len(source.parts)
        for a, b in zip(source.parts, exported.parts):
            assert np.array_equal(a.vertices.astype(np.float32), b.vertices)
            assert np.array_equal(a.faces, b.faces)
            assert (a.normals is None) == (b.normals is None)      # Fox: flat, as it was
            if a.material.texture is not None:
                assert np.array_equal(a.material.texture.image, b.material.texture.image)
                assert np.allclose(a.texcoords[a.material.texcoord],
                                   b.texcoords[b.material.texcoord], atol=1e-7)
        assert_same_clips(source, exported)
        assert_same_frames(source, exported)


def built_source(tmp_path):
    """skinned_builder's quad (texture, morph target, LINEAR/STEP/weights clip, a camera)
    plus a CUBICSPLINE clip and a rigid triangle on a moved node."""
    b = skinned_builder()
    attributes = b.json["meshes"][0]["primitives"][0]["attributes"]
    attributes["TEXCOORD_1"] = b.add_accessor(np.array([[0, 0], [0.5, 0], [0.5, 0.5], [0, 0.5]],
                                                       np.float32), target=34962)
    attributes["COLOR_0"] = b.add_accessor(np.array([[1, 0, 0, 1], [0, 1, 0, 1], [0, 0, 1, 0.5],
                                                    [1, 1, 1, 1]], np.float32), target=34962)
    b.json["materials"][0].update(alphaMode="MASK", alphaCutoff=0.25, doubleSided=True,
                                  name="cut")
    times = b.add_accessor(np.array([0.0, 0.8], np.float32), min_max=True)
    spline = b.add_accessor(np.array([[0, 0, 0], [0, 0, 0], [0.5, 0, 0],
                                      [1, 0, 0], [0.2, 0.3, 0], [0, 0, 0]], np.float32))
    b.add("animations", {"name": "spline", "samplers": [
        {"input": times, "output": spline, "interpolation": "CUBICSPLINE"}],
        "channels": [{"sampler": 0, "target": {"node": 1, "path": "translation"}}]})
    triangle = b.add_accessor(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32),
                              min_max=True, target=34962)
    b.add("meshes", {"name": "flag", "primitives": [{"attributes": {"POSITION": triangle}}]})
    b.json["nodes"][0]["children"].append(b.add("nodes", {"name": "pole", "mesh": 1,
                                                          "translation": [0.0, 2.0, 0.0]}))
    path = tmp_path / "built.glb"
    path.write_bytes(b.to_glb())
    return path


def test_a_source_with_morphs_texture_splines_and_a_rigid_part(tmp_path):
    source_path = built_source(tmp_path)
    out = tmp_path / "again.gltf"
    assert export("--model", source_path, out).exit_code == 0
    # The one info: TEXCOORD_1 is kept, although no material skinrender writes reads it
    # (UV sets are vertex data, kept whole; the maps that might use it are not written).
    assert_valid(out, notes=("2 UNUSED_OBJECT /meshes/0/primitives/0/attributes/TEXCOORD_1:",))
    source, exported = load_model(source_path), load_model(out)
    assert_same_clips(source, exported)
    assert_same_frames(source, exported)
    doc = gltf_json(out)
    quad, pole = exported.parts
    # The skinned quad stays on its (root, untransformed) node; the rigid triangle on its
    # translated node, under its parent; the camera is gone.
    nodes = doc["nodes"]
    assert nodes[3] == {"name": "quad", "mesh": 0, "skin": 0}
    assert nodes[4]["mesh"] == 1 and nodes[4]["translation"] == [0.0, 2.0, 0.0]
    assert 4 in nodes[0]["children"] and "camera" not in nodes[0] and "cameras" not in doc
    assert np.array_equal(quad.morph_positions, source.parts[0].morph_positions)
    assert doc["meshes"][0]["weights"] == [0.0]
    weights = [c for a in doc["animations"] for c in a["channels"]
               if c["target"]["path"] == "weights"]
    assert [c["target"]["node"] for c in weights] == [3]
    # The texture (re-encoded as PNG) gives the same pixels; sampler and factors kept.
    assert np.array_equal(quad.material.texture.image, source.parts[0].material.texture.image)
    assert doc["images"][0]["mimeType"] == "image/png"
    assert doc["samplers"] == [{"magFilter": 9729, "minFilter": 9987}]
    assert (quad.material.metallic, quad.material.roughness) == (0.0, 1.0)
    assert doc["materials"][0] == {"name": "cut", "alphaMode": "MASK", "alphaCutoff": 0.25,
                                   "doubleSided": True, "pbrMetallicRoughness": {
                                       "baseColorTexture": {"index": 0}, "metallicFactor": 0.0}}
    # Every UV set and the vertex colours, as they were.
    assert len(quad.texcoords) == 2
    for a, b in zip(source.parts[0].texcoords, quad.texcoords):
        assert np.array_equal(a, b)
    assert np.array_equal(quad.colors, source.parts[0].colors)
    assert pole.normals is None and pole.node == 4


def test_the_loader_reads_pose_clips_as_key_poses():
    from skinrender.model import Skeleton

    rest = np.tile([1.0, 0.0, 0.0, 0.0], (3, 1))
    skeleton = Skeleton(names=("a", "b", "c"), parents=np.array([-1, 0, 1]),
                        translations=np.zeros((3, 3)), rotations=rest, scales=np.ones((3, 3)),
                        rest_local=np.tile(np.eye(4), (3, 1, 1)))
    turn = np.array([[0.0, 1.0, 0.0, 0.0]])

    def pose(name, node=1, path="rotation", keys=1):
        values = np.repeat(turn, keys, 0) if path == "rotation" else np.zeros((keys, 3))
        return KeyframeClip(name, (Channel(node, path, np.arange(keys, dtype=float), values),))

    poses = key_poses(skeleton, (pose("walk", keys=3), pose("pose2", node=2), pose("pose1")))
    assert poses.shape == (2, 3, 4)
    assert np.array_equal(poses[0], [rest[0], turn[0], rest[2]])    # rest where no channel
    assert np.array_equal(poses[1], [rest[0], rest[1], turn[0]])
    # Counted from pose1 up to the first missing number; only single-key rotation clips.
    assert key_poses(skeleton, (pose("pose2"), pose("pose3"))) is None
    assert len(key_poses(skeleton, (pose("pose1"), pose("pose3")))) == 1
    assert key_poses(skeleton, (pose("pose1", keys=2),)) is None
    assert key_poses(skeleton, (pose("pose1", path="translation"),)) is None
    assert key_poses(skeleton, (pose("pose01"), pose("Pose1"))) is None


def test_walk_and_pose_on_an_exported_file_work_as_on_the_folder(tmp_path):
    from skinrender.scene.frames import render_still
    from skinrender.looks import View
    from skinrender.scene.single import key_pose_shot

    out = tmp_path / "capsule.glb"
    assert export("--model", "capsule", out).exit_code == 0
    from click.testing import CliRunner

    from skinrender.cli import main

    result = CliRunner().invoke(main, ["walk", "--model", str(out), "--frames", "3", "--size",
                                       "32x24", "--backend", "osmesa", str(tmp_path / "w.gif")])
    assert result.exit_code == 0, result.output
    folder, exported = load_model("capsule"), load_model(out)
    assert np.abs(walk_frames(exported, 6) - walk_frames(folder, 6)).max() < 1e-5 * 2.6
    # What skinrender draws of the file is what it draws of the folder: same camera, the
    # same grey, culling and normals.
    view = View((80, 60), backend="osmesa")
    a = render_still(key_pose_shot(folder, 2, view)).astype(int)
    b = render_still(key_pose_shot(exported, 2, view)).astype(int)
    assert (a.min(axis=2) < 250).sum() > 300                      # the capsule is in view
    assert np.abs(a - b).max() <= 2


def test_a_gltf_without_pose_clips_still_has_no_walk(tmp_path):
    source = built_source(tmp_path)
    model = load_model(source)
    assert model.key_poses is None
    from skinrender.errors import SkinrenderError
    from skinrender.scene.single import walk_clip

    with pytest.raises(SkinrenderError, match="no key poses to walk between"):
        walk_clip(model)


@pytest.mark.parametrize("suffix", [".glb", ".gltf"])
def test_trimesh_reads_the_scene(tmp_path, suffix):
    import trimesh

    out = tmp_path / f"ogre{suffix}"
    assert export("--model", "ogre", out).exit_code == 0
    folder = load_model("ogre")
    scene = trimesh.load(out, process=False)
    assert isinstance(scene, trimesh.Scene)
    (geometry,) = scene.geometry.values()
    # Every vertex in the folder's order (none merged), the faces as they are, and the
    # skeleton's nodes by name.
    assert np.abs(geometry.vertices - folder.parts[0].vertices).max() < 1e-6
    assert np.array_equal(geometry.faces, folder.parts[0].faces)
    assert set(folder.skeleton.names) <= set(scene.graph.nodes)
    # The clips, by name and duration, as the file declares them.
    doc = gltf_json(out)
    durations = {a["name"]: max(doc["accessors"][s["input"]]["max"][0] for s in a["samplers"])
                 for a in doc["animations"]}
    assert durations == {"walk": 2.0, "pose1": 0.0, "pose2": 0.0, "pose3": 0.0}


def test_a_shearing_matrix_is_kept_as_it_is(tmp_path):
    """A matrix no TRS can give (glTF forbids it; skinrender draws it) stays a matrix."""
    from skinrender.gltf import GltfBuilder

    b = GltfBuilder()
    triangle = b.add_accessor(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32),
                              min_max=True, target=34962)
    b.add("meshes", {"primitives": [{"attributes": {"POSITION": triangle}}]})
    shear = np.eye(4)
    shear[0, 1] = 0.5
    b.add("nodes", {"name": "sheared", "mesh": 0, "matrix": shear.T.reshape(-1).tolist()})
    b.add("scenes", {"nodes": [0]})
    source = tmp_path / "shear.glb"
    source.write_bytes(b.to_glb())
    assert export("--model", source, tmp_path / "out.glb").exit_code == 0
    node = gltf_json(tmp_path / "out.glb")["nodes"][0]
    assert node == {"name": "sheared", "mesh": 0, "matrix": shear.T.reshape(-1).tolist()}
    a, c = load_model(source), load_model(tmp_path / "out.glb")
    assert np.array_equal(a.skeleton.rest_local, c.skeleton.rest_local)


def test_a_file_with_nothing_binary_writes_no_bin(tmp_path):
    from skinrender.gltf import GltfBuilder

    b = GltfBuilder()
    b.add("nodes", {"name": "empty", "translation": [1.0, 0.0, 0.0], "children": [1]})
    b.add("nodes", {"name": "leaf", "rotation": [0.0, 0.0, 1.0, 0.0]})
    b.add("scenes", {"nodes": [0]})
    source = tmp_path / "nodes.gltf"
    source.write_text(b.to_gltf_embedded())
    (tmp_path / "out").mkdir()
    assert export("--model", source, tmp_path / "out" / "again.gltf").exit_code == 0
    assert [p.name for p in (tmp_path / "out").iterdir()] == ["again.gltf"]
    # The leaf is empty in the source too: kept, as the node hierarchy is.
    assert_valid(tmp_path / "out" / "again.gltf", notes=("2 NODE_EMPTY /nodes/1:",))
    doc = gltf_json(tmp_path / "out" / "again.gltf")
    assert "buffers" not in doc
    assert doc["nodes"] == [{"name": "empty", "translation": [1.0, 0.0, 0.0], "children": [1]},
                            {"name": "leaf", "rotation": [0.0, 0.0, 1.0, 0.0]}]


def test_morph_targets_are_sparse_where_few_vertices_move_and_keep_their_names(tmp_path):
    """A target that moves at most half of the vertices is written as sparse accessors of
    just those (the fish's mouth moves 829 of 4,776); one that moves more, whole. The
    targets' names go in the mesh's extras.targetNames."""
    import dataclasses

    from skinrender.exporting import build_gltf

    source = load_model(built_source(tmp_path))
    quad = source.parts[0]
    few = np.zeros((2, 4, 3))
    few[0, 2] = (0.0, 0.5, 0.0)                      # target 0: one vertex of 4
    few[1] = (0.0, 0.0, 0.25)                        # target 1: all of them
    moved = dataclasses.replace(quad, morph_positions=few, morph_normals=None,
                                morph_weights=np.zeros(2), morph_names=("lift", "push"))
    model = dataclasses.replace(source, parts=(moved, *source.parts[1:]), clips=())
    out = tmp_path / "sparse.glb"
    out.write_bytes(build_gltf(model).to_glb())
    assert_valid(out, notes=("2 UNUSED_OBJECT /meshes/0/primitives/0/attributes/TEXCOORD_1:",))
    doc = gltf_json(out)
    mesh = doc["meshes"][0]
    assert mesh["extras"] == {"targetNames": ["lift", "push"]}
    lift, push = (doc["accessors"][t["POSITION"]] for t in mesh["primitives"][0]["targets"])
    assert "bufferView" not in lift and lift["sparse"]["count"] == 1
    assert "sparse" not in push and "bufferView" in push
    assert lift["min"] == [0.0, 0.0, 0.0] and lift["max"] == [0.0, 0.5, 0.0]
    back = load_model(out).parts[0]
    np.testing.assert_array_equal(back.morph_positions, few)
    assert back.morph_normals is None
    assert back.morph_names == ("lift", "push")           # read back, so kept by a re-export
    again = tmp_path / "again.glb"
    again.write_bytes(build_gltf(load_model(out)).to_glb())
    assert gltf_json(again)["meshes"][0]["extras"] == {"targetNames": ["lift", "push"]}


@pytest.mark.parametrize("names", [["only one"], "lift", ["lift", 2]])
def test_target_names_that_are_not_one_string_per_target_are_passed_over(tmp_path, names):
    """extras are free-form: a targetNames that is not a name per target leaves the
    targets unnamed, with a notice, as three.js and Blender still load the file."""
    import dataclasses

    from skinrender.exporting import build_gltf

    source = load_model(built_source(tmp_path))
    moved = dataclasses.replace(source.parts[0], morph_positions=np.zeros((2, 4, 3)),
                                morph_normals=None, morph_weights=np.zeros(2),
                                morph_names=("lift", "push"))
    model = dataclasses.replace(source, parts=(moved, *source.parts[1:]), clips=())
    builder = build_gltf(model)
    builder.json["meshes"][0]["extras"]["targetNames"] = names
    out = tmp_path / "names.glb"
    out.write_bytes(builder.to_glb())
    back = load_model(out)
    assert back.parts[0].morph_names == ()
    assert "/meshes/0/extras/targetNames is not 2 names (one per morph target): the " \
        "targets are left unnamed" in back.notices


def test_info_keeps_a_strangers_names_on_their_lines(tmp_path):
    """Morph target and mesh names with newlines and control characters are listed
    escaped: each line of info is one line, and no control byte reaches the terminal."""
    import dataclasses

    from click.testing import CliRunner

    from skinrender.cli import main
    from skinrender.exporting import build_gltf

    source = load_model(built_source(tmp_path))
    moved = dataclasses.replace(source.parts[0], morph_positions=np.zeros((2, 4, 3)),
                                morph_normals=None, morph_weights=np.zeros(2),
                                morph_names=("a\nb", "\x1b[31mred\x00"), name="quad\r\nx")
    model = dataclasses.replace(source, parts=(moved, *source.parts[1:]), clips=())
    out = tmp_path / "names.glb"
    out.write_bytes(build_gltf(model).to_glb())
    result = CliRunner().invoke(main, ["info", "--model", str(out)])
    assert result.exit_code == 0, result.output
    assert not any(c in result.output for c in "\r\x1b\x00")
    line = next(ln for ln in result.output.splitlines() if "2 morph targets" in ln)
    assert line.endswith(r"2 morph targets (a\nb, \x1b[31mred\x00)")
    assert r"quad\r\nx" in line
