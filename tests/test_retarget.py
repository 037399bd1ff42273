"""Retargeting on rigs built in code: a T-pose source in BVH's manner (Mixamo names, a
2-joint spine, metres) driving an A-pose character in glTF's manner (Unreal names, a
5-joint spine, centimetres, other proportions, joints turned along their bones), and the
other way round; measured as promised (limb segments within 5 degrees of the source's,
the hips-to-head line within 12, the hips' travel within 25 % of the legs' ratio), and
the rest of the contract: a T-pose source gives a T-pose, knees and elbows bend about
their own axes, the facing follows, unmatched joints keep their rest, a source whose rest
is no pose drives the same, the feet find the ground, batches do not matter."""

from __future__ import annotations

import numpy as np
import pytest

from skinrender.animation import LocalPose
from skinrender.retarget import RetargetClip, key_times, motion_clip
from skinrender.rig import local_transforms, rest_world, world_transforms

from .retarget_measures import angle, measure, posed_positions
from .retarget_rigs import (KAYKIT, MIXAMO, UNREAL, dance, humanoid, random_rotation,
                            turned_rest, with_clip)

LIMB_DEGREES, TORSO_DEGREES, TRAVEL_SHARE = 5.0, 12.0, 0.25


@pytest.fixture(scope="module")
def source():
    rig = humanoid(MIXAMO, spine=2, arms="T", name="dance.bvh")
    clip = dance(rig)
    return rig, with_clip(rig, clip), clip


@pytest.fixture(scope="module")
def target():
    return humanoid(UNREAL, spine=5, arms="A", scale=100.0, legs=0.95, arm=0.5, torso=0.5,
                    frames="bones", seed=3, name="hero.glb")


@pytest.fixture(scope="module")
def retargeted(source, target):
    clip, match = motion_clip(target.model, source[1])
    return clip, match


def instants(clip) -> np.ndarray:
    """The source's keys and points between them."""
    keys = key_times(clip)
    return np.sort(np.concatenate([keys, keys[:-1] + 0.37 * np.diff(keys)]))


def assert_as_promised(result: dict) -> None:
    assert result["limbs"], "no limb measured"
    worst = max(result["limbs"], key=result["limbs"].get)
    assert result["limbs"][worst] <= LIMB_DEGREES, (worst, result["limbs"][worst])
    assert result["torso"] <= TORSO_DEGREES
    assert result["travel"][0] <= TRAVEL_SHARE


def test_a_pose_character_follows_a_t_pose_source(source, target, retargeted):
    clip, match = retargeted
    assert isinstance(clip, RetargetClip) and not match.exact
    assert clip.name == "dance" and clip.duration == source[2].duration
    # The limbs' directions are retargeting's rule; foot locking, after it, turns the
    # legs on purpose (to hold planted feet): the rule is measured without it ...
    unlocked, _ = motion_clip(target.model, source[1], foot_lock=False)
    result = measure(target.model, source[1], unlocked, source[2], match, instants(source[2]))
    assert_as_promised(result)
    assert len(result["limbs"]) == 14           # shoulder, arm, forearm, hand, thigh, shin, foot
    assert result["travel"][1] == pytest.approx(100 * 0.95 / 0.85)
    # ... and with it, every limb but the legs' still follows it.
    locked = measure(target.model, source[1], clip, source[2], match, instants(source[2]))
    arms = {k: v for k, v in locked["limbs"].items() if not k.endswith(("thigh", "shin", "foot"))}
    assert len(arms) == 8 and max(arms.values()) <= LIMB_DEGREES
    assert locked["torso"] == pytest.approx(result["torso"], abs=1e-4)
    assert locked["travel"][0] == pytest.approx(result["travel"][0], abs=1e-9)


def test_a_t_pose_source_at_rest_gives_a_t_pose(target, retargeted):
    """The source's first key is its rest (a T-pose): the A-pose character's arms are
    then horizontal, pointing out to their side."""
    clip, _ = retargeted
    p = posed_positions(target.model.skeleton, clip.sample(target.model.skeleton, np.zeros(1)))[0]
    r = target.roles
    across = p[r["left_thigh"]] - p[r["right_thigh"]]
    for side, sign in (("left", 1.0), ("right", -1.0)):
        for a, b in (("upper_arm", "forearm"), ("forearm", "hand")):
            bone = p[r[f"{side}_{b}"]] - p[r[f"{side}_{a}"]]
            assert abs(bone[1]) < 1e-9 * np.linalg.norm(bone)            # horizontal
            assert angle(bone, sign * across) < 5.0       # out, as the source's bent elbows


def test_five_spine_joints_drive_two(source):
    """The other way round: the 5-joint spine, in glTF's manner, is the source; a KayKit
    character (no neck, no clavicles) with a 2-joint spine follows."""
    rig = humanoid(UNREAL, spine=5, arms="T", torso=0.6, name="long.bvh")
    clip = dance(rig, seconds=1.5)
    model = humanoid(KAYKIT, arms="A", legs=0.5, torso=0.7, arm=0.6, frames="bones", seed=4,
                     name="short.glb")
    result_clip, match = motion_clip(model.model, with_clip(rig, clip))
    assert len(match.torso[1]) == 6 and len(match.torso[0]) == 2  # spine_01..05, neck_01
    assert_as_promised(measure(model.model, with_clip(rig, clip), result_clip, clip, match,
                               instants(clip)))


def bending_axes_off(model, clip, roles, times) -> float:
    """The worst angle, over instants where a knee or elbow bends by more than 20
    degrees, between the axis the limb bends about and the axis the model's upper bone
    carries from its rest bend (the mesh's knee or elbow)."""
    skeleton = model.skeleton
    rest = rest_world(skeleton)
    world = world_transforms(skeleton, local_transforms(skeleton, clip.sample(skeleton, times)))
    worst = 0.0
    for side in ("left", "right"):
        for bones in (("upper_arm", "forearm", "hand"), ("thigh", "shin", "foot")):
            a, b, e = (roles[f"{side}_{bone}"] for bone in bones)
            p = rest[:, :3, 3]
            axis = np.cross(p[b] - p[a], p[e] - p[b])
            carried = world[:, a, :3, :3] @ (rest[a, :3, :3].T @ axis)
            q = world[..., :3, 3]
            upper, lower = q[:, b] - q[:, a], q[:, e] - q[:, b]
            bent = angle(upper, lower) > 20
            assert bent.any()
            worst = max(worst, float(angle(np.cross(upper, lower)[bent], carried[bent]).max()))
    return worst


def test_knees_and_elbows_bend_about_their_own_axes(source, target, retargeted):
    clip, _ = retargeted
    assert bending_axes_off(target.model, clip, target.roles, instants(source[2])) < 3.0


def body_forward(p: np.ndarray, hips, head, left, right) -> np.ndarray:
    up = p[:, head] - p[:, hips]
    return np.cross(p[:, left] - p[:, right], up)


def test_facing_and_up_follow_the_source(source, target, retargeted):
    clip, match = retargeted
    times = instants(source[2])
    pm = posed_positions(target.model.skeleton, clip.sample(target.model.skeleton, times))
    ps = posed_positions(source[1].skeleton, source[2].sample(source[1].skeleton, times))
    t, s = target.roles, source[0].roles
    forward_m = body_forward(pm, t["hips"], t["head"], t["left_thigh"], t["right_thigh"])
    forward_s = body_forward(ps, s["hips"], s["head"], s["left_thigh"], s["right_thigh"])
    assert angle(forward_m, forward_s).max() < 1.0
    assert angle(pm[:, t["head"]] - pm[:, t["hips"]],
                 ps[:, s["head"]] - ps[:, s["hips"]]).max() < 1e-4


def test_unmatched_joints_keep_their_rest(target, retargeted):
    clip, match = retargeted
    root = target.roles["root"]
    assert match.at_rest == (root,)
    pose = clip.sample(target.model.skeleton, np.array([0.0, 0.5, 1.3]))
    assert not pose.animated[root]
    local = local_transforms(target.model.skeleton, pose)
    assert np.array_equal(local[:, root], np.broadcast_to(target.model.skeleton.rest_local[root],
                                                          (3, 4, 4)))


def test_a_source_whose_rest_is_no_pose_drives_the_same(source, target, retargeted):
    """Every joint's zero-rotation frame turned (as Bandai Namco's BVH files have them):
    the same motion gives the same character, joint for joint."""
    rig, _, clip = source
    turned, turned_clip = turned_rest(rig, clip, random_rotation(np.random.default_rng(5)))
    again, _ = motion_clip(target.model, turned)
    times = instants(clip)
    skeleton = target.model.skeleton
    a = world_transforms(skeleton, local_transforms(skeleton,
                                                    retargeted[0].sample(skeleton, times)))
    b = world_transforms(skeleton, local_transforms(skeleton, again.sample(skeleton, times)))
    assert np.abs(a[..., :3, :3] - b[..., :3, :3]).max() < 1e-9
    assert np.abs(a[..., :3, 3] - b[..., :3, 3]).max() < 1e-9 * 100


def test_the_feet_find_the_ground(source, target, retargeted):
    """The lowest the character's joints reach over the clip is their lowest at rest."""
    clip, _ = retargeted
    skeleton = target.model.skeleton
    moved = [n for n in range(len(skeleton)) if n != target.roles["root"]]
    p = posed_positions(skeleton, clip.sample(skeleton, key_times(source[2])))
    rest = rest_world(skeleton)[moved, 1, 3].min()
    assert p[:, moved, 1].min() == pytest.approx(rest, abs=1e-9)


def test_batches_and_frames_sample_alike(source, target, retargeted):
    clip, _ = retargeted
    times = instants(source[2])[:40]
    skeleton = target.model.skeleton
    whole = clip.sample(skeleton, times)
    one_by_one = [clip.sample(skeleton, times[k:k + 1]) for k in range(len(times))]
    assert isinstance(whole, LocalPose) and len(whole) == len(times)
    assert np.array_equal(whole.rotations, np.concatenate([p.rotations for p in one_by_one]))
    assert np.array_equal(whole.translations, np.concatenate([p.translations for p in one_by_one]))


def test_the_clip_frames_like_any_other(source, target, retargeted):
    from skinrender.animation import Timeline

    clip, _ = retargeted
    timeline = Timeline.play(clip, fps=30.0)
    poses = list(clip.framing(target.model.skeleton, timeline))
    assert sum(len(p) for p in poses) == timeline.frames
    with pytest.raises(ValueError):
        clip.sample(humanoid(MIXAMO).model.skeleton, np.zeros(1))


def test_the_clip_travels_to_worker_processes(source, target, retargeted):
    """`--jobs N` sends the shot, clip included, to spawned workers: it pickles, and the
    copy samples the same bits."""
    import pickle

    clip, _ = retargeted
    copy = pickle.loads(pickle.dumps(clip))
    times = instants(source[2])[:10]
    a, b = clip.sample(target.model.skeleton, times), copy.sample(target.model.skeleton, times)
    assert np.array_equal(a.rotations, b.rotations)
    assert np.array_equal(a.translations, b.translations)
