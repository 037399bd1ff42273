"""The bones mesh: closed and outward bone by bone, never sharing a vertex, sized with
the skeleton, coloured by side, following the joints when posed; and BVH models and an
animation-only glTF file drawn with it."""

from __future__ import annotations

import numpy as np
import pytest
from click.testing import CliRunner

from skinrender.bones import (LEFT, RIGHT, SIDES, bones_part, colours_of, side,
                              skeleton_bones)
from skinrender.formats.bvh_model import model_from_bvh
from skinrender.cli import main
from skinrender.formats.bvh import parse_bvh
from skinrender.rendering.parts import encloses_volume, is_closed_oriented
from skinrender.srgb import linear_rgba

from .bvh_helpers import SIMPLE, skinrender_positions
from .conftest import CORPUS

MOTION_ONLY = CORPUS / "gltf-motion" / "Med_MovementBasic.glb"
CMU = CORPUS / "bvh" / "cmu_01_01_mb.bvh"


def simple_model():
    return model_from_bvh(parse_bvh("take.bvh", SIMPLE.encode()), name="take")


def solids(part):
    """Each bone or ball's (vertex indices, faces): the connected pieces of the part."""
    f = part.faces
    label = np.arange(len(part.vertices))
    while True:                   # each vertex takes the least label of its faces
        least = label[f].min(axis=1)
        new = label.copy()
        np.minimum.at(new, f.reshape(-1), np.repeat(least, 3))
        if np.array_equal(new, label):
            break
        label = new
    return [(np.flatnonzero(label == k), f[label[f[:, 0]] == k]) for k in np.unique(label)]


def test_every_bone_is_its_own_closed_outward_solid():
    part = simple_model().parts[0]
    pieces = solids(part)
    # Hips -> Spine, Hips -> LeftLeg, and the two End Sites.
    assert len(pieces) == 4
    for vertices, faces in pieces:
        assert len(vertices) == SIDES + 2
        assert is_closed_oriented(faces) and encloses_volume(part.vertices, faces)
    assert len(np.unique(part.faces)) == len(part.vertices)       # every vertex drawn


def test_zero_length_bones_are_left_out_and_leaves_get_a_ball():
    positions = np.array([[0, 0, 0], [0, 0, 0], [0, 1, 0], [1, 1, 0.0]])
    part = bones_part(positions, np.array([-1, 0, 1, 1]), ["a", "b", "c", "d"])
    assert np.isfinite(part.vertices).all()
    pieces = solids(part)
    # b->c and b->d; a ball at each joint no drawn bone leaves: the leaves c and d, and a
    # (its one bone, to b, has no length).
    assert len(pieces) == 5
    for _, faces in pieces:
        assert is_closed_oriented(faces) and encloses_volume(part.vertices, faces)
    lone = bones_part(np.zeros((1, 3)), np.array([-1]), ["root"])
    assert len(lone.faces) and np.isfinite(lone.vertices).all()


def test_the_same_skeleton_at_any_scale_gives_the_same_bones_scaled():
    model = simple_model()
    positions = skinrender_positions(model, [0.0])[0]
    parents, names = model.skeleton.parents, model.skeleton.names
    metre = bones_part(positions, parents, names)
    for scale in (0.01, 1000.0):
        scaled = bones_part(positions * scale, parents, names)
        np.testing.assert_allclose(scaled.vertices, metre.vertices * scale, rtol=1e-12,
                                   atol=1e-12 * scale)


def test_sides_from_names():
    for name in ("LeftUpLeg", "leftEye", "UpperLeg_L", "upperarm.l", "lShldr", "LHipJoint",
                 "mixamorig:LeftHand"):
        assert side(name) == 1, name
    for name in ("RightArm", "LowerArm_R", "foot.r", "rCollar", "RHipJoint", "r_hand"):
        assert side(name) == -1, name
    for name in ("Hips", "LowerBack", "Root", "head", "Spine1", "Rig_Medium", "joint_Root"):
        assert side(name) == 0, name


def test_bones_are_coloured_by_side():
    part = simple_model().parts[0]
    left = linear_rgba(np.array([LEFT]))[0]
    centre, blue, orange = colours_of(np.array([0, 1, -1]))
    np.testing.assert_array_equal(blue, left)
    assert not np.allclose(orange, blue) and not np.allclose(centre, blue)
    # LeftLeg's bone and its End Site are blue; the spine's two are the centre's.
    colours = {tuple(part.colors[v[0]]) for v, _ in solids(part)}
    assert colours == {tuple(blue), tuple(centre)}
    assert linear_rgba(np.array([RIGHT]))[0].tolist() == orange.tolist()


def test_bones_follow_their_joints_when_posed():
    from skinrender.animation import LocalPose
    from skinrender.posing import Poser

    model = simple_model()
    part = model.parts[0]
    assert (part.weights == 1).all() and part.joints.shape == (len(part.vertices), 1)
    poser = Poser(model)
    times = np.array([0.0, 0.5, 1.0])
    joints = skinrender_positions(model, times)
    for f, t in enumerate(times):
        pose = model.clips[0].sample(model.skeleton, np.array([t]))
        world = poser.world(pose)
        vertices = next(iter(poser.pose_frame(world, pose, 0))).vertices
        for vertex_ids, _ in solids(part)[:2]:       # the bones between joints
            head, tip = vertices[vertex_ids[0]], vertices[vertex_ids[-1]]
            heads = np.linalg.norm(joints[f] - head, axis=1)
            tips = np.linalg.norm(joints[f] - tip, axis=1)
            assert heads.min() < 1e-12 and tips.min() < 1e-12
    assert LocalPose.rest(model.skeleton).rotations.shape == (1, 3, 4)


@pytest.mark.skipif(not MOTION_ONLY.exists(), reason="no shared corpus")
def test_an_animation_only_gltf_draws_its_skeleton_as_bones():
    from skinrender.loading import load_model

    model = load_model(MOTION_ONLY)
    assert [p.name for p in model.parts] == ["bones"]
    assert model.skins[-1].name == "bones" and len(model.clips) == 11
    assert any("drawn as bones" in n for n in model.notices)
    assert is_closed_oriented(model.parts[0].faces)
    skins, part = skeleton_bones(model.skeleton, model.skins[:-1])
    np.testing.assert_array_equal(part.vertices, model.parts[0].vertices)


def render(tmp_path, *args):
    result = CliRunner().invoke(main, list(args), prog_name="skinrender")
    assert result.exit_code == 0, result.output
    return result


def image(path):
    from PIL import Image

    return np.asarray(Image.open(path).convert("RGB")).astype(int)


@pytest.mark.skipif(not CMU.exists(), reason="no shared corpus")
def test_a_bvh_renders_lit_on_a_floor_in_its_side_colours(tmp_path):
    out = tmp_path / "frames"
    out.mkdir()
    render(tmp_path, "play", "--model", str(CMU), "--frames", "2", "--floor", "--size", "160x120",
           str(out) + "/")
    frames = sorted(out.iterdir())
    assert len(frames) == 2
    pixels = image(frames[1])
    r, g, b = pixels[..., 0], pixels[..., 1], pixels[..., 2]
    assert ((b - r > 60) & (b - g > 30)).sum() > 20       # blue: the left side
    assert ((r - b > 60) & (r - g > 30)).sum() > 20       # orange: the right side
    assert (np.abs(image(frames[0]) - pixels).max(axis=2) > 40).sum() > 20   # it moves


@pytest.mark.skipif(not MOTION_ONLY.exists(), reason="no shared corpus")
def test_the_animation_only_gltf_renders(tmp_path):
    out = tmp_path / "manny.png"
    render(tmp_path, "pose", "--model", str(MOTION_ONLY), "--clip", "5", "--at", "0.3",
           "--size", "96x72", str(out))
    pixels = image(out)
    assert (pixels.min(axis=2) < 200).sum() > 50


def test_a_bvh_dataset_annotates_its_joints_where_the_file_puts_them(tmp_path):
    import json

    from .bvh_helpers import reference_positions

    source = tmp_path / "take.bvh"
    source.write_text(SIMPLE)
    out = tmp_path / "frames"
    out.mkdir()
    render(tmp_path, "play", "--model", str(source), "--fps", "2", "--size", "64x48", "--depth",
           "--mask", "--annotations", str(tmp_path / "ann.json"), str(out) + "/")
    data = json.loads((tmp_path / "ann.json").read_text())
    assert data["joint_names"] == ["Hips", "Spine", "LeftLeg"]
    bvh = parse_bvh("take.bvh", SIMPLE.encode())
    assert [f["time"] for f in data["frames"]] == [0.0, 0.5]
    for frame, row in zip(data["frames"], (0, 1)):
        np.testing.assert_allclose(frame["joints_world"], reference_positions(bvh, row),
                                   atol=1e-12)
    assert (image(out / "frame_0000_mask.png") > 0).any()
