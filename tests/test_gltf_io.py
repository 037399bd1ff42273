"""The glTF low-level layer: accessors of every form decode to the values the spec defines,
buffers and images come from every source, the builder writes valid, deterministic files,
and the real-world corpus decodes (cross-checked against trimesh's loader)."""

from __future__ import annotations

import base64
import json
import struct
import time

import numpy as np
import pytest

from skinrender.gltf import (SUPPORTED_EXTENSIONS, GltfBuilder, load_document,
                             register_extension)
from skinrender.gltf.layout import COMPONENT_DTYPES, TYPE_SHAPES, element_size

from .conftest import CORPUS
from .gltf_tools import (expect_error, load_everything, png_bytes, skinned_builder,
                         validator_reports)

BYTE, UBYTE, SHORT, USHORT, UINT, FLOAT = 5120, 5121, 5122, 5123, 5125, 5126
GLTF_CORPUS = CORPUS / "gltf"
CORPUS_FILES = ["Fox.glb", "CesiumMan.glb", "RiggedFigure.glb",
                "RiggedSimple/RiggedSimple.gltf", "SimpleSkin.gltf"]


def write_gltf(folder, doc: dict, data: bytes, name="hand.gltf"):
    """A .gltf written by hand (no builder): ``doc`` with ``data`` as buffer 0 (data URI)."""
    doc = dict(doc, asset={"version": "2.0"})
    doc["buffers"] = [{"byteLength": len(data), "uri": "data:application/octet-stream;base64,"
                       + base64.b64encode(data).decode()}]
    path = folder / name
    path.write_text(json.dumps(doc))
    return path


def spec_normalized(c: np.ndarray, bits: int, signed: bool) -> np.ndarray:
    """glTF 2.0, 3.11: f = max(c / (2^(n-1) - 1), -1) signed, c / (2^n - 1) unsigned."""
    c = c.astype(np.float64)
    if signed:
        return np.maximum(c / (2.0 ** (bits - 1) - 1), -1.0)
    return c / (2.0 ** bits - 1)


# -- hand-written byte layouts ------------------------------------------------------------

def test_interleaved_layout_written_by_hand(tmp_path):
    """POSITION float VEC3 | COLOR_0 ubyte-normalized VEC4 | TEXCOORD_0 ushort-normalized VEC2,
    20 bytes a vertex, the view 8 bytes into the buffer and the block 4 bytes into the view."""
    rows = [((1.5, -2.0, 3.25), (255, 0, 128, 7), (0, 65535)),
            ((-0.5, 0.0, 1e-3), (1, 2, 3, 4), (32768, 1)),
            ((7.0, 8.0, 9.0), (10, 20, 30, 255), (65535, 0))]
    block = b"".join(struct.pack("<3f4B2H", *p, *c, *t) for p, c, t in rows)
    data = b"\xee" * 8 + b"\xdd" * 4 + block
    doc = {"bufferViews": [{"buffer": 0, "byteOffset": 8, "byteLength": 4 + len(block),
                            "byteStride": 20, "target": 34962}],
           "accessors": [
               {"bufferView": 0, "byteOffset": 4, "componentType": FLOAT, "count": 3,
                "type": "VEC3"},
               {"bufferView": 0, "byteOffset": 16, "componentType": UBYTE, "normalized": True,
                "count": 3, "type": "VEC4"},
               {"bufferView": 0, "byteOffset": 20, "componentType": USHORT, "normalized": True,
                "count": 3, "type": "VEC2"}]}
    doc_ = load_document(write_gltf(tmp_path, doc, data))
    positions = np.array([p for p, _, _ in rows], np.float32).astype(np.float64)
    colors = np.array([c for _, c, _ in rows]) / 255.0
    uvs = np.array([t for _, _, t in rows]) / 65535.0
    assert np.array_equal(doc_.accessor(0), positions)
    assert np.array_equal(doc_.accessor(1), colors)
    assert np.array_equal(doc_.accessor(2), uvs)
    assert doc_.accessor(1).dtype == np.float64

    b = GltfBuilder()
    b.add_interleaved([positions.astype(np.float32),
                       np.array([c for _, c, _ in rows], np.uint8),
                       np.array([t for _, _, t in rows], np.uint16)],
                      normalized=[False, True, True])
    view = b.json["bufferViews"][0]
    assert view["byteStride"] == 20
    assert [a["byteOffset"] for a in b.json["accessors"]] == [0, 12, 16]
    assert b._data[view["byteOffset"]:view["byteOffset"] + view["byteLength"]] == block


def test_normalized_integers_written_by_hand(tmp_path):
    """Every value of BYTE and UNSIGNED_BYTE, and the extremes of SHORT and UNSIGNED_SHORT."""
    bytes_ = np.arange(-128, 128).astype(np.int8)
    ubytes = np.arange(256).astype(np.uint8)
    shorts = np.array([-32768, -32767, -1, 0, 1, 16384, 32767], np.int16)
    ushorts = np.array([0, 1, 32768, 65534, 65535, 7, 9], np.uint16)
    data = bytes_.tobytes() + ubytes.tobytes() + shorts.tobytes() + ushorts.tobytes()
    views, offset = [], 0
    for array in (bytes_, ubytes, shorts, ushorts):
        views.append({"buffer": 0, "byteOffset": offset, "byteLength": array.nbytes})
        offset += array.nbytes
    accessors = [{"bufferView": i, "componentType": t, "normalized": True, "count": n,
                  "type": "SCALAR"}
                 for i, (t, n) in enumerate([(BYTE, 256), (UBYTE, 256), (SHORT, 7), (USHORT, 7)])]
    doc = load_document(write_gltf(tmp_path, {"bufferViews": views, "accessors": accessors}, data))
    assert np.array_equal(doc.accessor(0), spec_normalized(bytes_, 8, True))
    assert np.array_equal(doc.accessor(1), spec_normalized(ubytes, 8, False))
    assert np.array_equal(doc.accessor(2), spec_normalized(shorts, 16, True))
    assert np.array_equal(doc.accessor(3), spec_normalized(ushorts, 16, False))
    # The spec's fixed points: both -128 and -127 are -1; the largest value is 1.
    assert doc.accessor(0)[[0, 1, 128, 255]].tolist() == [-1.0, -1.0, 0.0, 1.0]
    assert doc.accessor(2)[[0, 1, 6]].tolist() == [-1.0, -1.0, 1.0]
    assert doc.accessor(1)[255] == 1.0 and doc.accessor(3)[4] == 1.0


def test_sparse_written_by_hand(tmp_path):
    """Sparse over a base (ushort indices) and over zeros (no bufferView, ubyte indices)."""
    base = struct.pack("<6f", 1, 2, 3, 4, 5, 6)
    idx = struct.pack("<2H", 1, 4)
    vals = struct.pack("<2f", 10, 40)
    idx2 = struct.pack("<2B", 0, 2) + b"\0\0"
    vals2 = struct.pack("<6h", 1, 2, 3, -4, -5, -6)
    data = base + idx + vals + idx2 + vals2
    cut = np.cumsum([0, len(base), len(idx), len(vals), len(idx2), len(vals2)])
    views = [{"buffer": 0, "byteOffset": int(a), "byteLength": int(b - a)}
             for a, b in zip(cut[:-1], cut[1:])]
    accessors = [
        {"bufferView": 0, "componentType": FLOAT, "count": 6, "type": "SCALAR",
         "sparse": {"count": 2, "indices": {"bufferView": 1, "componentType": USHORT},
                    "values": {"bufferView": 2}}},
        {"componentType": SHORT, "count": 4, "type": "VEC3",
         "sparse": {"count": 2, "indices": {"bufferView": 3, "componentType": UBYTE},
                    "values": {"bufferView": 4}}},
    ]
    doc = load_document(write_gltf(tmp_path, {"bufferViews": views, "accessors": accessors}, data))
    assert doc.accessor(0).tolist() == [1, 10, 3, 4, 40, 6]
    assert doc.accessor(1).tolist() == [[1, 2, 3], [0, 0, 0], [-4, -5, -6], [0, 0, 0]]
    assert doc.accessor(1).dtype == np.int64


def matrix_bytes(mats: np.ndarray, fmt: str, column_bytes: int, pad: int) -> bytes:
    """Matrices [k, row, col] packed column by column, each column padded with ``pad``."""
    n = mats.shape[1]
    out = b""
    for m in mats:
        for col in range(n):
            packed = struct.pack(f"<{n}{fmt}", *m[:, col])
            out += packed + bytes([pad]) * (column_bytes - len(packed))
    return out


@pytest.mark.parametrize("type_, ctype, fmt, column_bytes", [
    ("MAT2", BYTE, "b", 4), ("MAT3", BYTE, "b", 4), ("MAT3", SHORT, "h", 8),
    ("MAT2", USHORT, "H", 4), ("MAT4", UBYTE, "B", 4), ("MAT4", FLOAT, "f", 16)])
def test_matrices_with_column_padding_written_by_hand(tmp_path, type_, ctype, fmt, column_bytes):
    n = int(type_[-1])
    rng = np.random.default_rng(n * ctype)
    signed = fmt in "bh"
    mats = rng.integers(-100 if signed else 0, 100, size=(3, n, n))
    data = matrix_bytes(mats, fmt, column_bytes, pad=0x7F)  # padding is junk, never data
    doc = {"bufferViews": [{"buffer": 0, "byteLength": len(data)}],
           "accessors": [{"bufferView": 0, "componentType": ctype, "count": 3, "type": type_}]}
    decoded = load_document(write_gltf(tmp_path, doc, data)).accessor(0)
    assert decoded.shape == (3, n, n)
    assert np.array_equal(decoded, mats)
    # m[k] @ e_j is the file's column j, the columns being stored one after the other.
    first = struct.unpack_from(f"<{n}{fmt}", data, column_bytes)
    assert np.array_equal(decoded[0] @ np.eye(n)[1], first)
    # The builder lays out the same bytes (it pads with zeros).
    b = GltfBuilder()
    b.add_accessor(mats.astype(COMPONENT_DTYPES[ctype]), component_type=ctype)
    assert bytes(b._data) == matrix_bytes(mats, fmt, column_bytes, pad=0)


def test_mat4_translation_applies_to_column_vectors(tmp_path):
    """A column-major translation matrix: its last 4 floats are (tx, ty, tz, 1)."""
    data = struct.pack("<16f", 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 5, 6, 7, 1)
    doc = {"bufferViews": [{"buffer": 0, "byteLength": 64}],
           "accessors": [{"bufferView": 0, "componentType": FLOAT, "count": 1, "type": "MAT4"}]}
    m = load_document(write_gltf(tmp_path, doc, data)).accessor(0)[0]
    assert (m @ [1, 2, 3, 1]).tolist() == [6, 8, 10, 1]


# -- every form through the builder --------------------------------------------------------

RANGES = {BYTE: (-128, 128), UBYTE: (0, 256), SHORT: (-32768, 32768), USHORT: (0, 65536),
          UINT: (0, 2 ** 32)}


@pytest.mark.parametrize("ctype", [BYTE, UBYTE, SHORT, USHORT, UINT, FLOAT])
@pytest.mark.parametrize("type_", list(TYPE_SHAPES))
def test_every_accessor_form_round_trips(tmp_path, type_, ctype):
    """Plain, normalized, strided, sparse over a base and sparse over zeros."""
    rng = np.random.default_rng(ctype + len(type_))
    columns, rows = TYPE_SHAPES[type_]
    shape = (7,) + ((rows, columns) if columns > 1 else (rows,) if rows > 1 else ())
    if ctype == FLOAT:
        stored = rng.normal(size=shape).astype(np.float32)
    else:
        stored = rng.integers(*RANGES[ctype], size=shape, dtype=np.int64).astype(
            COMPONENT_DTYPES[ctype])
    b = GltfBuilder()
    plain = b.add_accessor(stored, component_type=ctype)
    size = element_size(type_, ctype)
    strided = b.add_accessor(stored, component_type=ctype, byte_stride=size + 4 + (-size % 4))
    sparse = b.add_accessor(stored, component_type=ctype, sparse=np.array([1, 4, 6], np.uint16))
    zeros = stored.copy()
    zeros[[0, 2, 3, 5]] = 0
    over_zeros = b.add_accessor(zeros, component_type=ctype, sparse=[1, 4, 6], buffer_view=False)
    normalizable = ctype not in (FLOAT, UINT)
    if normalizable:
        norm = b.add_accessor(stored, component_type=ctype, normalized=True,
                              sparse=np.array([2], np.uint8))
    path = tmp_path / "forms.glb"
    path.write_bytes(b.to_glb())
    doc = load_document(path)
    expected = stored.astype(np.float64 if ctype == FLOAT else np.int64)
    for i in (plain, strided, sparse):
        assert doc.accessor(i).dtype == expected.dtype
        assert np.array_equal(doc.accessor(i), expected), i
    assert np.array_equal(doc.accessor(over_zeros), zeros.astype(expected.dtype))
    assert "bufferView" not in doc.json["accessors"][over_zeros]
    if normalizable:
        bits = 8 * np.dtype(COMPONENT_DTYPES[ctype]).itemsize
        signed = ctype in (BYTE, SHORT)
        assert np.array_equal(doc.accessor(norm), spec_normalized(stored, bits, signed))


def test_builder_quantizes_normalized_floats(tmp_path):
    b = GltfBuilder()
    values = np.array([[0.0, 0.5, 1.0, 1 / 3]])
    u = b.add_accessor(values, component_type=UBYTE, normalized=True)
    s = b.add_accessor(-values, component_type=SHORT, normalized=True)
    path = tmp_path / "q.glb"
    path.write_bytes(b.to_glb())
    doc = load_document(path)
    assert doc.accessor(u).tolist() == [[0.0, 128 / 255, 1.0, 85 / 255]]
    assert doc.accessor(s).tolist() == [[0.0, -16384 / 32767, -1.0, -10922 / 32767]]


def test_accessors_without_buffer_view_are_zeros_and_min_max_are_stored_values(tmp_path):
    b = GltfBuilder()
    i = b.add_accessor(np.zeros((5, 3), np.float32), buffer_view=False)
    j = b.add_accessor(np.array([[3, 200], [5, 100]], np.uint8), normalized=True, min_max=True)
    path = tmp_path / "z.glb"
    path.write_bytes(b.to_glb())
    doc = load_document(path)
    assert doc.accessor(i).tolist() == [[0.0] * 3] * 5
    assert doc.json["accessors"][j]["min"] == [3, 100]
    assert doc.json["accessors"][j]["max"] == [5, 200]


def test_accessors_are_cached_and_read_only(tmp_path):
    path = tmp_path / "m.glb"
    path.write_bytes(skinned_builder().to_glb())
    doc = load_document(path)
    first = doc.accessor(0)
    assert doc.accessor(0) is first
    with pytest.raises(ValueError):
        first[0, 0] = 9.0
    assert doc.buffer(0) is doc.buffer(0)
    with pytest.raises(IndexError):
        doc.accessor(len(doc.json["accessors"]))


# -- buffers and images from every source ----------------------------------------------------

def test_buffers_from_glb_data_uris_and_percent_encoded_files(tmp_path):
    b = skinned_builder()
    (tmp_path / "a.glb").write_bytes(b.to_glb())
    text, data = b.to_gltf("sub%20dir/d%C3%A4ta%231.bin")
    (tmp_path / "sub dir").mkdir()
    (tmp_path / "sub dir" / "däta#1.bin").write_bytes(data)
    (tmp_path / "b.gltf").write_text(text)
    (tmp_path / "c.gltf").write_text(b.to_gltf_embedded())
    gltf_buffer = json.loads(b.to_gltf_embedded())
    gltf_buffer["buffers"][0]["uri"] = gltf_buffer["buffers"][0]["uri"].replace(
        "application/octet-stream", "application/gltf-buffer")
    (tmp_path / "d.gltf").write_text(json.dumps(gltf_buffer))
    docs = [load_everything(tmp_path / name) for name in ("a.glb", "b.gltf", "c.gltf", "d.gltf")]
    for doc in docs:
        assert bytes(doc.buffer(0)) == data
        for i in range(len(doc.json["accessors"])):
            assert np.array_equal(doc.accessor(i), docs[0].accessor(i))


def test_images_from_buffer_view_data_uri_and_file(tmp_path):
    rgba = np.arange(2 * 3 * 4, dtype=np.uint8).reshape(2, 3, 4) * 10
    png = png_bytes(rgba)
    b = GltfBuilder()
    b.add("images", {"bufferView": b.add_buffer_view(png), "mimeType": "image/png"})
    b.add("images", {"uri": "data:image/png;base64," + base64.b64encode(png).decode()})
    b.add("images", {"uri": "tex/a%20b.png"})
    (tmp_path / "tex").mkdir()
    (tmp_path / "tex" / "a b.png").write_bytes(png)
    path = tmp_path / "i.glb"
    path.write_bytes(b.to_glb())
    doc = load_document(path)
    for i in range(3):
        assert doc.image(i).shape == (2, 3, 4) and doc.image(i).dtype == np.uint8
        assert np.array_equal(doc.image(i), rgba)


def test_images_of_other_modes_become_rgba(tmp_path):
    from PIL import Image

    def encoded(image, fmt="PNG"):
        import io
        out = io.BytesIO()
        image.save(out, format=fmt)
        return out.getvalue()

    grey16 = Image.fromarray(np.array([[0, 256, 65535]], np.uint16))
    palette = Image.new("P", (2, 1))
    palette.putpalette([255, 0, 0, 0, 0, 255])
    palette.putpixel((1, 0), 1)
    palette.info["transparency"] = 0
    grey = Image.fromarray(np.array([[10, 200]], np.uint8))
    b = GltfBuilder()
    for data in (encoded(grey16), encoded(palette), encoded(grey),
                 encoded(Image.new("RGB", (4, 2), (250, 0, 0)), "JPEG")):
        b.add("images", {"bufferView": b.add_buffer_view(data), "mimeType": "image/png"})
    path = tmp_path / "modes.glb"
    path.write_bytes(b.to_glb())
    doc = load_document(path)
    assert doc.image(0).tolist() == [[[0, 0, 0, 255], [1, 1, 1, 255], [255, 255, 255, 255]]]
    assert doc.image(1).tolist() == [[[255, 0, 0, 0], [0, 0, 255, 255]]]
    assert doc.image(2).tolist() == [[[10, 10, 10, 255], [200, 200, 200, 255]]]
    jpeg = doc.image(3)
    assert jpeg.shape == (2, 4, 4) and np.all(jpeg[..., 3] == 255) and np.all(jpeg[..., 0] > 200)


# -- extensions --------------------------------------------------------------------------------

def test_required_extension_loads_once_registered_and_optional_ones_are_ignored(tmp_path):
    b = skinned_builder()
    b.json["extensionsUsed"] = ["EXT_skinrender_test", "KHR_materials_unlit"]
    b.json["extensionsRequired"] = ["EXT_skinrender_test"]
    path = tmp_path / "ext.glb"
    path.write_bytes(b.to_glb())
    expect_error(path, "/extensionsRequired/0", "EXT_skinrender_test is required but not supported")
    register_extension("EXT_skinrender_test")
    try:
        doc = load_document(path)
        assert doc.extensions_required == ["EXT_skinrender_test"]
        assert "KHR_materials_unlit" in doc.extensions_used
    finally:
        SUPPORTED_EXTENSIONS.discard("EXT_skinrender_test")


def test_mesh_quantization_widens_attribute_formats(tmp_path):
    b = skinned_builder()
    b.json["accessors"][0]["componentType"] = SHORT
    b.json["bufferViews"][b.json["accessors"][0]["bufferView"]]["byteStride"] = 12
    path = tmp_path / "q.glb"
    path.write_bytes(b.to_glb())
    expect_error(path, "/meshes/0/primitives/0/attributes/POSITION", "must be VEC3 of FLOAT")
    b.json["extensionsUsed"] = ["KHR_mesh_quantization"]
    path.write_bytes(b.to_glb())
    load_document(path)


# -- the builder ---------------------------------------------------------------------------------

def test_builder_output_is_deterministic_and_the_same_in_every_container(tmp_path):
    one, two = skinned_builder(), skinned_builder()
    assert one.to_glb() == two.to_glb()
    assert one.to_gltf("m.bin") == two.to_gltf("m.bin")
    assert one.to_gltf_embedded() == two.to_gltf_embedded()
    glb = one.to_glb()
    length = struct.unpack_from("<I", glb, 12)[0]
    text = glb[20:20 + length].decode().rstrip(" ")
    assert text == json.dumps(json.loads(text), sort_keys=True, separators=(",", ":"))
    assert length % 4 == 0 and len(glb) % 4 == 0


def test_validator_accepts_builder_output(tmp_path):
    b = skinned_builder()
    (tmp_path / "m.glb").write_bytes(b.to_glb())
    text, data = b.to_gltf("m%20data.bin")
    (tmp_path / "m.gltf").write_text(text)
    (tmp_path / "m data.bin").write_bytes(data)
    (tmp_path / "e.gltf").write_text(b.to_gltf_embedded())
    forms = GltfBuilder()
    rng = np.random.default_rng(5)
    for ctype in (BYTE, UBYTE, SHORT, USHORT, FLOAT):
        for type_ in ("SCALAR", "VEC3", "MAT2", "MAT3", "MAT4"):
            n, m = TYPE_SHAPES[type_]
            shape = (6, m, n) if n > 1 else (6, m) if m > 1 else (6,)
            values = rng.integers(0, 100, size=shape).astype(COMPONENT_DTYPES[ctype])
            forms.add_accessor(values, min_max=True)
            if type_ in ("MAT2", "MAT3") and ctype != FLOAT:
                # The validator reads sparse values of padded matrices without the column
                # padding; the spec (values aligned as the base accessor) and cgltf pad.
                continue
            forms.add_accessor(values, min_max=True, sparse=[0, 5])
    forms.add_interleaved([rng.normal(size=(3, 3)).astype(np.float32),
                           rng.integers(0, 255, (3, 4)).astype(np.uint8)], min_max=True)
    (tmp_path / "forms.glb").write_bytes(forms.to_glb())
    reports = validator_reports(*(tmp_path / n for n in ("m.glb", "m.gltf", "e.gltf", "forms.glb")))
    for report in reports:
        assert report["errors"] == 0, report
    assert reports[0]["warnings"] == 0, reports[0]


# -- the real-world corpus -------------------------------------------------------------------------

def corpus_file(name):
    path = GLTF_CORPUS / name
    if not path.exists():
        pytest.skip(f"../shared/corpus/gltf/{name} is not here")
    return path


@pytest.mark.parametrize("name", CORPUS_FILES)
def test_corpus_decodes_every_accessor(name):
    doc = load_everything(corpus_file(name))
    for i, acc in enumerate(doc.json["accessors"]):
        values = doc.accessor(i)
        columns, rows = TYPE_SHAPES[acc["type"]]
        assert values.shape[0] == acc["count"] and values.size == acc["count"] * columns * rows
        if "min" in acc and acc["componentType"] == FLOAT:
            flat = values.reshape(len(values), -1) if columns == 1 else \
                values.transpose(0, 2, 1).reshape(len(values), -1)
            assert np.allclose(flat.min(axis=0), acc["min"], rtol=1e-5, atol=1e-5)
            assert np.allclose(flat.max(axis=0), acc["max"], rtol=1e-5, atol=1e-5)


@pytest.mark.parametrize("name", CORPUS_FILES)
def test_corpus_positions_and_indices_match_trimesh(name):
    trimesh = pytest.importorskip("trimesh")
    path = corpus_file(name)
    doc = load_document(path)
    scene = trimesh.load(path, process=False, force="scene")
    for mesh in doc.json["meshes"]:
        assert len(mesh["primitives"]) == 1, "the corpus has one primitive per mesh"
        prim = mesh["primitives"][0]
        names = [mesh["name"]] if "name" in mesh else list(scene.geometry)
        assert len(names) == 1 and names[0] in scene.geometry, (names, list(scene.geometry))
        geometry = scene.geometry[names[0]]
        positions = doc.accessor(prim["attributes"]["POSITION"])
        assert np.array_equal(positions, geometry.vertices)
        if "indices" in prim:
            faces = doc.accessor(prim["indices"]).reshape(-1, 3)
        else:
            faces = np.arange(len(positions)).reshape(-1, 3)
        assert np.array_equal(faces, geometry.faces)


@pytest.mark.parametrize("name", ["Fox.glb", "CesiumMan.glb"])
def test_corpus_loads_fast(name):
    path = corpus_file(name)
    best = float("inf")
    for _ in range(3):
        start = time.perf_counter()
        doc = load_document(path)
        for i in range(len(doc.json["accessors"])):
            doc.accessor(i)
        best = min(best, time.perf_counter() - start)
    start = time.perf_counter()
    doc.image(0)
    image = time.perf_counter() - start
    assert best < 0.05, f"{name}: parsing, validation and every accessor took {best * 1e3:.1f} ms"
    assert best + image < 0.5, f"{name}: with its texture decoded, {(best + image):.2f} s"
