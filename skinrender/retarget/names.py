"""Joint names as the matching compares them: a name's key (what conventions look up) and
its normalized form (side marker and core), without the namespaces and prefixes that
exporters add.

``key("mixamorig:LeftArm")`` is ``"leftarm"``; ``normalized("mixamorig:LeftArm")``,
``normalized("Arm_L")`` and ``normalized("arm.l")`` are all ``("L", "arm")``.
"""

from __future__ import annotations

import re

# Namespaces end at the last of these (Mixamo's "mixamorig:", Maya's "Beta:", a
# Blender export's "Armature|").
NAMESPACE_END = re.compile(r"^.*[:|]")
# Prefixes that tools put before the bone's own name: Rigify's deformation, original and
# mechanism bones, Mixamo's namespace once ':' is sanitized away (three.js does), 3ds Max
# Biped's "Bip01 ", Character Creator's "CC_Base_", VRoid's "J_Bip_", Bandai's "joint_".
PREFIXES = re.compile(r"^(?:DEF[-_.]|ORG[-_.]|MCH[-_.]|mixamorig\d*_?(?=[A-Z])|Bip0*1[ _]|"
                      r"CC_Base_|J_Bip_|joint_)", re.IGNORECASE)
SEPARATORS = re.compile(r"[\s_.\-]+")

# Side markers, tried in order on the name without its namespace and prefixes; each has
# one group, the marker's letter or word.
SIDE_MARKERS = (
    re.compile(r"^(left|right)(?=.)", re.IGNORECASE),                 # LeftArm, left_hip
    re.compile(r"(?<=.)[\s_.\-]?(left|right)$", re.IGNORECASE),       # ArmLeft, arm_right
    re.compile(r"[\s_.\-]([LR])(?=(?:[\s_.\-]\d+)?$)", re.IGNORECASE),  # hand.l, Arm_L, thigh.L.001
    re.compile(r"^([LR])[\s_.\-](?=.)", re.IGNORECASE),               # L_Hip, L Thigh
    re.compile(r"(?<=.)[\s_.\-]([LR])[\s_.\-](?=.)", re.IGNORECASE),  # C_L_Arm
    re.compile(r"^([lr])(?=[A-Z])"),                                  # lShldr, rForeArm (Daz)
    re.compile(r"^([LR])(?=[A-Z][a-z])"),                             # LHipJoint, RThumb (CMU)
)


def bare(name: str) -> str:
    """The name without namespace and tool prefixes, in its own case."""
    return PREFIXES.sub("", NAMESPACE_END.sub("", name.strip()))


def key(name: str) -> str:
    """Lower case, no namespace, prefixes or separators: what the conventions table is
    looked up by (``"DEF-upper_arm.L"`` -> ``"upperarml"``)."""
    return SEPARATORS.sub("", bare(name)).lower()


def normalized(name: str) -> tuple[str, str]:
    """(side, core): side "L", "R" or "" (none found), core the rest as a key
    (``"lShldr"`` -> ``("L", "shldr")``, ``"Hips"`` -> ``("", "hips")``)."""
    text = bare(name)
    for marker in SIDE_MARKERS:
        found = marker.search(text)
        if found:
            side = found.group(1)[0].upper()
            core = text[:found.start(1)] + text[found.end(1):]
            core = SEPARATORS.sub("", core).lower()
            if core:
                return side, core
    return "", SEPARATORS.sub("", text).lower()
