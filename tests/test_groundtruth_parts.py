"""Part labels: the heaviest joint of each triangle, grouped by a parts map, drawn per
pixel; against the heaviest joint of the nearest posed vertex, a dense reference, a rig
with rigid parts, and maps that are wrong in every way the reader names."""

from __future__ import annotations

import json

import numpy as np
import pytest

from skinrender.annotations import to_camera
from skinrender.errors import FormatError
from skinrender.groundtruth.parts import (PartLabels, default_parts, heaviest_joints,
                                          mapped_parts, read_parts_map, write_labels)
from skinrender.loading import load_model

from .gltf_scenes import rig_scene, write
from .groundtruth_tools import FOX, back_projected, play_run, walk_run


@pytest.fixture(scope="module")
def ogre():
    return load_model("ogre")


def dense_heaviest(model, part) -> np.ndarray:
    """The reference: (V, J) dense weights summed over each face's corners, argmax."""
    summed = model.joint_weights(part)[part.faces].sum(axis=1)
    return summed.argmax(axis=1)


@pytest.mark.parametrize("name", ["ogre", "fish", "fox"])
def test_each_triangle_goes_to_its_heaviest_joint(name):
    path = FOX if name == "fox" else name
    if name == "fox" and not FOX.exists():
        pytest.skip("no corpus Fox here")
    model = load_model(path)
    for part in model.parts:
        assert np.array_equal(heaviest_joints(model, part), dense_heaviest(model, part))
    labels = default_parts(model)
    assert labels.names == model.joint_names
    assert len(labels.triangle_part) == model.face_count


@pytest.mark.parametrize("name", ["ogre", "fox"])
def test_labels_agree_with_the_heaviest_joint_of_the_nearest_posed_vertex(name):
    """Each pixel's point (back-projected from the depth pass, not the triangle pass) is
    nearest some posed vertex; that vertex's heaviest joint is the pixel's label but near
    the borders between joints: on the dense ogre (26,000 vertices) for over 90 % of the
    pixels; on the Fox, whose 576 large triangles often have corners of different
    heaviest joints, for three quarters."""
    if name == "fox" and not FOX.exists():
        pytest.skip("no corpus Fox here")
    run = walk_run("ogre", frames=8) if name == "ogre" else play_run(FOX, clip="Run")
    try:
        frame = run.frame(3)
        labels = default_parts(run.model).image(frame.samples)
    finally:
        run.close()
    model = run.model
    surface = frame.depth > 0
    assert labels.dtype == np.uint8 and not labels[~surface].any()
    assert np.array_equal(labels > 0, surface)
    to_cam = frame.samples.world_to_camera
    points = back_projected(frame.depth)[surface]
    vertices = np.concatenate([to_camera(p.vertices[m.drawn], to_cam)
                               for p, m in zip(frame.posed, model.parts)])
    heaviest = np.concatenate([model.joint_weights(m)[m.drawn].argmax(axis=1)
                               for m in model.parts])
    # |p - v|² = |p|² - 2 p · v + |v|²: the argmin needs only the last two, a product
    lengths = (vertices ** 2).sum(axis=1)
    nearest = np.concatenate([np.argmin(lengths - 2.0 * chunk @ vertices.T, axis=1)
                              for chunk in np.array_split(points, 1 + len(points) // 512)])
    agree = (labels[surface] - 1) == heaviest[nearest]
    assert len(np.unique(labels[surface])) >= 8
    assert agree.mean() > (0.9 if name == "ogre" else 0.7), agree.mean()
    # A label off by one part (the joints' order) agrees far less.
    shifted = (labels[surface] % model.joint_count) == heaviest[nearest]
    assert shifted.mean() < 0.5 * agree.mean()


def test_rigid_parts_follow_their_nodes_nearest_joint(tmp_path):
    """The rig scene: a box under the knee (through a node that is no joint) is the knee's;
    a box at a root with no joint above it is a part of its own, named after its node,
    after the joints' parts; the skinned ribbon's triangles go to hip or knee."""
    builder, _ = rig_scene()
    model = load_model(write(builder, tmp_path))
    labels = default_parts(model)
    assert labels.names == (*model.joint_names, "prop")
    per_part = np.split(labels.triangle_part, np.cumsum([len(p.faces) for p in model.parts])[:-1])
    knee = model.joint_names.index("knee")
    by_node = {model.skeleton.names[p.node] if p.skin is None else "skinned " + p.name: parts
               for p, parts in zip(model.parts, per_part)}
    assert set(by_node["tip"]) == {knee}
    assert set(by_node["prop"]) == {len(model.joint_names)}
    assert set(by_node["skinned ribbon"]) == {model.joint_names.index("hip"), knee}


def ogre_map(tmp_path, mapping, name="parts.json"):
    path = tmp_path / name
    path.write_text(mapping if isinstance(mapping, str) else json.dumps(mapping))
    return path


def test_a_map_groups_joints_and_the_unlisted_follow_their_ancestors(tmp_path, ogre):
    """The ogre in three parts: its root, its left arm (from the clavicle down) and its
    head (from the neck down, its ears and jaw too); every other joint goes with the
    root, its nearest listed ancestor."""
    model = ogre
    mapping = {"body": ["root"], "left arm": ["clavicle_l"], "head": ["neck"]}
    labels = mapped_parts(model, read_parts_map(ogre_map(tmp_path, mapping)), "parts.json")
    assert labels.names == ("body", "left arm", "head")
    parents, names = model.joint_parents, model.joint_names
    joint_part = np.zeros(model.joint_count, dtype=int)
    for j in range(model.joint_count):           # the reference: walk up to a listed joint
        k = j
        while names[k] not in ("root", "clavicle_l", "neck"):
            k = parents[k]
        joint_part[j] = ["root", "clavicle_l", "neck"].index(names[k])
    assert joint_part[names.index("thumb_l")] == 1 and joint_part[names.index("jaw")] == 2
    default = default_parts(model).triangle_part
    assert np.array_equal(labels.triangle_part, joint_part[default])
    assert np.bincount(labels.triangle_part).min() > 1000


@pytest.mark.parametrize("text, where, phrase", [
    ('{"a": ["nope"]}', "/a/0", "no joint 'nope'"),
    ('{"a": [ROOT], "b": [ROOT]}', "/b/0", "in two parts"),
    ('{"a": [ROOT], "a": [OTHER]}', "/a", "given twice"),
    ('{"": [ROOT]}', "/", "a part needs a name"),
    ('{"a": []}', "/a", "must list its joints"),
    ('{"a/b~": 3}', "/a~1b~0", "must list its joints"),
    ('{"a": [ROOT, 7]}', "/a/1", "a joint name is a string"),
    ('["x"]', None, "a parts map is a JSON object"),
    ('{"a": [ROOT]', None, "not JSON"),
    ('{"a": ' + "[" * 100_000, None, "not JSON: nested too deeply"),
    ('{"a": [NaN]}', None, "not JSON: NaN is not a JSON number"),
    ('{"a": [OTHER]}', None, "1 joint(s) neither listed nor under a listed joint: 'root'"),
])
def test_a_bad_map_is_one_line_naming_the_file_and_the_place(tmp_path, ogre, text, where,
                                                             phrase):
    model = ogre
    text = text.replace("ROOT", '"root"').replace("OTHER", '"pelvis"')
    path = ogre_map(tmp_path, text)
    with pytest.raises(FormatError) as caught:
        mapped_parts(model, read_parts_map(path), str(path))
    message = str(caught.value)
    assert "\n" not in message and message.startswith(str(path)) and phrase in message
    if where:
        assert f": {where}: " in message


def test_labels_are_8_bit_up_to_255_parts_and_16_bit_beyond(tmp_path):
    from PIL import Image

    for count, dtype, mode in ((255, np.uint8, "L"), (256, np.uint16, "I;16"),
                               (70000 // 2, np.uint16, "I;16")):
        parts = PartLabels(tuple(f"p{i}" for i in range(count)), np.zeros(0, np.int64))
        assert parts.dtype == dtype
        labels = (np.arange(48 * 64).reshape(48, 64) % (count + 1)).astype(dtype)
        write_labels(tmp_path / f"{count}.png", labels)
        read = Image.open(tmp_path / f"{count}.png")
        assert read.mode == mode and np.array_equal(np.asarray(read), labels)
        assert np.asarray(read).dtype == dtype
