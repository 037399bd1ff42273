"""Bad glTF input, one case per failure class: each is one line naming the file and the exact
place (JSON pointer, GLB header or chunk), never a traceback or another exception type."""

from __future__ import annotations

import pytest

from skinrender.gltf import load_document

from .gltf_tools import expect_error, load_everything, skinned_builder

DELETE = object()


def edit(doc: dict, changes) -> None:
    """Apply [(pointer-like path "a/0/b", value or DELETE)] to ``doc``."""
    for path, value in changes:
        *parents, last = path.split("/")
        node = doc
        for key in parents:
            node = node[int(key)] if isinstance(node, list) else node[key]
        key = int(last) if isinstance(node, list) else last
        if value is DELETE:
            del node[key]
        elif isinstance(node, list) and key == len(node):
            node.append(value)
        else:
            node[key] = value


def glb_with(tmp_path, changes, name="bad.glb"):
    b = skinned_builder()
    edit(b.json, changes)
    path = tmp_path / name
    path.write_bytes(b.to_glb())
    return path


# (case id, changes to the skinned model's JSON, JSON pointer, phrase of the message).
# Accessors: 0 POSITION, 1 NORMAL, 2 TEXCOORD_0, 3 JOINTS_0, 4 WEIGHTS_0, 5 morph POSITION,
# 6 indices, 7 inverseBindMatrices, 8 times, 9 rotations, 10 translations, 11 weights.
# Nodes: 0 root -> 1 hip -> 2 knee; 3 the skinned quad. 13 bufferViews, 1 buffer.
JSON_CASES = [
    # top level
    ("no asset", [("asset", DELETE)], "/", "'asset' is required"),
    ("glTF 1", [("asset/version", "1.0")], "/asset/version", "glTF 1.0 is not supported"),
    ("version not a string", [("asset/version", 2)], "/asset/version", "must be a string"),
    ("version not a version", [("asset/version", "2.0.1")], "/asset/version",
     "not a version"),
    ("minVersion too new", [("asset/version", "2.1"), ("asset/minVersion", "2.1")],
     "/asset/minVersion", "needs glTF 2.1"),
    ("required but not used", [("extensionsRequired", ["KHR_materials_unlit"])],
     "/extensionsRequired/0", "not listed in extensionsUsed"),
    ("required unsupported", [("extensionsUsed", ["KHR_texture_basisu"]),
                              ("extensionsRequired", ["KHR_texture_basisu"])],
     "/extensionsRequired/0", "KHR_texture_basisu is required but not supported"),
    ("array not an array", [("nodes", {})], "/nodes", "must be an array"),
    ("entry not an object", [("nodes/0", 5)], "/nodes/0", "must be an object"),
    ("top-level scene", [("scene", 3)], "/scene", "scene 3 does not exist (the file has 1)"),
    # accessors
    ("count a string", [("accessors/0/count", "4")], "/accessors/0/count",
     "must be an integer, not a string"),
    ("count a boolean", [("accessors/0/count", True)], "/accessors/0/count",
     "must be an integer, not a boolean"),
    ("count a float", [("accessors/0/count", 4.0)], "/accessors/0/count",
     "must be an integer, not a number"),
    ("count 0", [("accessors/0/count", 0)], "/accessors/0/count", "must be at least 1"),
    ("componentType", [("accessors/0/componentType", 5124)], "/accessors/0/componentType",
     "5124 is not one of"),
    ("accessor type", [("accessors/0/type", "VEC5")], "/accessors/0/type",
     "'VEC5' is not one of"),
    ("normalized float", [("accessors/0/normalized", True)], "/accessors/0/normalized",
     "must not be true for FLOAT"),
    ("byteOffset without bufferView", [("accessors/11/bufferView", DELETE),
                                       ("accessors/11/byteOffset", 0)],
     "/accessors/11/byteOffset", "must not be given without a bufferView"),
    ("accessor past its bufferView", [("accessors/0/count", 5)], "/accessors/0",
     "past the end of bufferView 0"),
    ("misaligned byteOffset", [("accessors/0/byteOffset", 2)], "/accessors/0/byteOffset",
     "2 is not a multiple of 4"),
    ("misaligned in the buffer", [("bufferViews/0/byteOffset", 2)], "/accessors/0",
     "starts at byte 2 of buffer 0"),
    ("stride smaller than element", [("bufferViews/0/byteStride", 8)], "/accessors/0",
     "12 bytes, more than bufferView 0's byteStride 8"),
    ("stride not a multiple of 4", [("bufferViews/0/byteStride", 14)],
     "/bufferViews/0/byteStride", "must be a multiple of 4"),
    ("stride too small", [("bufferViews/0/byteStride", 2)], "/bufferViews/0/byteStride",
     "must be at least 4"),
    ("bufferView past its buffer", [("bufferViews/12/byteLength", 1000)], "/bufferViews/12",
     "outside buffer 0"),
    ("bufferView.buffer", [("bufferViews/0/buffer", 1)], "/bufferViews/0/buffer",
     "buffer 1 does not exist (the file has 1)"),
    ("bufferView.target", [("bufferViews/0/target", 1234)], "/bufferViews/0/target",
     "1234 is not one of"),
    ("sparse count above count", [("accessors/11/sparse", {
        "count": 4, "indices": {"bufferView": 6, "componentType": 5123},
        "values": {"bufferView": 12}})], "/accessors/11/sparse/count", "must be at most 3"),
    ("sparse index type", [("accessors/11/sparse", {
        "count": 1, "indices": {"bufferView": 6, "componentType": 5122},
        "values": {"bufferView": 12}})], "/accessors/11/sparse/indices/componentType",
     "5122 is not one of"),
    ("sparse view with a stride", [("bufferViews/12/byteStride", 4), ("accessors/11/sparse", {
        "count": 1, "indices": {"bufferView": 12, "componentType": 5125},
        "values": {"bufferView": 12}})], "/accessors/11/sparse/indices/bufferView",
     "has a byteStride"),
    ("sparse values past their view", [("accessors/11/sparse", {
        "count": 3, "indices": {"bufferView": 6, "componentType": 5123},
        "values": {"bufferView": 12, "byteOffset": 4}})], "/accessors/11/sparse/values",
     "past the end of bufferView 12"),
    ("min of the wrong length", [("accessors/0/min", [0, 0])], "/accessors/0/min",
     "must have 3 numbers"),
    # images, samplers, textures, materials, cameras
    ("image with uri and bufferView", [("images/0/uri", "a.png")], "/images/0",
     "exactly one of uri and bufferView"),
    ("image without mimeType", [("images/0/mimeType", DELETE)], "/images/0",
     "needs a mimeType"),
    ("texture source", [("textures/0/source", 5)], "/textures/0/source",
     "image 5 does not exist (the file has 1)"),
    ("texture sampler", [("textures/0/sampler", 3)], "/textures/0/sampler",
     "sampler 3 does not exist"),
    ("magFilter", [("samplers/0/magFilter", 9984)], "/samplers/0/magFilter",
     "9984 is not one of 9728 (NEAREST), 9729 (LINEAR)"),
    ("wrapS", [("samplers/0/wrapS", 1)], "/samplers/0/wrapS", "1 is not one of"),
    ("material texture", [("materials/0/pbrMetallicRoughness/baseColorTexture/index", 4)],
     "/materials/0/pbrMetallicRoughness/baseColorTexture/index", "texture 4 does not exist"),
    ("texture transform offset",
     [("materials/0/pbrMetallicRoughness/baseColorTexture/extensions",
       {"KHR_texture_transform": {"offset": [1]}})],
     "/materials/0/pbrMetallicRoughness/baseColorTexture/extensions/KHR_texture_transform"
     "/offset", "must have 2 numbers"),
    ("texture transform rotation",
     [("materials/0/pbrMetallicRoughness/baseColorTexture/extensions",
       {"KHR_texture_transform": {"rotation": "x"}})],
     "/materials/0/pbrMetallicRoughness/baseColorTexture/extensions/KHR_texture_transform"
     "/rotation", "must be a number"),
    ("texture transform texCoord",
     [("materials/0/pbrMetallicRoughness/baseColorTexture/extensions",
       {"KHR_texture_transform": {"texCoord": -1}})],
     "/materials/0/pbrMetallicRoughness/baseColorTexture/extensions/KHR_texture_transform"
     "/texCoord", "must be at least 0"),
    ("texture extensions not an object",
     [("materials/0/pbrMetallicRoughness/baseColorTexture/extensions", [])],
     "/materials/0/pbrMetallicRoughness/baseColorTexture/extensions", "must be an object"),
    ("metallicFactor", [("materials/0/pbrMetallicRoughness/metallicFactor", 2)],
     "/materials/0/pbrMetallicRoughness/metallicFactor", "must be at most 1"),
    ("baseColorFactor", [("materials/0/pbrMetallicRoughness/baseColorFactor", [1, 1, 1])],
     "/materials/0/pbrMetallicRoughness/baseColorFactor", "must have 4 numbers"),
    ("alphaMode", [("materials/0/alphaMode", "opaque")], "/materials/0/alphaMode",
     "'opaque' is not one of 'OPAQUE', 'MASK', 'BLEND'"),
    ("camera type", [("cameras/0/type", "fisheye")], "/cameras/0/type", "is not one of"),
    ("camera znear", [("cameras/0/perspective/znear", 0)], "/cameras/0/perspective/znear",
     "must be greater than 0"),
    # meshes
    ("attribute accessor", [("meshes/0/primitives/0/attributes/POSITION", 99)],
     "/meshes/0/primitives/0/attributes/POSITION", "accessor 99 does not exist (the file has 12)"),
    ("indices accessor", [("meshes/0/primitives/0/indices", 99)],
     "/meshes/0/primitives/0/indices", "accessor 99 does not exist"),
    ("primitive material", [("meshes/0/primitives/0/material", 3)],
     "/meshes/0/primitives/0/material", "material 3 does not exist (the file has 1)"),
    ("target accessor", [("meshes/0/primitives/0/targets/0/POSITION", 99)],
     "/meshes/0/primitives/0/targets/0/POSITION", "accessor 99 does not exist"),
    ("mode", [("meshes/0/primitives/0/mode", 7)], "/meshes/0/primitives/0/mode",
     "7 is not one of 0 (POINTS)"),
    ("POSITION not VEC3", [("accessors/0/type", "VEC2"), ("accessors/0/min", DELETE),
                           ("accessors/0/max", DELETE)],
     "/meshes/0/primitives/0/attributes/POSITION",
     "accessor 0 is VEC2 of FLOAT; POSITION must be VEC3 of FLOAT"),
    ("indices of floats", [("meshes/0/primitives/0/indices", 8)],
     "/meshes/0/primitives/0/indices", "indices must be SCALAR of UNSIGNED_BYTE"),
    ("JOINTS of floats", [("meshes/0/primitives/0/attributes/JOINTS_0", 4)],
     "/meshes/0/primitives/0/attributes/JOINTS_0",
     "JOINTS_0 must be VEC4 of UNSIGNED_BYTE, UNSIGNED_SHORT"),
    ("attribute counts differ", [("meshes/0/primitives/0/attributes/NORMAL", 10)],
     "/meshes/0/primitives/0/attributes/NORMAL", "accessor 10 has count 3"),
    ("target count differs", [("meshes/0/primitives/0/targets/0/POSITION", 10)],
     "/meshes/0/primitives/0/targets/0/POSITION", "the primitive has 4 vertices"),
    ("vertex attribute not 4-byte aligned", [("accessors/2/componentType", 5121),
                                             ("accessors/2/normalized", True)],
     "/meshes/0/primitives/0/attributes/TEXCOORD_0", "must start on 4-byte boundaries"),
    ("primitives' targets differ", [("meshes/0/primitives/1", {"attributes": {"POSITION": 0}})],
     "/meshes/0/primitives/1/targets", "0 morph targets, but /meshes/0/primitives/0 has 1"),
    ("mesh weights", [("meshes/0/weights", [0, 0])], "/meshes/0/weights",
     "2 weights for 1 morph targets"),
    ("no primitives", [("meshes/0/primitives", [])], "/meshes/0/primitives",
     "must have at least 1 item"),
    ("no attributes", [("meshes/0/primitives/0/attributes", {})],
     "/meshes/0/primitives/0/attributes", "at least one attribute"),
    # skins
    ("skin joint", [("skins/0/joints", [1, 9])], "/skins/0/joints/1",
     "node 9 does not exist (the file has 4)"),
    ("skin joint twice", [("skins/0/joints", [1, 1])], "/skins/0/joints/1",
     "node 1 is listed twice (also at /skins/0/joints/0)"),
    ("skin skeleton", [("skins/0/skeleton", 9)], "/skins/0/skeleton", "node 9 does not exist"),
    ("skin matrices accessor", [("skins/0/inverseBindMatrices", 99)],
     "/skins/0/inverseBindMatrices", "accessor 99 does not exist"),
    ("inverse binds not MAT4", [("skins/0/inverseBindMatrices", 0)],
     "/skins/0/inverseBindMatrices", "inverseBindMatrices must be MAT4 of FLOAT"),
    ("too few inverse binds", [("skins/0/joints", [1, 2, 0])], "/skins/0/inverseBindMatrices",
     "accessor 7 has 2 matrices for 3 joints"),
    # nodes and scenes
    ("child", [("nodes/0/children", [9])], "/nodes/0/children/0", "node 9 does not exist"),
    ("node mesh", [("nodes/3/mesh", 5)], "/nodes/3/mesh", "mesh 5 does not exist (the file has 1)"),
    ("node skin", [("nodes/3/skin", 5)], "/nodes/3/skin", "skin 5 does not exist"),
    ("node camera", [("nodes/0/camera", 5)], "/nodes/0/camera", "camera 5 does not exist"),
    ("cycle", [("nodes/2/children", [0])], "/nodes/0", "node 0 is its own ancestor"),
    ("two parents", [("nodes/3/children", [2])], "/nodes/3/children/0",
     "node 2 already has parent 1"),
    ("own child", [("nodes/2/children", [2])], "/nodes/2/children/0", "lists itself"),
    ("scene root is a child", [("scenes/0/nodes", [0, 1])], "/scenes/0/nodes/1",
     "node 1 is a child of node 0"),
    ("scene node", [("scenes/0/nodes", [0, 7])], "/scenes/0/nodes/1", "node 7 does not exist"),
    ("skin without mesh", [("nodes/3/mesh", DELETE)], "/nodes/3/skin",
     "a node with a skin must have a mesh"),
    ("skinned mesh without joints", [("meshes/0/primitives/0/attributes/JOINTS_0", DELETE)],
     "/nodes/3/skin", "primitive 0 of mesh 0 has no JOINTS_0"),
    ("matrix and TRS", [("nodes/1/matrix", [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1])],
     "/nodes/1/translation", "must not be given with a matrix"),
    ("matrix length", [("nodes/0/matrix", [1.0] * 15)], "/nodes/0/matrix",
     "must have 16 numbers, not 15"),
    ("rotation range", [("nodes/2/rotation", [0, 0, 0, 2])], "/nodes/2/rotation/3",
     "must be at most 1"),
    ("translation not numbers", [("nodes/1/translation", ["a", 0, 0])],
     "/nodes/1/translation/0", "must be a number, not a string"),
    ("node weights", [("nodes/3/weights", [1, 2])], "/nodes/3/weights",
     "2 weights for 1 morph targets of mesh 0"),
    # animations
    ("channel sampler", [("animations/0/channels/0/sampler", 5)],
     "/animations/0/channels/0/sampler", "sampler 5 does not exist (the animation has 3)"),
    ("channel node", [("animations/0/channels/0/target/node", 9)],
     "/animations/0/channels/0/target/node", "node 9 does not exist"),
    ("channel path", [("animations/0/channels/0/target/path", "skew")],
     "/animations/0/channels/0/target/path", "'skew' is not one of 'translation'"),
    ("interpolation", [("animations/0/samplers/0/interpolation", "CUBIC")],
     "/animations/0/samplers/0/interpolation", "'CUBIC' is not one of"),
    ("sampler input", [("animations/0/samplers/0/input", 99)],
     "/animations/0/samplers/0/input", "accessor 99 does not exist"),
    ("sampler output", [("animations/0/samplers/0/output", 99)],
     "/animations/0/samplers/0/output", "accessor 99 does not exist"),
    ("input not float", [("animations/0/samplers/0/input", 6)],
     "/animations/0/samplers/0/input", "an animation input must be SCALAR of FLOAT"),
    ("output of the wrong type", [("animations/0/samplers/0/output", 10)],
     "/animations/0/samplers/0/output", "the output for rotation (used by "
     "/animations/0/channels/0) must be VEC4 of"),
    ("output count", [("animations/0/samplers/0/interpolation", "CUBICSPLINE")],
     "/animations/0/samplers/0/output", "3 keyframes of rotation (CUBICSPLINE) need 9"),
    ("weights without targets", [("animations/0/channels/2/target/node", 1)],
     "/animations/0/channels/2/target", "node 1, which has no mesh with morph targets"),
    ("channel target twice", [("animations/0/channels/1/target", {"node": 2, "path": "rotation"})],
     "/animations/0/channels/1/target",
     "node 2 rotation is already animated by /animations/0/channels/0"),
    ("CUBICSPLINE of one key", [("accessors/8/count", 1), ("accessors/8/min", [0]),
                                ("accessors/8/max", [0]),
                                ("animations/0/samplers/0/interpolation", "CUBICSPLINE")],
     "/animations/0/samplers/0/input", "CUBICSPLINE needs at least 2"),
    ("no channels", [("animations/0/channels", [])], "/animations/0/channels",
     "must have at least 1 item"),
]


@pytest.mark.parametrize("changes, pointer, phrase",
                         [case[1:] for case in JSON_CASES], ids=[case[0] for case in JSON_CASES])
def test_invalid_json_is_located(tmp_path, changes, pointer, phrase):
    expect_error(glb_with(tmp_path, changes), pointer, phrase, read=load_document)


def test_the_example_message_reads_exactly(tmp_path):
    path = glb_with(tmp_path, [("accessors/7/bufferView", 99)], name="Fox.glb")
    message = expect_error(path, "/accessors/7/bufferView", read=load_document)
    assert message == (f"{path}: /accessors/7/bufferView: bufferView 99 does not exist "
                       "(the file has 13)")


def test_the_base_model_is_valid(tmp_path):
    """The cases above fail because of their change alone."""
    load_everything(glb_with(tmp_path, []))
