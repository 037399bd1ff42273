"""What an accessor must be for the role it plays: the spec's tables of allowed types.

A format is (componentType, normalized). The tables are glTF 2.0, 3.7.2.1 (mesh
attributes), 3.7.2.2 (morph targets) and 3.11 (animation samplers), widened as
KHR_mesh_quantization allows when a file uses that extension.
"""

from __future__ import annotations

import re

from .layout import (BYTE, FLOAT, SHORT, UNSIGNED_BYTE, UNSIGNED_INT, UNSIGNED_SHORT,
                     describe_format)

F = {(FLOAT, False)}
UNORM = {(UNSIGNED_BYTE, True), (UNSIGNED_SHORT, True)}
SNORM = {(BYTE, True), (SHORT, True)}
INTS = {(BYTE, False), (UNSIGNED_BYTE, False), (SHORT, False), (UNSIGNED_SHORT, False)}
INDEX_FORMATS = {(UNSIGNED_BYTE, False), (UNSIGNED_SHORT, False), (UNSIGNED_INT, False)}

# attribute name pattern -> (types, formats), for a primitive's attributes.
ATTRIBUTES = [
    (r"POSITION", ("VEC3",), F),
    (r"NORMAL", ("VEC3",), F),
    (r"TANGENT", ("VEC4",), F),
    (r"TEXCOORD_\d+", ("VEC2",), F | UNORM),
    (r"COLOR_\d+", ("VEC3", "VEC4"), F | UNORM),
    (r"JOINTS_\d+", ("VEC4",), {(UNSIGNED_BYTE, False), (UNSIGNED_SHORT, False)}),
    (r"WEIGHTS_\d+", ("VEC4",), F | UNORM),
]
TARGET_ATTRIBUTES = [
    (r"POSITION", ("VEC3",), F),
    (r"NORMAL", ("VEC3",), F),
    (r"TANGENT", ("VEC3",), F),
    (r"TEXCOORD_\d+", ("VEC2",), F | UNORM | SNORM),
    (r"COLOR_\d+", ("VEC3", "VEC4"), F | UNORM | SNORM),
]
# KHR_mesh_quantization: extra formats on top of the tables above.
QUANTIZED = {"POSITION": INTS | UNORM | SNORM, "NORMAL": SNORM, "TANGENT": SNORM,
             "TEXCOORD": INTS | UNORM | SNORM}
QUANTIZED_TARGETS = {"POSITION": {(BYTE, False), (SHORT, False)} | SNORM, "NORMAL": SNORM,
                     "TANGENT": SNORM, "TEXCOORD": INTS | UNORM | SNORM}

ANIMATION_OUTPUTS = {
    "translation": (("VEC3",), F),
    "rotation": (("VEC4",), F | UNORM | SNORM),
    "scale": (("VEC3",), F),
    "weights": (("SCALAR",), F | UNORM | SNORM),
}


def attribute_rule(name: str, target: bool, quantized: bool):
    """(types, formats) an attribute called ``name`` must have, or None for names the spec
    leaves open (application-specific ``_NAME``s and extensions' attributes)."""
    for pattern, types, formats in (TARGET_ATTRIBUTES if target else ATTRIBUTES):
        if re.fullmatch(pattern, name):
            if quantized:
                extra = QUANTIZED_TARGETS if target else QUANTIZED
                formats = formats | extra.get(name.split("_")[0], set())
            return types, formats
    return None


def require(fields, index: int, where: str, role: str, types, formats) -> dict:
    """Accessor ``index`` (referenced at ``where``) has one of ``types`` and ``formats``."""
    acc = fields.root["accessors"][index]
    fmt = (acc["componentType"], bool(acc.get("normalized", False)))
    if acc["type"] not in types or fmt not in formats:
        wanted = " or ".join(types) + " of " + ", ".join(
            sorted(describe_format(*f) for f in formats))
        raise fields.error(where, f"accessor {index} is {acc['type']} of "
                           f"{describe_format(*fmt)}; {role} must be {wanted}")
    return acc
