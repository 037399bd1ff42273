"""glTF models built in code, posed by skinrender and by an independent reading of the
specification (tests/gltf_scenes.py): the scene graph, skinning, containers, clips."""

from __future__ import annotations

import numpy as np
import pytest

from skinrender.animation import Timeline
from skinrender.looks import View
from skinrender.loading import load_model
from skinrender.scene.single import bind_pose_shot, clip_instant_shot, posed_mesh
from skinrender.posing import Poser

from .gltf_scenes import quat_xyzw, rig_reference, rig_scene, write


@pytest.fixture(scope="module")
def rig(tmp_path_factory):
    builder, arrays = rig_scene()
    return write(builder, tmp_path_factory.mktemp("rig")), arrays


def posed_parts(model, clip=None, at: float = 0.0, method: str = "lbs") -> list[np.ndarray]:
    """Each drawn part's world-space vertices at ``at`` seconds of ``clip`` (bind pose
    without a clip)."""
    poser = Poser(model, method)
    if clip is None:
        from skinrender.animation import LocalPose

        pose = LocalPose.rest(model.skeleton)
    else:
        pose = clip.sample(model.skeleton, np.array([at]))
    return [p.vertices for p in poser.pose_frame(poser.world(pose), pose, 0)]


def test_parts_are_drawn_in_node_order_with_their_nodes(rig):
    path, _ = rig
    model = load_model(path)
    assert [(p.node, p.name) for p in model.parts] == [(4, "box"), (5, "ribbon"), (6, "box"),
                                                       (7, "quad")]
    assert [p.skin for p in model.parts] == [None, 0, None, 1]
    assert model.skeleton.names[8] == "outside" and len(model.skeleton) == 9
    assert [c.name for c in model.clips] == ["move", "still"]


def test_bind_pose_matches_the_specification(rig):
    """The skinned node's own transform is ignored; rigid parts sit at their node's world
    transform (a ``matrix`` node's included); missing inverse bind matrices are identities."""
    path, arrays = rig
    model = load_model(path)
    for ours, expected in zip(posed_parts(model), rig_reference(arrays)):
        np.testing.assert_allclose(ours, expected, atol=1e-5)


def reference_trs(t: float) -> dict:
    """The 'move' clip at time t, sampled by hand from the keys in gltf_scenes.rig_scene."""
    u = min(max(t, 0.0), 1.0)
    hip_x = 0.0 if t < 0.5 else 0.5 if t < 1 else 1.0
    s = min(max(t / 2, 0.0), 1.0)                                # the cubic's fraction
    h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
    scale = h00 * np.ones(3) + 2 * h10 * np.array([1, 0, 0]) + h01 * 2 * np.ones(3) \
        + 2 * h11 * np.array([0, 1, 0])
    outside = min(max((t - 0.5) / 1.0, 0.0), 1.0)
    return {3: {"rotation": quat_xyzw([0, 0, 1], 90 * u)}, 1: {"translation": [hip_x, 0, 0]},
            4: {"scale": list(scale)}, 8: {"rotation": quat_xyzw([0, 1, 0], 60 * outside)}}


@pytest.mark.parametrize("t", [0.0, 0.25, 0.5, 0.99, 1.0, 1.25, 2.0, 3.0, -0.5])
def test_animated_pose_matches_the_specification(rig, t):
    """LINEAR (slerp), STEP and CUBICSPLINE channels, a joint outside the scene, before the
    first key and after the last: every part where the specification puts it."""
    path, arrays = rig
    model = load_model(path)
    for ours, expected in zip(posed_parts(model, model.clip("move"), t),
                              rig_reference(arrays, reference_trs(t))):
        np.testing.assert_allclose(ours, expected, atol=1e-5)


def test_nodes_without_a_channel_keep_their_rest_transform(rig):
    path, arrays = rig
    model = load_model(path)
    pose = model.clip("move").sample(model.skeleton, np.array([0.7]))
    assert not pose.animated[[0, 2, 5, 6, 7]].any()
    np.testing.assert_allclose(Poser(model).world(pose)[0, 6],
                               Poser(model).world(model.clip("still").sample(
                                   model.skeleton, np.array([0.0])))[0, 6])


def test_clip_duration_and_time_are_the_files(rig):
    path, _ = rig
    model = load_model(path)
    move = model.clip("move")
    assert move.duration == pytest.approx(2.0)
    assert Timeline.play(move, 30).frames == 60
    assert model.clip(1) is model.clip("still") and model.clip("1").name == "still"
    assert model.clip("still").duration == 0.0 and Timeline.play(model.clip(1), 30).frames == 1


@pytest.mark.parametrize("form", ["embedded", "external"])
def test_every_container_gives_the_same_model(rig, tmp_path, form):
    path, arrays = rig
    builder, _ = rig_scene()
    other = write(builder, tmp_path, form=form)
    ours, theirs = load_model(path), load_model(other)
    for a, b in zip(posed_parts(ours, ours.clip("move"), 0.6),
                    posed_parts(theirs, theirs.clip("move"), 0.6)):
        np.testing.assert_array_equal(a, b)


def test_obj_holds_every_part_in_order_in_world_space(rig):
    path, arrays = rig
    model = load_model(path)
    vertices, faces, normals, normal_faces = posed_mesh(
        clip_instant_shot(model, model.clip("move"), 0.5, View((64, 48))))
    expected = np.concatenate(rig_reference(arrays, reference_trs(0.5)))
    np.testing.assert_allclose(vertices, expected, atol=1e-5)
    counts = [len(p.vertices) for p in model.parts]
    assert faces.max() == sum(counts) - 1 and faces[:12].max() == counts[0] - 1
    # The boxes and the quad have no NORMAL: one flat normal per face; the ribbon its own.
    assert len(normals) == 12 + len(model.parts[1].vertices) + 12 + 2
    assert (normal_faces[:12] == np.arange(12)[:, None]).all()
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-9)
    bind = posed_mesh(bind_pose_shot(model, View((64, 48))))[0]
    np.testing.assert_allclose(bind, np.concatenate(rig_reference(arrays)), atol=1e-5)


def test_skinned_normals_follow_the_joints(rig):
    """The file's normals (+z) turn with the knee: at 90 degrees about z they stay +z in
    the joint's frame, so the ribbon's normals are the Armature's +z throughout."""
    path, arrays = rig
    model = load_model(path)
    poser = Poser(model)
    pose = model.clip("move").sample(model.skeleton, np.array([1.0]))
    ribbon = poser.pose_frame(poser.world(pose), pose, 0)[1]
    armature_z = np.array([0.0, 0.0, 1.0])             # Armature rotates about z only
    np.testing.assert_allclose(ribbon.normals, np.tile(armature_z, (len(ribbon.normals), 1)),
                               atol=1e-6)


def test_joints_outside_the_scene_are_posed_and_noted(rig):
    path, _ = rig
    notices = load_model(path).notices
    assert notices == ("skin 1 has 1 joint outside the scene ('outside'); posed as the "
                       "file's nodes say (the glTF specification wants them in the scene)",)
