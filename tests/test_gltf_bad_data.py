"""Bad glTF containers and data, one case per failure class: GLB headers and chunks, JSON
syntax, URIs that would leave the model's folder, buffers of the wrong length, sparse
indices, non-finite floats, images that do not decode. Each is one line naming the file
and the place."""

from __future__ import annotations

import base64
import json
import os
import struct

import numpy as np
import pytest

from skinrender.gltf import GltfBuilder, load_document

from .gltf_tools import expect_error, load_everything, png_bytes, skinned_builder

JSON_TYPE, BIN_TYPE = 0x4E4F534A, 0x004E4942
MINIMAL = b'{"asset":{"version":"2.0"}}'


def glb(*chunks, version=2, length=None) -> bytes:
    """A GLB assembled by hand from (type, body) chunks, bodies padded to 4 bytes."""
    body = b""
    for kind, data in chunks:
        data = data + b" " * (-len(data) % 4)
        body += struct.pack("<II", len(data), kind) + data
    total = 12 + len(body) if length is None else length
    return struct.pack("<4sII", b"glTF", version, total) + body


def fix_length(data: bytes) -> bytes:
    """The GLB header's total length set to the real one (for chunks appended by hand)."""
    return data[:8] + struct.pack("<I", len(data)) + data[12:]


def write(tmp_path, data: bytes, name="bad.glb"):
    path = tmp_path / name
    path.write_bytes(data)
    return path


# -- containers ---------------------------------------------------------------------------------

def test_a_hand_made_glb_loads(tmp_path):
    doc = load_document(write(tmp_path, glb((JSON_TYPE, MINIMAL), (BIN_TYPE, b"\1\2\3\4"))))
    assert doc.json["asset"]["version"] == "2.0" and bytes(doc.bin) == b"\1\2\3\4"


@pytest.mark.parametrize("data, where, phrase", [
    (b"glTF\2\0\0\0", "GLB header", "shorter than the 12-byte header"),
    (glb((JSON_TYPE, MINIMAL), version=1), "GLB header", "version 1; only GLB version 2"),
    (glb((JSON_TYPE, MINIMAL))[:-4], "GLB header", "(truncated?)"),
    (glb((JSON_TYPE, MINIMAL)) + b"\0" * 8, "GLB header", "8 bytes of trailing data"),
    (struct.pack("<4sII", b"glTF", 2, 12), "GLB header", "no chunks"),
    (struct.pack("<4sIIII", b"glTF", 2, 25, 5, JSON_TYPE) + b"{}   ", "chunk 0",
     "length 5 is not a multiple of 4"),
    (fix_length(glb((JSON_TYPE, MINIMAL)) + struct.pack("<II", 64, BIN_TYPE)), "chunk 1",
     "length 64 runs past the end of the file"),
    (fix_length(glb((JSON_TYPE, MINIMAL)) + b"\0\0\0\0"), "chunk 1",
     "truncated chunk header (4 of 8"),
    (glb((BIN_TYPE, b"\0" * 4), (JSON_TYPE, MINIMAL)), "chunk 0",
     "type 0x004E4942 is not JSON; the JSON chunk must come first"),
    (glb((JSON_TYPE, MINIMAL), (JSON_TYPE, MINIMAL)), "chunk 1", "a second JSON chunk"),
    (glb((JSON_TYPE, MINIMAL), (0x12345678, b"xxxx"), (BIN_TYPE, b"\0" * 4)), "chunk 2",
     "the BIN chunk must come right after the JSON chunk"),
    (glb((JSON_TYPE, b'{"asset": "\xff"}')), "chunk 0 (JSON)",
     "line 1, column 12: not UTF-8 text (byte 0xFF)"),
    (glb((JSON_TYPE, b'{"asset":\n {"version" "2.0"}}')), "chunk 0 (JSON)",
     "line 2, column 13: invalid JSON: Expecting ':' delimiter"),
    (glb((JSON_TYPE, b"[]")), "chunk 0 (JSON)", "must be an object at the top level"),
    (glb((JSON_TYPE, b'{"asset": {"version": "2.0"}, "x": NaN}')), "chunk 0 (JSON)",
     "invalid JSON: NaN is not a JSON number"),
    (glb((JSON_TYPE, b"[" * 100000 + b"]" * 100000)), "chunk 0 (JSON)",
     "nested too deeply"),
], ids=["short header", "version", "truncated", "trailing data", "no chunks", "chunk length",
        "chunk past the end", "truncated chunk header", "BIN first", "two JSON chunks",
        "BIN third", "not UTF-8", "JSON syntax", "not an object", "NaN", "nested"])
def test_bad_glb_containers(tmp_path, data, where, phrase):
    expect_error(write(tmp_path, data), where, phrase, read=load_document)


def test_json_syntax_errors_name_line_and_column(tmp_path):
    path = write(tmp_path, b'{\n  "asset": {"version": "2.0"},\n  "nodes": [1,, 2]\n}', "a.gltf")
    message = expect_error(path, None, read=load_document)
    assert message == f"{path}:3: column 15: invalid JSON: Expecting value"


@pytest.mark.parametrize("data, phrase", [
    (png_bytes(np.zeros((1, 1, 4), np.uint8)), "not a glTF file: it starts with neither the "
     "GLB magic 'glTF' nor a JSON object"),
    (b"", "not a glTF file"),
    (b'{"asset": {"version": "2.0"}, "x": "\xc3\x28"}', "1: column 37: not UTF-8 text"),
])
def test_files_that_are_not_gltf_json(tmp_path, data, phrase):
    path = write(tmp_path, data, "x.gltf")
    message = expect_error(path, None, read=load_document)
    assert message.startswith(f"{path}:") and phrase in message


def test_missing_file_and_folder(tmp_path):
    expect_error(tmp_path / "none.glb", None, "file not found", read=load_document)
    expect_error(tmp_path, None, "is a directory", read=load_document)


# -- buffers and their URIs ------------------------------------------------------------------------

def gltf_with_buffer(tmp_path, uri, byte_length=None, name="model/m.gltf"):
    """The skinned model as a .gltf in tmp_path/model whose buffer 0 has ``uri``."""
    b = skinned_builder()
    text, data = b.to_gltf("m.bin")
    doc = json.loads(text)
    doc["buffers"][0]["uri"] = uri
    if byte_length is not None:
        doc["buffers"][0]["byteLength"] = byte_length
    path = tmp_path / name
    path.parent.mkdir(parents=True, exist_ok=True)
    (path.parent / "m.bin").write_bytes(data)
    path.write_text(json.dumps(doc))
    return path, data


@pytest.mark.parametrize("uri, phrase", [
    ("/etc/hostname", "'/etc/hostname' is an absolute path"),
    ("file:///etc/hostname", "only relative paths and data: URIs are allowed, not file:"),
    ("http://example.invalid/m.bin", "not http:"),
    ("C:/Windows/m.bin", "not C:"),
    ("../outside.bin", "'../outside.bin' leaves the file's folder"),
    ("%2E%2E/outside.bin", "leaves the file's folder"),
    ("sub/../../outside.bin", "leaves the file's folder"),
    ("link.bin", "leads out of the file's folder (through a symbolic link)"),
    ("nope.bin", "'nope.bin': file not found"),
    ("m.bin?x=1", "a URI with a query or fragment"),
    ("%FF.bin", "percent-escapes that are not UTF-8"),
    ("a%00.bin", "a NUL character"),
    ("", "empty uri"),
    (".", "is a directory, not a file"),
], ids=["absolute", "file:", "http:", "drive letter", "..", "encoded ..", "inner ..",
        "symlink", "missing", "query", "bad escape", "NUL", "empty", "folder"])
def test_buffer_uris_never_leave_the_folder(tmp_path, uri, phrase):
    (tmp_path / "outside.bin").write_bytes(b"secret")
    path, _ = gltf_with_buffer(tmp_path, uri)
    os.symlink(tmp_path / "outside.bin", path.parent / "link.bin")
    expect_error(path, "/buffers/0/uri", phrase)


def test_a_symlink_inside_the_folder_is_followed(tmp_path):
    path, data = gltf_with_buffer(tmp_path, "inside.bin")
    os.symlink(path.parent / "m.bin", path.parent / "inside.bin")
    assert bytes(load_everything(path).buffer(0)) == data


def b64(data: bytes, media="application/octet-stream") -> str:
    return f"data:{media};base64," + base64.b64encode(data).decode()


def test_buffer_lengths_and_data_uris(tmp_path):
    path, data = gltf_with_buffer(tmp_path, "m.bin", byte_length=10_000)
    expect_error(path, "/buffers/0/uri", f"'m.bin' is {len(data)} bytes, but byteLength says 10000")
    path, data = gltf_with_buffer(tmp_path, b64(data[:-4]))
    expect_error(path, "/buffers/0/uri", f"holds {len(data) - 4} bytes, but byteLength says "
                 f"{len(data)}")
    path, _ = gltf_with_buffer(tmp_path, b64(data, "text/plain"))
    expect_error(path, "/buffers/0/uri", "a data URI of type 'text/plain' is not a buffer")
    path, _ = gltf_with_buffer(tmp_path, b64(data)[:-3] + "!!!")
    expect_error(path, "/buffers/0/uri", "data URI: invalid base64")
    path, _ = gltf_with_buffer(tmp_path, "data:application/octet-stream,abc")
    expect_error(path, "/buffers/0/uri", "data URI is not base64")


def repacked(b: GltfBuilder, change) -> bytes:
    """The builder's GLB with its JSON chunk changed by ``change(doc)`` (BIN kept)."""
    data = b.to_glb()
    length = struct.unpack_from("<I", data, 12)[0]
    doc = json.loads(data[20:20 + length])
    change(doc)
    return glb((JSON_TYPE, json.dumps(doc).encode()), (BIN_TYPE, data[28 + length:]))


def test_buffers_without_uri(tmp_path):
    b = skinned_builder()
    text, _ = b.to_gltf("m.bin")
    doc = json.loads(text)
    del doc["buffers"][0]["uri"]
    path = write(tmp_path, json.dumps(doc).encode(), "m.gltf")
    expect_error(path, "/buffers/0", "has no uri", "(this file has none)")

    def second_buffer(doc):
        doc["buffers"].append({"byteLength": 4})
        doc["bufferViews"][0]["buffer"] = 1
        doc["bufferViews"][0]["byteLength"] = 4
        doc["accessors"][0]["count"] = 1
        doc["accessors"][0]["type"] = "SCALAR"
        del doc["accessors"][0]["min"], doc["accessors"][0]["max"]
        doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 5
    expect_error(write(tmp_path, repacked(b, second_buffer)), "/buffers/1",
                 "only the first buffer of a .glb with a BIN chunk may leave it out")

    def too_long(doc):
        doc["buffers"][0]["byteLength"] += 8
    expect_error(write(tmp_path, repacked(b, too_long)), "/buffers/0/byteLength",
                 "but the GLB BIN chunk holds")


# -- the data -------------------------------------------------------------------------------------

def hand_sparse(tmp_path, indices: list[int], count=4):
    """A .gltf whose accessor 0 is sparse over zeros with the given ushort indices."""
    idx = struct.pack(f"<{len(indices)}H", *indices)
    idx += b"\0" * (-len(idx) % 4)
    vals = struct.pack(f"<{len(indices)}f", *range(len(indices)))
    data = idx + vals
    doc = {"asset": {"version": "2.0"},
           "buffers": [{"byteLength": len(data), "uri": b64(data)}],
           "bufferViews": [{"buffer": 0, "byteLength": len(idx)},
                           {"buffer": 0, "byteOffset": len(idx), "byteLength": len(vals)}],
           "accessors": [{"componentType": 5126, "count": count, "type": "SCALAR", "sparse": {
               "count": len(indices), "indices": {"bufferView": 0, "componentType": 5123},
               "values": {"bufferView": 1}}}]}
    return write(tmp_path, json.dumps(doc).encode(), "s.gltf")


def test_sparse_indices_increase_and_stay_in_range(tmp_path):
    assert load_everything(hand_sparse(tmp_path, [0, 3])).accessor(0).tolist() == [0, 0, 0, 1]
    expect_error(hand_sparse(tmp_path, [2, 1]), "/accessors/0/sparse/indices",
                 "indices must strictly increase, but index 1 is 1 after 2")
    expect_error(hand_sparse(tmp_path, [1, 1]), "/accessors/0/sparse/indices",
                 "index 1 is 1 after 1")
    expect_error(hand_sparse(tmp_path, [1, 4]), "/accessors/0/sparse/indices",
                 "index 1 is 4, out of range for count 4")


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_floats(tmp_path, bad):
    b = skinned_builder()
    index = b.add_accessor(np.array([[0, 1, 2], [3, bad, 5]], np.float32))
    path = write(tmp_path, b.to_glb())
    expect_error(path, f"/accessors/{index}", f"element 1 holds {bad}, not a finite number")
    b = skinned_builder()
    index = b.add_accessor(np.array([0, bad], np.float32), sparse=[1])
    expect_error(write(tmp_path, b.to_glb()), f"/accessors/{index}", "element 1 holds")


def test_images_that_do_not_decode_or_leave_the_folder(tmp_path):
    b = skinned_builder()
    b.json["images"][0] = {"bufferView": b.add_buffer_view(b"\x89PNG\r\n\x1a\nnot really"),
                           "mimeType": "image/png"}
    expect_error(write(tmp_path, b.to_glb()), "/images/0", "does not decode as an image")
    for uri, where, phrase in [("../x.png", "/images/0/uri", "leaves the file's folder"),
                               (b64(b"abc", "application/octet-stream"), "/images/0/uri",
                                "is not an image"),
                               ("missing.png", "/images/0/uri", "file not found")]:
        b = skinned_builder()
        b.json["images"][0] = {"uri": uri}
        expect_error(write(tmp_path, b.to_glb()), where, phrase)


def test_a_buffer_uri_naming_a_fifo_is_refused_without_waiting(tmp_path):
    path, _ = gltf_with_buffer(tmp_path, "pipe.bin")
    os.mkfifo(path.parent / "pipe.bin")          # no writer: a plain open would block
    expect_error(path, "/buffers/0/uri", "'pipe.bin': not a regular file")


def test_a_signalling_nan_is_named_at_its_accessor(tmp_path):
    """The bits of a signalling NaN (a corrupt buffer, or a meshopt filter applied to the
    wrong view) made the float cast itself fail under the commands' numerical checks: a
    numerical failure that named no file."""
    from skinrender.errors import numerical_failures

    def read(path):
        with numerical_failures():
            return load_everything(path)

    b = skinned_builder()
    values = np.array([[0, 1, 2], [3, 4, 5]], np.float32)
    values.view(np.uint32)[1, 1] = 0x7F800001            # NaN, quiet bit clear
    index = b.add_accessor(values)
    path = write(tmp_path, b.to_glb())
    expect_error(path, f"/accessors/{index}", "element 1 holds nan, not a finite number",
                 read=read)
