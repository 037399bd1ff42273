"""Matching a motion rig's joints to a model's: across every pair of naming conventions,
the ambiguous names, what is missing, the user's MAP.json, and what ``info`` prints."""

from __future__ import annotations

import dataclasses
import itertools
import json

import numpy as np
import pytest

from skinrender.errors import FormatError, SkinrenderError
from skinrender.retarget import describe, match_joints, read_map
from skinrender.retarget.matching import Pair

from .retarget_rigs import CMU_MAX, MIXAMO, NAMINGS, UNREAL, humanoid


@pytest.fixture(scope="module")
def rigs():
    return {name: humanoid(names, name=f"{name}.bvh") for name, names in NAMINGS.items()}


def roles_matched(source, target, match) -> list[str]:
    """The roles both rigs have (but the spine's, which the torso chain covers) whose
    joints the match does not pair."""
    got = {p.target: p.source for p in match.pairs}
    wrong = []
    for role in sorted(set(source.roles) & set(target.roles)):
        if role.startswith("spine") or role == "root":
            continue
        if got.get(target.roles[role]) != source.roles[role]:
            wrong.append(role)
    return wrong


@pytest.mark.parametrize("source_name, target_name", list(itertools.permutations(NAMINGS, 2)))
def test_every_role_pairs_across_conventions(rigs, source_name, target_name):
    source, target = rigs[source_name], rigs[target_name]
    match = match_joints(source.model, target.model)
    assert not match.exact
    assert roles_matched(source, target, match) == []
    # The torso chain is the model's path from the hips to the head.
    hips, head = target.roles["hips"], target.roles["head"]
    chain, node = [], int(target.model.skeleton.parents[head])
    while node != hips:
        chain.append(node)
        node = int(target.model.skeleton.parents[node])
    assert match.torso[0] == tuple(chain[::-1])


def test_3ds_max_leftshoulder_drives_mixamo_leftarm():
    source = humanoid(CMU_MAX, name="max.bvh")
    target = humanoid(MIXAMO, frames="bones", arms="A", name="mixamo.glb")
    match = match_joints(source.model, target.model)
    s, t = source.model.skeleton.names, target.model.skeleton.names
    pairs = {t[p.target]: (s[p.source], p.how) for p in match.pairs}
    assert pairs["mixamorig:LeftArm"] == ("LeftShoulder", "convention")
    assert pairs["mixamorig:LeftShoulder"] == ("LeftCollar", "convention")
    assert pairs["mixamorig:RightUpLeg"] == ("RightHip", "convention")


def test_same_rig_in_two_files_is_an_exact_binding():
    rig = humanoid(MIXAMO, frames="bones", name="a.glb")
    other = dataclasses.replace(rig.model, source="b.glb")
    match = match_joints(other, rig.model)
    assert match.exact and all(p.how == "exact" for p in match.pairs)
    assert match.at_rest == () and match.unused == ()
    # The same names with another rest pose are retargeted.
    moved = humanoid(MIXAMO, frames="bones", legs=1.1, name="c.glb")
    assert not match_joints(moved.model, rig.model).exact


def renamed(rig, old_to_new: dict):
    names = tuple(old_to_new.get(n, n) for n in rig.model.skeleton.names)
    skeleton = dataclasses.replace(rig.model.skeleton, names=names)
    return dataclasses.replace(rig.model, skeleton=skeleton)


def test_missing_joints_are_named_with_the_way_out():
    source = humanoid(MIXAMO, name="walk.bvh")
    target = renamed(humanoid(UNREAL, name="hero.glb"),
                     {"calf_r": "bone_7", "foot_r": "bone_8", "head": "bone_9"})
    with pytest.raises(SkinrenderError) as error:
        match_joints(source.model, target)
    message = str(error.value)
    assert "\n" not in message
    assert "walk.bvh" in message and "hero.glb" in message
    assert "the head" in message and "the right leg's shin and foot" in message
    assert "the left leg" not in message and "the hips" not in message
    assert "--map MAP.json" in message
    # The map completes it.
    mapping = {"mixamorig:RightLeg": "bone_7", "mixamorig:RightFoot": "bone_8",
               "mixamorig:Head": "bone_9"}
    match = match_joints(source.model, target, mapping)
    names = target.skeleton.names
    assert {names[p.target]: p.how for p in match.pairs if p.how == "map"} == \
        {"bone_7": "map", "bone_8": "map", "bone_9": "map"}
    assert match.role_pair("head").target == names.index("bone_9")


def test_a_rig_with_no_name_in_common_is_refused():
    source = humanoid(MIXAMO, name="walk.bvh")
    target = renamed(source, {n: f"bone_{i}" for i, n in enumerate(source.model.skeleton.names)})
    with pytest.raises(SkinrenderError, match="none of its joints matches.*--map MAP.json"):
        match_joints(source.model, target)


def test_the_map_overrides_the_automatic_match():
    source = humanoid(MIXAMO, name="walk.bvh")
    target = humanoid(UNREAL, name="hero.glb")
    mapping = {"mixamorig:LeftHand": "hand_r", "mixamorig:RightHand": "hand_l"}
    match = match_joints(source.model, target.model, mapping)
    s, t = source.model.skeleton.names, target.model.skeleton.names
    pairs = {t[p.target]: (s[p.source], p.how) for p in match.pairs}
    assert pairs["hand_r"] == ("mixamorig:LeftHand", "map")
    assert pairs["hand_l"] == ("mixamorig:RightHand", "map")
    assert pairs["upperarm_l"] == ("mixamorig:LeftArm", "convention")


def test_describe_lists_pairs_rest_and_unused():
    source = humanoid(MIXAMO, name="walk.bvh")
    target = humanoid(UNREAL, spine=5, name="hero.glb")
    lines = describe(match_joints(source.model, target.model))
    text = "\n".join(" ".join(line.split()) for line in lines)     # columns aligned
    assert lines[0].startswith("motion: walk.bvh (Mixamo) onto hero.glb (Unreal Engine "
                               "mannequin): retargeted")
    assert "upperarm_l <- mixamorig:LeftArm (convention, left upper arm)" in text
    assert "model spine_01, spine_02, spine_03, spine_04, spine_05, neck_01 <- source " \
           "mixamorig:Spine, mixamorig:Spine1, mixamorig:Spine2, mixamorig:Neck" in text
    assert "model joints left at rest (1): root" in text
    assert "source joints unused (1): mixamorig:HeadTop_End" in text


def test_pairs_above_the_hips_are_kept_at_rest():
    # joint_Root <-> root are matched by name, but retargeting moves only the hips down.
    from .retarget_rigs import BANDAI, KAYKIT

    match = match_joints(humanoid(BANDAI, name="run.bvh").model,
                         humanoid(KAYKIT, name="manny.glb").model)
    assert [(p.how, p.role) for p in match.ignored] == [("normalized", None)]
    assert match.ignored[0].target in match.at_rest
    assert isinstance(match.pairs[0], Pair)


# --- MAP.json -------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def pair():
    return humanoid(MIXAMO, name="walk.bvh").model, humanoid(UNREAL, name="hero.glb").model


@pytest.mark.parametrize("text, where, problem", [
    ('{"a": ', ":1: ", "not JSON"),
    ('{"a": ' + "[" * 100_000, ": ", "not JSON: nested too deeply"),
    ('["mixamorig:Hips", "pelvis"]', ": ", "not a joint map: the file must hold one JSON "
                                           "object"),
    ('{"mixamorig:Hips": 3}', ": /mixamorig:Hips: ", "a number where a model joint's name"),
    ('{"mixamorig:Hips": "pelvis", "mixamorig:Hips": "root"}', ": /mixamorig:Hips: ",
     "source joint 'mixamorig:Hips' is mapped twice"),
    ('{"mixamorig:Hipz": "pelvis"}', ": /mixamorig:Hipz: ",
     "'mixamorig:Hipz' is not a joint of the motion walk.bvh (did you mean 'mixamorig:Hips'?)"),
    ('{"mixamorig:Hips": "pelvus"}', ": /mixamorig:Hips: ",
     "'pelvus' is not a joint of the model hero.glb (did you mean 'pelvis'?)"),
    ('{"mixamorig:Hips": "pelvis", "mixamorig:Spine": "pelvis"}', ": /mixamorig:Spine: ",
     "model joint 'pelvis' is already mapped from 'mixamorig:Hips' (/mixamorig:Hips)"),
    ('{"a/b~c": "pelvis"}', ": /a~1b~0c: ", "is not a joint of the motion"),
])
def test_map_errors_name_the_file_and_the_pointer(tmp_path, pair, text, where, problem):
    path = tmp_path / "map.json"
    path.write_text(text)
    with pytest.raises(FormatError) as error:
        read_map(path, *pair)
    message = str(error.value)
    assert message.startswith(f"{path}{where}"), message
    assert problem in message and "\n" not in message


def test_a_good_map_is_read_in_order(tmp_path, pair):
    path = tmp_path / "map.json"
    mapping = {"mixamorig:LeftHand": "hand_r", "mixamorig:Hips": "pelvis"}
    path.write_text(json.dumps(mapping))
    assert list(read_map(path, *pair).items()) == list(mapping.items())
    assert read_map(path) == mapping               # without the rigs: the format alone


def test_a_map_passed_in_code_is_checked_too(pair):
    with pytest.raises(FormatError, match=r"^the joint map: /nope: 'nope' is not a joint"):
        match_joints(*pair, mapping={"nope": "pelvis"})


def test_matching_reads_names_not_positions():
    """Shuffling the rest positions changes nothing in the pairs."""
    source = humanoid(MIXAMO, name="walk.bvh")
    target = humanoid(UNREAL, name="hero.glb")
    wide = humanoid(UNREAL, legs=1.3, arm=0.8, scale=50.0, name="hero.glb")
    a = match_joints(source.model, target.model)
    b = match_joints(source.model, wide.model)
    assert [(p.target, p.source, p.how) for p in a.pairs] == \
        [(p.target, p.source, p.how) for p in b.pairs]
    assert np.array_equal(a.at_rest, b.at_rest)
