"""Property tests for the glTF layer: whatever the bytes or the JSON, load_document and every
read after it raise only FormatError (one line), and no URI reads outside the folder."""

from __future__ import annotations

import json
import os
import struct

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from skinrender.errors import FormatError
from skinrender.gltf import load_document

from .gltf_tools import load_everything, skinned_builder

# The number of examples and the seed come from the profile (tests/conftest.py): fixed for
# make test, many and random for make fuzz.
SETTINGS = settings(suppress_health_check=[HealthCheck.too_slow,
                                           HealthCheck.function_scoped_fixture])

BASE = skinned_builder()
GLB = BASE.to_glb()
JSON_LENGTH = struct.unpack_from("<I", GLB, 12)[0]
DOC = json.loads(GLB[20:20 + JSON_LENGTH])
BIN = GLB[28 + JSON_LENGTH:]


def only_format_errors(path) -> None:
    try:
        load_everything(path)
    except FormatError as e:
        assert "\n" not in str(e)
        assert str(e).startswith(f"{path}:")


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    return tmp_path_factory.mktemp("fuzz")


@SETTINGS
@given(flips=st.lists(st.tuples(st.integers(0, len(GLB) - 1), st.integers(0, 255)), max_size=6),
       cut=st.one_of(st.none(), st.integers(0, len(GLB))))
def test_mutated_glb_bytes(folder, flips, cut):
    data = bytearray(GLB)
    for at, value in flips:
        data[at] = value
    path = folder / "bytes.glb"
    path.write_bytes(bytes(data[:cut] if cut is not None else data))
    only_format_errors(path)


def paths(value, prefix=()):
    """Every place in a JSON value, as key/index tuples."""
    out = [prefix]
    if isinstance(value, dict):
        for key, item in value.items():
            out += paths(item, prefix + (key,))
    elif isinstance(value, list):
        for i, item in enumerate(value):
            out += paths(item, prefix + (i,))
    return out


KEYS = ["bufferView", "byteOffset", "byteStride", "sparse", "normalized", "min", "target",
        "uri", "mimeType", "children", "mesh", "skin", "camera", "matrix", "rotation", "weights",
        "skeleton", "inverseBindMatrices", "indices", "material", "targets", "mode", "sampler",
        "source", "interpolation", "extensionsRequired", "extensionsUsed", "scene", "name"]


def place(doc, keys):
    for key in keys:
        doc = doc[key]
    return doc


# Every existing place, and every place where one of KEYS could be added to an object.
PLACES = [p for p in paths(DOC) if p] + [
    p + (k,) for p in paths(DOC) if isinstance(place(DOC, p), dict)
    for k in KEYS if k not in place(DOC, p)]
SCALARS = st.one_of(
    st.none(), st.booleans(), st.integers(-3, 20), st.sampled_from(
        [2 ** 31, 2 ** 53, 5120, 5121, 5122, 5123, 5125, 5126, 34962, 34963, 9728, 10497]),
    st.floats(allow_nan=False, allow_infinity=False), st.just(1e308),
    st.sampled_from(["SCALAR", "VEC2", "VEC3", "VEC4", "MAT2", "MAT3", "MAT4", "LINEAR",
                     "STEP", "CUBICSPLINE", "rotation", "weights", "translation", "scale",
                     "POSITION", "image/png", "2.0", "1.0", "../m.bin", "/etc/passwd",
                     "data:application/octet-stream;base64,AAAA", "", "x"]))
VALUES = st.recursive(SCALARS, lambda inner: st.one_of(
    st.lists(inner, max_size=4), st.dictionaries(st.sampled_from(
        ["bufferView", "count", "componentType", "type", "byteOffset", "byteStride", "node",
         "path", "sampler", "input", "output", "index", "nodes", "children", "uri",
         "byteLength", "buffer", "POSITION", "indices", "values"]), inner, max_size=4)),
    max_leaves=6)


@SETTINGS
@given(changes=st.lists(st.tuples(st.sampled_from(PLACES), st.one_of(st.just("delete"), VALUES)),
                        min_size=1, max_size=4))
def test_mutated_json(folder, changes):
    doc = json.loads(json.dumps(DOC))
    for place, value in changes:
        node = doc
        try:
            for key in place[:-1]:
                node = node[key]
            if value == "delete":
                del node[place[-1]]
            else:
                node[place[-1]] = value
        except (KeyError, IndexError, TypeError):
            continue  # an earlier change removed this place
    text = json.dumps(doc).encode()
    text += b" " * (-len(text) % 4)
    body = struct.pack("<II", len(text), 0x4E4F534A) + text + struct.pack("<II", len(BIN),
                                                                          0x004E4942) + BIN
    path = folder / "json.glb"
    path.write_bytes(struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body)
    only_format_errors(path)


@pytest.fixture(scope="module")
def nest(tmp_path_factory):
    """root/outside.bin (same size as the buffer, other bytes), root/model/m.bin,
    root/model/sub/, and root/model/link.bin -> ../outside.bin."""
    root = tmp_path_factory.mktemp("nest")
    text, data = BASE.to_gltf("m.bin")
    (root / "outside.bin").write_bytes(bytes(b ^ 0xFF for b in data))
    model = root / "model"
    (model / "sub").mkdir(parents=True)
    (model / "m.bin").write_bytes(data)
    os.symlink(root / "outside.bin", model / "link.bin")
    os.symlink(root, model / "up")
    return model, json.loads(text), data


URI_PARTS = st.sampled_from(["..", ".", "%2e%2e", "%2E.", "sub", "up", "link.bin", "m.bin",
                             "outside.bin", "model", "", "%2f", "\\", "file:", "%00", "~"])


@SETTINGS
@given(parts=st.lists(URI_PARTS, min_size=1, max_size=5), absolute=st.booleans())
def test_uris_never_read_outside_the_folder(nest, parts, absolute):
    model, doc, data = nest
    uri = ("/" if absolute else "") + "/".join(parts)
    doc = json.loads(json.dumps(doc))
    doc["buffers"][0]["uri"] = uri
    path = model / "m.gltf"
    path.write_text(json.dumps(doc))
    try:
        read = bytes(load_document(path).buffer(0))
    except FormatError:
        return
    assert read == data, f"{uri!r} read a file outside {model}"
