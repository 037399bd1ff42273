"""The humanoid naming conventions skinrender knows: data only (read by :mod:`.roles`).

Each convention gives, for each canonical bone (a role), the names its rigs use. A sided
role's names carry one side marker, which stands for both sides: ``{Left}`` (Left,
Right), ``{left}`` (left, right), ``{L}`` (L, R) or ``{l}`` (l, r). ``other`` lists
names that belong to the convention without a role here (fingers, eyes, end sites,
helper joints): they only help to tell which convention a file follows.

Names are compared by :func:`.names.key` (case, separators, namespaces and tool prefixes
such as ``mixamorig:`` or ``DEF-`` ignored). Sources: the corpus files themselves (CMU's
MotionBuilder, Daz and 3ds Max conversions by cgspeed, Bandai Namco's dataset, KayKit),
the VRM 1.0 humanoid specification (VRMC_vrm humanoid.humanBones), SMPL's 24 joint names
(both spellings in use), Mixamo's, Rigify's and Unreal Engine's mannequin skeletons, and
MakeHuman's default rig (the wheel's rig.default.json, see docs/people.md).
"""

# Central roles from the hips up, then the roles of each side, from the body outwards.
CENTRAL_ROLES = ("hips", "spine", "chest", "upper_chest", "neck", "upper_neck", "head")
SIDED_ROLES = ("shoulder", "upper_arm", "forearm", "hand", "fingers", "thigh", "shin", "foot",
               "toe")

# The fingers role is the joint that curls the fingers as one (a middle finger's first
# joint where each finger has its own).
FINGERS_MIXAMO = [f"{{Left}}Hand{finger}{n}"
                  for finger in ("Thumb", "Index", "Middle", "Ring", "Pinky")
                  for n in range(1, 5) if (finger, n) != ("Middle", 1)]

CONVENTIONS = {
    "mixamo": {
        "title": "Mixamo",
        "hips": ["Hips"], "spine": ["Spine"], "chest": ["Spine1"], "upper_chest": ["Spine2"],
        "neck": ["Neck"], "head": ["Head"],
        "shoulder": ["{Left}Shoulder"], "upper_arm": ["{Left}Arm"],
        "forearm": ["{Left}ForeArm"], "hand": ["{Left}Hand"], "fingers": ["{Left}HandMiddle1"],
        "thigh": ["{Left}UpLeg"], "shin": ["{Left}Leg"], "foot": ["{Left}Foot"],
        "toe": ["{Left}ToeBase"],
        "other": ["HeadTop_End", "{Left}Toe_End", "{Left}Eye", *FINGERS_MIXAMO],
    },
    "cmu_motionbuilder": {
        "title": "CMU, MotionBuilder names",
        "hips": ["Hips"], "spine": ["LowerBack"], "chest": ["Spine"], "upper_chest": ["Spine1"],
        "neck": ["Neck"], "upper_neck": ["Neck1"], "head": ["Head"],
        "shoulder": ["{Left}Shoulder"], "upper_arm": ["{Left}Arm"],
        "forearm": ["{Left}ForeArm"], "hand": ["{Left}Hand"],
        "thigh": ["{Left}UpLeg"], "shin": ["{Left}Leg"], "foot": ["{Left}Foot"],
        "toe": ["{Left}ToeBase"], "fingers": ["{Left}FingerBase"],
        "other": ["{L}HipJoint", "{L}Fingers", "{L}Thumb"],
    },
    "cmu_daz": {
        "title": "CMU, Daz names",
        "hips": ["hip"], "spine": ["abdomen", "abdomenLower"], "chest": ["chest", "chestLower"],
        "upper_chest": ["chestUpper"], "neck": ["neck", "neckLower"], "upper_neck": ["neckUpper"],
        "head": ["head"],
        "shoulder": ["{l}Collar"], "upper_arm": ["{l}Shldr", "{l}ShldrBend"],
        "forearm": ["{l}ForeArm", "{l}ForearmBend"], "hand": ["{l}Hand"],
        "thigh": ["{l}Thigh", "{l}ThighBend"], "shin": ["{l}Shin"], "foot": ["{l}Foot"],
        "toe": ["{l}Toe"], "fingers": ["{l}Mid1"],
        "other": ["pelvis", "abdomenUpper", "{left}Eye", "{l}Buttock", "{l}ShldrTwist",
                  "{l}ForearmTwist", "{l}ThighTwist", "{l}Metatarsals",
                  "{l}Thumb1", "{l}Thumb2", "{l}Thumb3", "{l}Index1", "{l}Index2", "{l}Index3",
                  "{l}Mid2", "{l}Mid3", "{l}Ring1", "{l}Ring2", "{l}Ring3",
                  "{l}Pinky1", "{l}Pinky2", "{l}Pinky3"],
    },
    "cmu_3dsmax": {
        # The 3ds Max conversion names joints after the place they turn: LeftHip is the
        # thigh, LeftShoulder the upper arm.
        "title": "CMU, 3ds Max names",
        "hips": ["Hips"], "spine": ["lowerback"], "chest": ["Chest"], "upper_chest": ["Chest2"],
        "neck": ["lowerneck"], "upper_neck": ["Neck"], "head": ["Head"],
        "shoulder": ["{Left}Collar"], "upper_arm": ["{Left}Shoulder"],
        "forearm": ["{Left}Elbow"], "hand": ["{Left}Wrist"],
        "thigh": ["{Left}Hip"], "shin": ["{Left}Knee"], "foot": ["{Left}Ankle"],
        "toe": ["{Left}Toe"], "fingers": ["{l}hand"],
        "other": ["{L}HipJoint", "{L}Fingers", "{L}Thumb"],
    },
    "bandai": {
        "title": "Bandai Namco",
        "hips": ["Hips"], "spine": ["Spine"], "chest": ["Chest"], "neck": ["Neck"],
        "head": ["Head"],
        "shoulder": ["Shoulder_{L}"], "upper_arm": ["UpperArm_{L}"],
        "forearm": ["LowerArm_{L}"], "hand": ["Hand_{L}"],
        "thigh": ["UpperLeg_{L}"], "shin": ["LowerLeg_{L}"], "foot": ["Foot_{L}"],
        "toe": ["Toes_{L}"],
        "other": ["joint_Root"],
    },
    "smpl": {
        # SMPL's left_shoulder is the upper arm and left_hip the thigh; left_foot is the
        # toes' joint and left_hand the fingers'.
        "title": "SMPL",
        "hips": ["pelvis"], "spine": ["spine1"], "chest": ["spine2"], "upper_chest": ["spine3"],
        "neck": ["neck"], "head": ["head"],
        "shoulder": ["{left}_collar", "{L}_Collar"],
        "upper_arm": ["{left}_shoulder", "{L}_Shoulder"],
        "forearm": ["{left}_elbow", "{L}_Elbow"], "hand": ["{left}_wrist", "{L}_Wrist"],
        "thigh": ["{left}_hip", "{L}_Hip"], "shin": ["{left}_knee", "{L}_Knee"],
        "foot": ["{left}_ankle", "{L}_Ankle"], "toe": ["{left}_foot", "{L}_Foot"],
        # SMPL-H and SMPL-X have no hand joint: the middle finger's first curls them.
        "fingers": ["{left}_hand", "{L}_Hand", "{left}_middle1"],
        "other": ["jaw", "{left}_eye", "{left}_eye_smplhf",
                  "{left}_thumb1", "{left}_thumb2", "{left}_thumb3",
                  "{left}_index1", "{left}_index2", "{left}_index3",
                  "{left}_middle2", "{left}_middle3",
                  "{left}_ring1", "{left}_ring2", "{left}_ring3",
                  "{left}_pinky1", "{left}_pinky2", "{left}_pinky3"],
    },
    "vrm": {
        # VRM 1.0's humanBones, which are Unity's HumanBodyBones in lower camel case.
        "title": "VRM humanoid",
        "hips": ["hips"], "spine": ["spine"], "chest": ["chest"], "upper_chest": ["upperChest"],
        "neck": ["neck"], "head": ["head"],
        "shoulder": ["{left}Shoulder"], "upper_arm": ["{left}UpperArm"],
        "forearm": ["{left}LowerArm"], "hand": ["{left}Hand"],
        "thigh": ["{left}UpperLeg"], "shin": ["{left}LowerLeg"], "foot": ["{left}Foot"],
        "toe": ["{left}Toes"], "fingers": ["{left}MiddleProximal"],
        "other": ["jaw", "{left}Eye", "{left}ThumbMetacarpal", "{left}ThumbProximal",
                  "{left}ThumbIntermediate", "{left}ThumbDistal",
                  "{left}IndexProximal", "{left}IndexIntermediate", "{left}IndexDistal",
                  "{left}MiddleIntermediate", "{left}MiddleDistal",
                  "{left}RingProximal", "{left}RingIntermediate", "{left}RingDistal",
                  "{left}LittleProximal", "{left}LittleIntermediate", "{left}LittleDistal"],
    },
    "vroid": {
        "title": "VRoid",
        "hips": ["J_Bip_C_Hips"], "spine": ["J_Bip_C_Spine"], "chest": ["J_Bip_C_Chest"],
        "upper_chest": ["J_Bip_C_UpperChest"], "neck": ["J_Bip_C_Neck"],
        "head": ["J_Bip_C_Head"],
        "shoulder": ["J_Bip_{L}_Shoulder"], "upper_arm": ["J_Bip_{L}_UpperArm"],
        "forearm": ["J_Bip_{L}_LowerArm"], "hand": ["J_Bip_{L}_Hand"],
        "thigh": ["J_Bip_{L}_UpperLeg"], "shin": ["J_Bip_{L}_LowerLeg"],
        "foot": ["J_Bip_{L}_Foot"], "toe": ["J_Bip_{L}_ToeBase"],
        "fingers": ["J_Bip_{L}_Middle1"],
        "other": [],
    },
    "kaykit": {
        # KayKit's wrist joint turns the hand; its hand joint curls the fingers.
        "title": "KayKit",
        "hips": ["hips"], "spine": ["spine"], "chest": ["chest"], "neck": ["neck"],
        "head": ["head"],
        "shoulder": ["shoulder.{l}"], "upper_arm": ["upperarm.{l}"],
        "forearm": ["lowerarm.{l}"], "hand": ["wrist.{l}"],
        "thigh": ["upperleg.{l}"], "shin": ["lowerleg.{l}"], "foot": ["foot.{l}"],
        "toe": ["toes.{l}"], "fingers": ["hand.{l}"],
        "other": ["root", "handslot.{l}"],
    },
    "rigify": {
        # Rigify's spine chain starts at the hips: spine is the pelvis, spine.006 the head.
        "title": "Rigify",
        "hips": ["spine"], "spine": ["spine.001"], "chest": ["spine.002"],
        "upper_chest": ["spine.003"], "neck": ["spine.004"], "upper_neck": ["spine.005"],
        "head": ["spine.006"],
        "shoulder": ["shoulder.{L}"], "upper_arm": ["upper_arm.{L}"],
        "forearm": ["forearm.{L}"], "hand": ["hand.{L}"],
        "thigh": ["thigh.{L}"], "shin": ["shin.{L}"], "foot": ["foot.{L}"], "toe": ["toe.{L}"],
        "other": ["upper_arm.{L}.001", "forearm.{L}.001", "thigh.{L}.001", "shin.{L}.001",
                  "pelvis.{L}", "breast.{L}", "heel.02.{L}", "palm.01.{L}", "palm.02.{L}",
                  "palm.03.{L}", "palm.04.{L}"],
    },
    "unreal": {
        "title": "Unreal Engine mannequin",
        "hips": ["pelvis"], "spine": ["spine_01"], "chest": ["spine_02"],
        "upper_chest": ["spine_03"], "neck": ["neck_01"], "upper_neck": ["neck_02"],
        "head": ["head"],
        "shoulder": ["clavicle_{l}"], "upper_arm": ["upperarm_{l}"],
        "forearm": ["lowerarm_{l}"], "hand": ["hand_{l}"],
        "thigh": ["thigh_{l}"], "shin": ["calf_{l}"], "foot": ["foot_{l}"], "toe": ["ball_{l}"],
        "fingers": ["middle_01_{l}"],
        "other": ["root", "spine_04", "spine_05", "upperarm_twist_01_{l}",
                  "lowerarm_twist_01_{l}", "thigh_twist_01_{l}", "calf_twist_01_{l}",
                  "ik_foot_root", "ik_hand_root", "thumb_01_{l}", "index_01_{l}",
                  "ring_01_{l}", "pinky_01_{l}"],
    },
    "makehuman": {
        # MakeHuman's default rig (--model human --rig default): five spine bones from the
        # pelvis up, every limb bone split in two (the second of each not given a role).
        "title": "MakeHuman",
        "hips": ["root"], "spine": ["spine04"], "chest": ["spine02"],
        "upper_chest": ["spine01"], "neck": ["neck01"], "upper_neck": ["neck02"],
        "head": ["head"],
        "shoulder": ["clavicle.{L}"], "upper_arm": ["upperarm01.{L}"],
        "forearm": ["lowerarm01.{L}"], "hand": ["wrist.{L}"],
        "thigh": ["upperleg01.{L}"], "shin": ["lowerleg01.{L}"], "foot": ["foot.{L}"],
        "toe": ["toe1-1.{L}"], "fingers": ["finger3-1.{L}"],
        "other": ["spine05", "spine03", "neck03", "pelvis.{L}", "shoulder01.{L}",
                  "upperarm02.{L}", "lowerarm02.{L}", "upperleg02.{L}", "lowerleg02.{L}",
                  "eye.{L}", "jaw", "metacarpal1.{L}", "metacarpal2.{L}", "metacarpal3.{L}",
                  "metacarpal4.{L}", "finger1-1.{L}", "finger2-1.{L}", "finger4-1.{L}",
                  "finger5-1.{L}"],
    },
    "biped": {
        "title": "3ds Max Biped",
        "hips": ["Bip01 Pelvis"], "spine": ["Bip01 Spine"], "chest": ["Bip01 Spine1"],
        "upper_chest": ["Bip01 Spine2"], "neck": ["Bip01 Neck"], "head": ["Bip01 Head"],
        "shoulder": ["Bip01 {L} Clavicle"], "upper_arm": ["Bip01 {L} UpperArm"],
        "forearm": ["Bip01 {L} Forearm"], "hand": ["Bip01 {L} Hand"],
        "thigh": ["Bip01 {L} Thigh"], "shin": ["Bip01 {L} Calf"], "foot": ["Bip01 {L} Foot"],
        "toe": ["Bip01 {L} Toe0"], "fingers": ["Bip01 {L} Finger2"],
        "other": ["Bip01", "Bip01 HeadNub", "Bip01 {L} Finger0", "Bip01 {L} Finger1",
                  "Bip01 {L} Toe0Nub"],
    },
}
