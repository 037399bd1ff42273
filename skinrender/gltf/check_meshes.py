"""Validation of meshes (primitives, attributes, morph targets) and skins.

Rules beyond types and ranges (each a MUST of the spec):
- each attribute's accessor has the type and format of the spec's table (usage.py);
  names outside the table (``_CUSTOM``, extensions') only need a valid accessor;
- all attributes of a primitive, and of each of its morph targets, have the same count;
- vertex attribute elements start on 4-byte boundaries: their accessor's byteOffset and
  effective stride (byteStride, or the element size when tightly packed) are multiples of 4;
- ``indices`` is SCALAR of UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT, not normalized;
- all primitives of a mesh have the same number of morph targets, and ``mesh.weights``
  has one weight per target;
- a skin's inverseBindMatrices is MAT4 of FLOAT with at least as many elements as joints.
"""

from __future__ import annotations

from .extensions import MESH_QUANTIZATION, check_extension_objects
from .layout import FLOAT, element_size
from .usage import INDEX_FORMATS, attribute_rule, require

MODES = {0: "POINTS", 1: "LINES", 2: "LINE_LOOP", 3: "LINE_STRIP", 4: "TRIANGLES",
         5: "TRIANGLE_STRIP", 6: "TRIANGLE_FAN"}


def check_meshes(fields) -> None:
    quantized = MESH_QUANTIZATION in fields.root.get("extensionsUsed", ())
    for _, mesh, ptr in fields.objects(fields.root, "", "meshes"):
        targets = None
        for _, prim, where in fields.objects(mesh, ptr, "primitives", required=True,
                                             min_items=1):
            n = _check_primitive(fields, prim, where, quantized)
            if targets is None:
                targets, first = n, where
            elif n != targets:
                raise fields.error(f"{where}/targets", f"{n} morph targets, but {first} has "
                                   f"{targets}; all primitives of a mesh must have as many")
        weights = fields.numbers(mesh, ptr, "weights")
        if weights is not None and len(weights) != targets:
            raise fields.error(f"{ptr}/weights", f"{len(weights)} weights for {targets} "
                               "morph targets")


def _check_primitive(fields, prim, ptr, quantized) -> int:
    """Checks one primitive; returns its number of morph targets."""
    attributes = fields.object(prim, ptr, "attributes", required=True)
    if not attributes:
        raise fields.error(f"{ptr}/attributes", "must name at least one attribute")
    count = _check_attributes(fields, attributes, f"{ptr}/attributes", None, False, quantized)
    indices = fields.index(prim, ptr, "indices", "accessors")
    if indices is not None:
        require(fields, indices, f"{ptr}/indices", "indices", ("SCALAR",), INDEX_FORMATS)
    fields.index(prim, ptr, "material", "materials")
    fields.enum(prim, ptr, "mode", MODES)
    targets = fields.objects(prim, ptr, "targets")
    for _, target, where in targets:
        _check_attributes(fields, target, where, count, True, quantized)
    check_extension_objects(fields, prim, ptr, "primitive")
    return len(targets)


def _check_attributes(fields, attributes, ptr, count, target, quantized) -> int:
    """Checks an attributes object (or a morph target); returns their common count."""
    first = None
    for name in attributes:
        where = f"{ptr}/{name.replace('~', '~0').replace('/', '~1')}"
        fields.check_index(attributes[name], where, "accessors")
        index = attributes[name]
        rule = attribute_rule(name, target, quantized)
        if rule is not None:
            acc = require(fields, index, where, name, *rule)
        else:
            acc = fields.root["accessors"][index]
        _check_vertex_alignment(fields, acc, index, where)
        if count is None:
            count, first = acc["count"], where
        elif acc["count"] != count:
            other = f"{first} has {count}" if first else f"the primitive has {count} vertices"
            raise fields.error(where, f"accessor {index} has count {acc['count']}, but {other}")
    return count


def _check_vertex_alignment(fields, acc, index, where) -> None:
    if "bufferView" not in acc:
        return
    view = fields.root["bufferViews"][acc["bufferView"]]
    stride = view.get("byteStride", element_size(acc["type"], acc["componentType"]))
    offset = acc.get("byteOffset", 0)
    if offset % 4 or stride % 4:
        raise fields.error(where, f"accessor {index} has byteOffset {offset} and elements "
                           f"{stride} bytes apart; vertex attributes must start on 4-byte "
                           "boundaries (both multiples of 4)")


def check_skins(fields) -> None:
    for _, skin, ptr in fields.objects(fields.root, "", "skins"):
        joints = fields.indices(skin, ptr, "joints", "nodes", required=True, min_items=1)
        fields.index(skin, ptr, "skeleton", "nodes")
        ibm = fields.index(skin, ptr, "inverseBindMatrices", "accessors")
        if ibm is not None:
            where = f"{ptr}/inverseBindMatrices"
            acc = require(fields, ibm, where, "inverseBindMatrices", ("MAT4",), {(FLOAT, False)})
            if acc["count"] < len(joints):
                raise fields.error(where, f"accessor {ibm} has {acc['count']} matrices for "
                                   f"{len(joints)} joints")
