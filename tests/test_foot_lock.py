"""Foot locking: when a source foot is planted, the character's stays planted.

The parts on their own (contacts with hysteresis, smooth lock weights, the two-bone IK),
then real takes of ../shared/corpus (a CMU walk, a Bandai Namco run) retargeted onto a
short and a tall person (the KayKit character with its shins and feet 0.75 and 1.3 times
as long): the skating (the character's ankle speed where the source's is planted,
measured from world positions alone, tests/retarget_measures.py) falls by far more than
3x, no leg joint accelerates more than the motion's own (no pop as a lock comes in or
goes), the feet keep their retargeted orientation and the rest of the body is untouched.
"""

from __future__ import annotations

import numpy as np
import pytest

from skinrender.loading import load_model
from skinrender.retarget import RetargetClip, motion_clip
from skinrender.retarget.contacts import (BLEND, MIN_CONTACT, Contacts, hysteresis,
                                          lock_weights, planted, smootherstep)
from skinrender.retarget.legs import MIN_SOFTNESS, SOFTNESS, soft_reach, two_bone
from skinrender.rig import local_transforms, world_transforms

from .conftest import CORPUS
from .retarget_measures import accelerations, role_nodes, skating
from .retarget_rigs import resized_legs

CHARACTER = CORPUS / "gltf-motion" / "manny_med_mod.gltf"
TAKES = {"walk": "cmu_131_01_max", "run": "bandai1_run_normal_001"}
PEOPLE = {"short": 0.75, "tall": 1.3}
LEGS = ("thigh", "shin", "foot", "toe")


# -- the parts ---------------------------------------------------------------------------

def test_hysteresis_plants_below_one_threshold_and_lifts_above_the_other():
    speed = np.array([2.0, 0.9, 0.4, 0.7, 0.9, 1.2, 0.8, 0.3, 0.3, 0.9, 2.0])
    on = hysteresis(speed < 0.5, speed < 1.0)
    # Planted from the first slow instant while below the upper threshold; 0.8 after a
    # lift does not plant again, 0.3 does.
    assert on.tolist() == [False, False, True, True, True, False, False, True, True, True,
                           False]


def test_a_foot_plants_where_it_is_still_and_low():
    times = np.arange(0.0, 2.0, 1 / 60)
    x = np.where(times < 0.5, times, np.where(times < 1.0, 0.5, 0.5 + (times - 1.0)))
    y = np.where((times > 0.45) & (times < 1.05), 0.0, 0.5)         # raised when moving
    y[(times > 1.3) & (times < 1.33)] = 0.0                       # a brief touch, moving
    still_high = np.stack([x, y + 0.3, np.zeros_like(x)], axis=-1)
    mask = planted(np.stack([x, y, np.zeros_like(x)], axis=-1), times, legs=1.0, floor=0.0)
    assert mask[(times >= 0.52) & (times <= 0.98)].all()
    assert not mask[(times < 0.45) | (times > 1.06)].any()
    # Still, but far above the floor: not planted.
    assert not planted(still_high, times, legs=1.0, floor=0.0).any()


def test_brief_contacts_are_dropped_but_not_at_the_clips_ends():
    times = np.arange(0.0, 1.0, 1 / 60)
    x = np.full_like(times, 5.0)                    # moving fast except three brief stills
    moving = (times > 0.05) & ~((times > 0.5) & (times < 0.5 + MIN_CONTACT / 2)) \
        & (times < 0.97)
    x = np.cumsum(np.where(moving, 0.1, 0.0))
    mask = planted(np.stack([x, 0 * x, 0 * x], axis=-1), times, legs=1.0, floor=0.0)
    assert mask[times < 0.04].all() and mask[times > 0.98].all()     # at the ends: kept
    assert not mask[(times > 0.2) & (times < 0.8)].any()             # in between: dropped


def test_lock_weights_ease_in_and_out_smoothly():
    feet = Contacts(np.array([1.0, 1.7]), np.array([1.5, 2.5]),
                    np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]))
    times = np.linspace(0.0, 3.0, 3001)
    weight, target = lock_weights(feet, times)
    assert (weight >= 0).all() and (weight <= 1).all()
    assert (weight[(times >= 1.0) & (times <= 1.5)] == 1).all()
    assert (weight[times <= 1.0 - BLEND] == 0).all() and (weight[times >= 2.5 + BLEND] == 0).all()
    # Smooth: small first and second differences everywhere (no step, no kink), and the
    # two contacts 0.2 s apart (less than 2 BLEND) hand over without letting the foot go.
    assert BLEND > 0.1
    step = times[1] - times[0]
    assert np.abs(np.diff(weight)).max() < 2 * 1.875 / BLEND * step
    assert np.abs(np.diff(weight, 2)).max() < 2 * 5.78 / BLEND ** 2 * step ** 2
    assert weight[(times > 1.5) & (times < 1.7)].min() > 0.3
    assert np.abs(np.diff(target[weight > 0], axis=0)).max() < 0.05     # no jump of 1
    assert smootherstep(np.array([0.0, 0.5, 1.0])).tolist() == [0.0, 0.5, 1.0]


def random_legs(rng, count: int):
    hip = rng.normal(size=(count, 3))
    knee = hip + np.array([0.0, -0.44, 0.1]) + 0.02 * rng.normal(size=(count, 3))
    ankle = knee + np.array([0.0, -0.41, -0.1]) + 0.02 * rng.normal(size=(count, 3))
    return hip, knee, ankle


def test_two_bone_ik_reaches_keeps_the_bones_and_the_knees_side():
    rng = np.random.default_rng(4)
    hip, knee, ankle = random_legs(rng, 200)
    target = ankle + 0.05 * rng.normal(size=ankle.shape)
    hinge = np.tile([1.0, 0.0, 0.0], (200, 1))
    r1, r2 = two_bone(hip, knee, ankle, target, hinge)
    new_knee = hip + np.einsum("fij,fj->fi", r1, knee - hip)
    new_ankle = new_knee + np.einsum("fij,fj->fi", r2 @ r1, ankle - knee)
    l1, l2 = np.linalg.norm(knee - hip, axis=-1), np.linalg.norm(ankle - knee, axis=-1)
    reachable = np.linalg.norm(target - hip, axis=-1) < (1 - SOFTNESS) * (l1 + l2)
    assert reachable.sum() > 30
    assert np.abs(new_ankle - target)[reachable].max() < 1e-9
    assert np.abs(np.linalg.norm(new_knee - hip, axis=-1) - l1).max() < 1e-9
    assert np.abs(np.linalg.norm(new_ankle - new_knee, axis=-1) - l2).max() < 1e-9
    for m in (r1, r2):                                      # rotations
        assert np.abs(m @ np.swapaxes(m, -1, -2) - np.eye(3)).max() < 1e-9
        assert np.abs(np.linalg.det(m) - 1).max() < 1e-9
    # The knee bends the same way: the bend plane's normal keeps its side.
    before = np.cross(knee - hip, ankle - knee)
    after = np.cross(new_knee - hip, new_ankle - new_knee)
    assert (np.sum(before * after, axis=-1) > 0).all()
    # The ankle held where it is, also on a leg nearly straight (from 97 to 99.5 % of
    # its reach, its knee forwards, the way it bends): (nearly) no turn at all.
    straight = knee.copy()
    straight[:50] = (hip[:50] + ankle[:50]) / 2 + [0.0, 0.0, 0.05] \
        + 0.002 * rng.normal(size=(50, 3))
    extension = np.linalg.norm(ankle - hip, axis=-1)[:50] / (
        np.linalg.norm(straight - hip, axis=-1) + np.linalg.norm(ankle - straight, axis=-1))[:50]
    assert (extension > 1 - SOFTNESS).all() and (extension < 1 - MIN_SOFTNESS).all()
    r1, r2 = two_bone(hip, straight, ankle, ankle, hinge)
    assert np.abs(r1 - np.eye(3)).max() < 0.02 and np.abs(r2 - np.eye(3)).max() < 0.02


def test_out_of_reach_the_ankle_eases_and_never_snaps_straight():
    l1, l2 = np.full(2001, 0.45), np.full(2001, 0.42)
    distance = np.linspace(0.6, 1.2, 2001)
    reach = soft_reach(distance, l1, l2)
    assert (reach < l1 + l2).all() and (np.diff(reach) > 0).all()
    assert np.array_equal(reach[distance < 0.8], distance[distance < 0.8])
    # A leg already straighter than the soft zone's start reaches as far as it is.
    held = soft_reach(np.array([0.862, 0.869]), l1[:2], l2[:2], np.array([0.862, 0.869]))
    assert held[0] == 0.862 and 0.867 < held[1] < 0.869       # (at most MIN_SOFTNESS off)
    slope = np.diff(reach) / np.diff(distance)
    assert slope.max() <= 1 + 1e-9 and np.abs(np.diff(slope)).max() < 0.02   # no kink


# -- real takes on a short and a tall person ---------------------------------------------

@pytest.fixture(scope="module")
def character():
    if not CHARACTER.exists():
        pytest.skip("../shared/corpus/gltf-motion is not here")
    return load_model(CHARACTER)


@pytest.fixture(scope="module", params=[(t, p) for t in TAKES for p in PEOPLE],
                ids=lambda tp: f"{tp[0]}-{tp[1]}")
def retargeted(request, character):
    take, person = request.param
    path = CORPUS / "bvh" / f"{TAKES[take]}.bvh"
    if not path.exists():
        pytest.skip(f"{path} is not here")
    source = load_model(path)
    _, match = motion_clip(character, source, foot_lock=False)
    roles = role_nodes(match)
    shins_and_feet = [roles[f"{side}_{bone}"][0] for side in ("left", "right")
                      for bone in ("shin", "foot")]
    model = resized_legs(character, shins_and_feet, PEOPLE[person])
    unlocked, match = motion_clip(model, source, foot_lock=False)
    locked, _ = motion_clip(model, source)
    return model, source, unlocked, locked, match


@pytest.mark.slow
def test_skating_falls_on_a_short_and_a_tall_person(retargeted):
    model, source, unlocked, locked, match = retargeted
    assert isinstance(locked, RetargetClip) and {leg.side for leg in locked.feet.legs} \
        == {"left", "right"}
    before = skating(model, source, unlocked, source.clips[0], match)
    after = skating(model, source, locked, source.clips[0], match)
    assert before["planted"] > 0.05
    for side in ("left", "right"):
        assert before[side] > 0.1, before           # legs a second: the feet skate today
        assert after[side] < before[side] / 5, (side, before, after)


def leg_nodes(model, match) -> list[int]:
    roles = role_nodes(match)
    return [roles[f"{side}_{bone}"][0] for side in ("left", "right") for bone in LEGS
            if f"{side}_{bone}" in roles]


@pytest.mark.slow
def test_no_pop_as_a_foot_locks_and_lets_go(retargeted):
    """Nowhere, contact starts and ends included, does a leg joint accelerate more than
    1.5 times the most any does in the motion without locking."""
    model, source, unlocked, locked, match = retargeted
    times = np.arange(0.0, source.clips[0].duration, 1 / 60)
    nodes = leg_nodes(model, match)
    own = accelerations(model, unlocked, nodes, times).max()
    assert accelerations(model, locked, nodes, times).max() <= 1.5 * own


def test_the_feet_keep_their_orientation_and_the_body_is_untouched(retargeted):
    model, source, unlocked, locked, match = retargeted
    skeleton = model.skeleton
    times = np.linspace(0.0, source.clips[0].duration, 97)
    a = world_transforms(skeleton, local_transforms(skeleton, unlocked.sample(skeleton, times)))
    b = world_transforms(skeleton, local_transforms(skeleton, locked.sample(skeleton, times)))
    roles = role_nodes(match)
    feet = [roles[f"{side}_foot"][0] for side in ("left", "right")]
    assert np.abs(a[:, feet, :3, :3] - b[:, feet, :3, :3]).max() < 1e-6
    from skinrender.retarget.matching import is_descendant

    thighs = [roles[f"{side}_thigh"][0] for side in ("left", "right")]
    body = [n for n in range(len(skeleton)) if n not in thighs
            and not any(is_descendant(skeleton.parents, n, t) for t in thighs)]
    # The body turns alike; it is only put on the ground again (the locked pose's lowest
    # point at the rest's): one height for every frame.
    assert np.abs(a[:, body, :3, :3] - b[:, body, :3, :3]).max() < 1e-9
    shift = b[:, body][..., :3, 3] - a[:, body][..., :3, 3]
    assert np.abs(shift[..., [0, 2]]).max() < 1e-9 and np.abs(shift - shift[:1]).max() < 1e-9
    # The legs moved where the feet were planted.
    assert np.abs(a[:, feet, :3, 3] - b[:, feet, :3, 3]).max() > 1e-3


# -- the option, everywhere --motion is --------------------------------------------------

WALK = CORPUS / "bvh" / "cmu_131_01_max.bvh"


@pytest.fixture(scope="module")
def walk(character):
    if not WALK.exists():
        pytest.skip(f"{WALK} is not here")
    return load_model(WALK)


def test_no_foot_lock_is_the_retargeted_pose_as_it_is(character, walk):
    """foot_lock=False (--no-foot-lock) samples the retargeting alone, bit for bit; the
    default locks, and differs exactly on the legs."""
    import skinrender
    from skinrender.retarget.clip import retarget_pose

    off, _ = motion_clip(character, walk, foot_lock=False)
    on, _ = motion_clip(character, walk)
    times = np.linspace(0.0, walk.clips[0].duration, 41)
    plain = retarget_pose(off.plan, character.skeleton, times)
    assert off.feet is None
    assert np.array_equal(off.sample(character.skeleton, times).rotations, plain.rotations)
    a = skinrender.mesh(character, motion=walk, at=2.3, foot_lock=False)
    b = skinrender.mesh(character, motion=walk, at=2.3)
    assert np.array_equal(a.joints_world, posed_joints(character, off, 2.3))
    assert np.array_equal(b.joints_world, posed_joints(character, on, 2.3))
    assert not np.array_equal(a.joints_world, b.joints_world)


def posed_joints(model, clip, at: float) -> np.ndarray:
    from skinrender.posing import Poser

    return Poser(model).world(clip.sample(model.skeleton, np.array([at])))[0, model.joints, :3, 3]


def test_the_commands_and_a_batch_take_no_foot_lock(character, walk, tmp_path):
    import json

    from click.testing import CliRunner

    from skinrender.batch.manifest import read_manifest
    from skinrender.cli import main

    off = (tmp_path / "off.json", ["--no-foot-lock"])
    on = (tmp_path / "on.json", [])
    for out, extra in (off, on):
        result = CliRunner().invoke(main, ["pose", "--model", str(CHARACTER), "--motion",
                                           str(WALK), "--at", "2.3", *extra, str(out)])
        assert result.exit_code == 0, result.output
    assert off[0].read_bytes() != on[0].read_bytes()
    import skinrender

    again = tmp_path / "api.json"
    skinrender.write(skinrender.mesh(character, motion=walk, at=2.3, foot_lock=False), again)
    assert again.read_bytes() == off[0].read_bytes()
    # Without --motion it is a usage error, named as the command line gives it.
    result = CliRunner().invoke(main, ["play", "--model", str(CHARACTER), "--no-foot-lock",
                                       str(tmp_path / "x.gif")])
    assert result.exit_code == 2 and "'--no-foot-lock': needs motion" in result.output
    # A batch line takes it as a flag, as the command does.
    lines = [{"command": "play", "model": str(CHARACTER), "motion": str(WALK),
              "no-foot-lock": True, "out": "a.gif"},
             {"command": "export", "model": str(CHARACTER), "motion": str(WALK),
              "no-foot-lock": True, "out": "b.glb"},
             {"command": "pose", "model": str(CHARACTER), "motion": str(WALK),
              "no-foot-lock": "yes", "out": "c.png"}]
    path = tmp_path / "jobs.jsonl"
    path.write_text("\n".join(json.dumps(line) for line in lines) + "\n")
    jobs, errors = read_manifest(path)
    assert [j.line for j in jobs] == [1, 2] and all("--no-foot-lock" in j.args for j in jobs)
    assert len(errors) == 1 and "'no-foot-lock' is a flag" in str(errors[0])
