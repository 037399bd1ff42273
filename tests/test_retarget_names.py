"""Joint names as matching reads them: keys, normalized names (namespaces, tool prefixes,
side markers), the conventions table, and which convention a file follows."""

from __future__ import annotations

import pytest

from skinrender.loading import load_model
from skinrender.retarget.conventions import CONVENTIONS, SIDED_ROLES
from skinrender.retarget.names import key, normalized
from skinrender.retarget.roles import ROLES, build, conventions, detect, expand, file_roles

from .conftest import CORPUS


@pytest.mark.parametrize("name, expected", [
    ("mixamorig:LeftArm", ("L", "arm")), ("Beta:LeftArm", ("L", "arm")),
    ("mixamorigLeftArm", ("L", "arm")),             # three.js drops the ':'
    ("Armature|Hips", ("", "hips")), ("Arm_L", ("L", "arm")), ("arm.l", ("L", "arm")),
    ("Arm.R", ("R", "arm")), ("arm_r", ("R", "arm")), ("ArmLeft", ("L", "arm")),
    ("lShldr", ("L", "shldr")), ("rForeArm", ("R", "forearm")),
    ("LHipJoint", ("L", "hipjoint")), ("RThumb", ("R", "thumb")),
    ("LowerBack", ("", "lowerback")), ("lowerback", ("", "lowerback")),
    ("left_shoulder", ("L", "shoulder")), ("L_Hip", ("L", "hip")),
    ("leftUpperArm", ("L", "upperarm")), ("J_Bip_L_UpperArm", ("L", "upperarm")),
    ("Bip01 R Thigh", ("R", "thigh")), ("CC_Base_L_Thigh", ("L", "thigh")),
    ("DEF-thigh.L.001", ("L", "thigh001")), ("ORG-upper_arm.R", ("R", "upperarm")),
    ("Hand_L_End", ("L", "handend")), ("joint_Root", ("", "root")), ("Hips", ("", "hips")),
    ("Left", ("", "left")),                          # a side marker alone is a name
])
def test_normalized_names(name, expected):
    assert normalized(name) == expected


def test_keys_keep_the_side_and_drop_the_rest():
    assert key("mixamorig:LeftUpLeg") == "leftupleg"
    assert key("DEF-upper_arm.L") == key("upperarm.l") == "upperarml"
    assert key("Bip01 L Thigh") == "lthigh"
    assert key("LeftShoulder") == key("leftShoulder")      # the ambiguity detection settles


def test_every_convention_names_every_role_it_claims_once():
    for name, entry in CONVENTIONS.items():
        convention = build(name, entry)        # ValueError on a key given two roles
        roles = set(convention.roles.values()) - {""}
        assert roles <= set(ROLES), (name, roles - set(ROLES))
        for required in ("hips", "head", "left_thigh", "right_thigh", "left_shin",
                         "right_shin", "left_foot", "right_foot"):
            assert required in roles, (name, required)
        sided = [r for r in roles if r.split("_", 1)[-1] in SIDED_ROLES and
                 r.startswith(("left_", "right_"))]
        assert {r.replace("left_", "right_") for r in sided if r.startswith("left_")} == \
            {r for r in sided if r.startswith("right_")}, name


def test_a_table_mistake_is_refused():
    with pytest.raises(ValueError, match="both"):
        build("broken", {"title": "x", "hips": ["Hips"], "spine": ["Hips"]})
    with pytest.raises(ValueError, match="side marker"):
        build("broken", {"title": "x", "thigh": ["Thigh"]})
    assert expand("{Left}Arm") == [("left", "LeftArm"), ("right", "RightArm")]


# Joint lists as the rigs of each convention name them (the public skeletons, abridged).
SMPL = ["pelvis", "left_hip", "right_hip", "spine1", "left_knee", "right_knee", "spine2",
        "left_ankle", "right_ankle", "spine3", "left_foot", "right_foot", "neck",
        "left_collar", "right_collar", "head", "left_shoulder", "right_shoulder",
        "left_elbow", "right_elbow", "left_wrist", "right_wrist", "left_hand", "right_hand"]
SMPL_CAPITALS = ["Pelvis", "L_Hip", "R_Hip", "Spine1", "L_Knee", "R_Knee", "Spine2",
                 "L_Ankle", "R_Ankle", "Spine3", "L_Foot", "R_Foot", "Neck", "L_Collar",
                 "R_Collar", "Head", "L_Shoulder", "R_Shoulder", "L_Elbow", "R_Elbow",
                 "L_Wrist", "R_Wrist", "L_Hand", "R_Hand"]
VRM = ["hips", "spine", "chest", "upperChest", "neck", "head", "leftEye", "rightEye", "jaw",
       "leftUpperLeg", "leftLowerLeg", "leftFoot", "leftToes", "rightUpperLeg",
       "rightLowerLeg", "rightFoot", "rightToes", "leftShoulder", "leftUpperArm",
       "leftLowerArm", "leftHand", "rightShoulder", "rightUpperArm", "rightLowerArm",
       "rightHand", "leftThumbMetacarpal", "leftIndexProximal"]
MIXAMO = ["mixamorig:" + n for n in (
    "Hips", "Spine", "Spine1", "Spine2", "Neck", "Head", "HeadTop_End", "LeftShoulder",
    "LeftArm", "LeftForeArm", "LeftHand", "LeftHandThumb1", "LeftHandIndex1",
    "RightShoulder", "RightArm", "RightForeArm", "RightHand", "LeftUpLeg", "LeftLeg",
    "LeftFoot", "LeftToeBase", "LeftToe_End", "RightUpLeg", "RightLeg", "RightFoot",
    "RightToeBase")]
RIGIFY = ["DEF-" + n for n in (
    "spine", "spine.001", "spine.002", "spine.003", "spine.004", "spine.005", "spine.006",
    "shoulder.L", "upper_arm.L", "upper_arm.L.001", "forearm.L", "forearm.L.001", "hand.L",
    "shoulder.R", "upper_arm.R", "forearm.R", "hand.R", "thigh.L", "thigh.L.001", "shin.L",
    "foot.L", "toe.L", "thigh.R", "shin.R", "foot.R", "toe.R", "pelvis.L", "breast.L")]
UNREAL = ["root", "pelvis", "spine_01", "spine_02", "spine_03", "neck_01", "head",
          "clavicle_l", "upperarm_l", "lowerarm_l", "hand_l", "clavicle_r", "upperarm_r",
          "lowerarm_r", "hand_r", "thigh_l", "calf_l", "foot_l", "ball_l", "thigh_r", "calf_r",
          "foot_r", "ball_r", "upperarm_twist_01_l", "ik_foot_root"]


@pytest.mark.parametrize("names, convention, roles", [
    (SMPL, "smpl", {"pelvis": "hips", "left_hip": "left_thigh", "left_knee": "left_shin",
                    "left_ankle": "left_foot", "left_foot": "left_toe",
                    "left_collar": "left_shoulder", "left_shoulder": "left_upper_arm",
                    "right_wrist": "right_hand", "spine1": "spine"}),
    (SMPL_CAPITALS, "smpl", {"L_Hip": "left_thigh", "R_Shoulder": "right_upper_arm",
                             "L_Foot": "left_toe", "Pelvis": "hips"}),
    (VRM, "vrm", {"hips": "hips", "upperChest": "upper_chest", "leftShoulder": "left_shoulder",
                  "leftUpperArm": "left_upper_arm", "rightLowerLeg": "right_shin",
                  "leftToes": "left_toe"}),
    (MIXAMO, "mixamo", {"mixamorig:Hips": "hips", "mixamorig:LeftShoulder": "left_shoulder",
                        "mixamorig:LeftArm": "left_upper_arm", "mixamorig:Spine1": "chest",
                        "mixamorig:RightUpLeg": "right_thigh", "mixamorig:LeftLeg": "left_shin"}),
    (RIGIFY, "rigify", {"DEF-spine": "hips", "DEF-spine.006": "head",
                        "DEF-upper_arm.L": "left_upper_arm", "DEF-thigh.R": "right_thigh",
                        "DEF-shin.L": "left_shin", "DEF-upper_arm.L.001": None}),
    (UNREAL, "unreal", {"pelvis": "hips", "calf_l": "left_shin", "ball_r": "right_toe",
                        "clavicle_l": "left_shoulder", "root": None}),
])
def test_each_list_is_read_in_its_convention(names, convention, roles):
    found = detect(names)
    assert found.name == convention
    got = dict(zip(names, file_roles(names, found)))
    for name, role in roles.items():
        assert got[name] == role, name


def test_no_known_name_means_no_convention():
    assert detect(["bone_0", "bone_1", "tail"]) is None
    assert file_roles(["bone_0"], None) == [None]


def test_leftshoulder_is_read_per_file():
    """3ds Max's LeftShoulder is the upper arm, Mixamo's the clavicle: the file's other
    names settle which."""
    max_names = ["Hips", "LeftHip", "LeftKnee", "LeftAnkle", "lowerback", "Chest", "Chest2",
                 "LeftCollar", "LeftShoulder", "LeftElbow", "LeftWrist"]
    mixamo_names = ["Hips", "Spine2", "LeftShoulder", "LeftArm", "LeftForeArm", "LeftUpLeg"]
    assert dict(zip(max_names, file_roles(max_names, detect(max_names))))["LeftShoulder"] \
        == "left_upper_arm"
    assert dict(zip(mixamo_names, file_roles(mixamo_names, detect(mixamo_names))))[
        "LeftShoulder"] == "left_shoulder"


CORPUS_FILES = {
    "bvh/cmu_01_01_mb.bvh": ("cmu_motionbuilder", {"LeftUpLeg": "left_thigh", "LowerBack": "spine",
                                                   "LeftArm": "left_upper_arm"}),
    "bvh/cmu_05_20_daz.bvh": ("cmu_daz", {"hip": "hips", "lThigh": "left_thigh",
                                          "rShldr": "right_upper_arm", "lCollar": "left_shoulder"}),
    "bvh/threejs_pirouette.bvh": ("cmu_daz", {"rShin": "right_shin", "lFoot": "left_foot"}),
    "bvh/cmu_131_01_max.bvh": ("cmu_3dsmax", {"LeftHip": "left_thigh", "LeftKnee": "left_shin",
                                              "LeftShoulder": "left_upper_arm",
                                              "RightCollar": "right_shoulder",
                                              "LeftWrist": "left_hand"}),
    "bvh/bandai1_run_normal_001.bvh": ("bandai", {"UpperLeg_L": "left_thigh",
                                                  "LowerArm_R": "right_forearm",
                                                  "Shoulder_L": "left_shoulder",
                                                  "joint_Root": None}),
    "gltf-motion/manny_med_mod.gltf": ("kaykit", {"wrist.l": "left_hand", "hand.l": "left_fingers",
                                                  "upperleg.r": "right_thigh", "root": None}),
    "gltf-motion/Med_MovementBasic.glb": ("kaykit", {"lowerarm.r": "right_forearm"}),
}


@pytest.mark.parametrize("path", list(CORPUS_FILES))
def test_corpus_files_are_read_in_their_convention(path):
    if not (CORPUS / path).exists():
        pytest.skip(f"../shared/corpus/{path} is not here")
    model = load_model(CORPUS / path)
    names = [model.skeleton.names[n] for n in model.joints]
    convention, roles = CORPUS_FILES[path]
    found = detect(names)
    assert found.name == convention
    got = dict(zip(names, file_roles(names, found)))
    for name, role in roles.items():
        assert got[name] == role, name
    # Every joint with a role has its own.
    assigned = [r for r in got.values() if r]
    assert len(assigned) == len(set(assigned))


def test_conventions_are_built_once():
    assert conventions() is conventions()
