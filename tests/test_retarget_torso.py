"""The torso faces where the source's shoulders face, and a clavicle takes no twist of
its own: Bandai Namco's takes put a quarter to a half turn of the chest's twist in their
clavicles (the upper arms undo it), which folded the skin of a person's shoulder when
retargeting copied each joint's turn (a 170-degree clavicle, an 88-degree chest)."""

from __future__ import annotations

import numpy as np
import pytest

import skinrender
from skinrender.retarget import motion_clip
from skinrender.retarget.body import rotation_part
from skinrender.rig import local_transforms, rest_world, world_transforms

from .conftest import CORPUS

TAKES = ("bandai1_run_normal_001", "cmu_131_01_max", "cmu_05_20_daz")
MODELS = {"human": "human", "manny": CORPUS / "gltf-motion" / "manny_med_mod.gltf"}


def facing_and_clavicles(model, take):
    source = skinrender.load(CORPUS / "bvh" / f"{take}.bvh")
    clip, match = motion_clip(model, source, foot_lock=False)
    roles = {p.role: p.target for p in match.pairs}
    times = np.linspace(0, source.clips[0].duration, 24)
    pose = clip.sample(model.skeleton, times)
    world = world_transforms(model.skeleton, local_transforms(model.skeleton, pose))
    rest = rest_world(model.skeleton)
    left, right = roles["left_upper_arm"], roles["right_upper_arm"]
    chest = match.torso[0][-1]
    carried = rotation_part(world[:, chest, :3, :3]) @ rotation_part(rest[chest, :3, :3]).T \
        @ (rest[left, :3, 3] - rest[right, :3, 3])
    actual = world[:, left, :3, 3] - world[:, right, :3, 3]
    cosine = np.sum(carried * actual, -1) / np.linalg.norm(carried, axis=-1) \
        / np.linalg.norm(actual, axis=-1)
    clavicles = [np.degrees(2 * np.arccos(np.clip(np.abs(pose.rotations[:, roles[r], 0]),
                                                  0, 1))) for r in
                 ("left_shoulder", "right_shoulder") if r in roles]
    return np.degrees(np.arccos(np.clip(cosine, -1, 1))), np.array(clavicles)


@pytest.mark.parametrize("take", TAKES)
@pytest.mark.parametrize("name", list(MODELS))
def test_the_chest_faces_where_the_shoulders_are_and_no_clavicle_twists(name, take):
    if not (CORPUS / "bvh" / f"{take}.bvh").exists() or (
            name != "human" and not MODELS[name].exists()):
        pytest.skip("../shared/corpus is absent")
    facing, clavicles = facing_and_clavicles(skinrender.load(MODELS[name]), take)
    assert facing.max() < 20, facing.round(1)
    assert clavicles.size == 0 or clavicles.max() < 60, clavicles.round(0)
