"""Draco (KHR_draco_mesh_compression) and meshopt (EXT_meshopt_compression, and
KHR_meshopt_compression in the attribute codec's version 1) files, and
KHR_mesh_quantization ones, as glTF-Transform (and meshoptimizer's encoder) make them of
the shared corpus (tests/compressed.py, at test time): each plays as its uncompressed
original does, its
vertices where the original's are to the quantization's precision; the files use the
codecs and filters the tests claim; malformed streams are one line.

Vertices are matched to the original's nearest (both ways), not by index: Draco orders
vertices as its encoder likes (and splits them at attribute seams), glTF-Transform's
meshopt reorders them for locality. Exactness, vertex by vertex in the decoder's order,
is tests/test_threejs_reference.py's: three.js decodes the same compressed files.

Tolerances, in units of the model's size (its bind pose's largest extent):
- bind pose, 2^-13: positions sit on a 14-bit grid over each mesh's bounds (both tools'
  default), so each coordinate moves by at most half a step, 2^-15 of the bounds, and a
  vertex by sqrt(3) 2^-15 = 5.3e-5; the bounds are a little larger than the bind pose's
  extent in some files (5.9e-5 measured), and 2^-13 leaves twice that;
- posed, plus the skin weights' steps: 8-bit weights (meshopt, quantize) are each off by
  at most 1/510, 4 of them by 4/510 of how far apart their joints carry the vertex (at
  most the size in these clips: 7.8e-3; 1.0e-3 measured, CesiumMan); Draco keeps weights
  at 12 bits (4/8190, 4.9e-4), and its positions as above.
"""

from __future__ import annotations

import json
import struct
import subprocess

import numpy as np
import pytest

from skinrender.errors import FormatError
from skinrender.gltf import GltfBuilder, load_document
from skinrender.gltf.meshopt_codec import decode_indices, decode_triangles
from skinrender.loading import load_model
from skinrender.posing import Poser

from .compressed import VARIANTS, corpus_files
from .conftest import ROOT
from .gltf_tools import load_everything
from .test_gltf_scene import posed_parts

BIND = 2.0 ** -13
WEIGHT_STEPS = {"draco": 4 / 8190, "meshopt": 4 / 510, "meshopt-medium": 4 / 510,
                "quantize": 4 / 510, "meshopt-khr": 4 / 510}
MESHOPT_NAMES = ("EXT_meshopt_compression", "KHR_meshopt_compression")
SOURCES = corpus_files()
pytestmark = pytest.mark.skipif(not SOURCES, reason="../shared/corpus is not here")


def nearest(points: np.ndarray, others: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(n,) each point's distance to the nearest of ``others``, and that one's index.

    |p - q|^2 = |p|^2 + |q|^2 - 2 p.q through one matrix product, about the points'
    centre: in float64 that loses about 1e-16 of the squared size, a distance error of
    1e-8 of the size, far below the tolerances."""
    centre = 0.5 * (others.min(axis=0) + others.max(axis=0))
    p, q = points - centre, others - centre
    squared = (p * p).sum(axis=1)[:, None] + (q * q).sum(axis=1)[None, :] - 2 * p @ q.T
    which = squared.argmin(axis=1)
    return np.linalg.norm(points - others[which], axis=1), which


def clip_free(model):
    from skinrender.animation import LocalPose

    return LocalPose.rest(model.skeleton)


def matched(original, model) -> tuple[float, list[np.ndarray]]:
    """In the bind pose: the largest distance from a drawn vertex of either model to the
    other's nearest (parts in the same order), and per part each of ``model``'s vertices'
    nearest original vertex, the match the posed comparisons keep."""
    worst, matches = 0.0, []
    for a, b, part in zip(posed_parts(original), posed_parts(model), original.parts):
        distance, match = nearest(b, a)
        worst = max(worst, distance.max(initial=0),
                    nearest(a[part.drawn], b)[0].max(initial=0))
        matches.append(match)
    return worst, matches


def gap(original: list, ours: list, matches: list) -> float:
    """The largest distance from one of our posed vertices to its match's."""
    return max(np.abs(b - a[m]).max(initial=0) for a, b, m in zip(original, ours, matches))


def compare_times(clip) -> list[float]:
    return [0.0, 0.3 * clip.duration, 0.77 * clip.duration, clip.duration]


@pytest.fixture(scope="module", params=[pytest.param((s, v), id=f"{s.name}-{v}")
                                        for s in SOURCES for v in VARIANTS])
def pair(request, compressed):
    source, variant = request.param
    return variant, load_model(source), load_model(compressed.get(source, variant))


def file_parts(model) -> list:
    """The parts the file draws (an animation-only file has none: its skeleton is drawn as
    bones built from its nodes, which glTF-Transform may prune)."""
    return [part for part in model.parts if part.source != "bones"]


def test_compressed_files_draw_the_same_parts_and_clips(pair):
    variant, original, model = pair
    assert [len(p.faces) for p in file_parts(model)] == \
        [len(p.faces) for p in file_parts(original)]
    assert [(c.name, c.duration) for c in model.clips] == \
        [(c.name, c.duration) for c in original.clips]
    if file_parts(original):      # glTF-Transform prunes a skin that no mesh uses
        assert model.joint_names == original.joint_names


@pytest.mark.slow       # 28 files (7 of the corpus, 4 variants), every clip: about 10 s
def test_compressed_files_pose_as_their_originals(pair):
    variant, original, model = pair
    if not file_parts(original):      # an animation-only file: its nodes move the same
        poser, ours = Poser(original), Poser(model)
        names = model.skeleton.names
        same = [names.index(n) for n in original.skeleton.names]
        rest = poser.world(clip_free(original))[0, :, :3, 3]
        size = float(np.ptp(rest, axis=0).max())
        for clip, other in zip(original.clips, model.clips):
            times = np.array(compare_times(clip))
            a = poser.world(clip.sample(original.skeleton, times))[:, :, :3, 3]
            b = ours.world(other.sample(model.skeleton, times))[:, :, :3, 3][:, same]
            # translations keep 12 mantissa bits (2.4e-4 of each), rotations 16 bits
            assert np.abs(a - b).max() <= 1e-3 * size, clip.name
        return
    size = float(np.ptp(np.concatenate(posed_parts(original)), axis=0).max())
    bind, matches = matched(original, model)
    assert bind <= BIND * size
    tolerance = (BIND + WEIGHT_STEPS[variant]) * size
    for clip, other in zip(original.clips, model.clips):
        for t in compare_times(clip):
            error = gap(posed_parts(original, clip, t), posed_parts(model, other, t), matches)
            assert error <= tolerance, f"{clip.name} at {t:g} s: {error / size:.3g} of the size"


def extension_objects(path) -> list[tuple[str, dict]]:
    """(where, object) of every Draco primitive and meshopt bufferView of a file."""
    doc = load_document(path)
    found = [(f"/bufferViews/{i}/{name}", v["extensions"][name])
             for i, v in enumerate(doc.json.get("bufferViews", []))
             for name in MESHOPT_NAMES if name in v.get("extensions", {})]
    for m, mesh in enumerate(doc.json.get("meshes", [])):
        for p, prim in enumerate(mesh["primitives"]):
            if "KHR_draco_mesh_compression" in prim.get("extensions", {}):
                found.append((f"/meshes/{m}/primitives/{p}",
                              prim["extensions"]["KHR_draco_mesh_compression"]))
    return found


def test_the_files_use_every_codec_and_filter(compressed):
    """What the tests above claim to cover is in the files: Draco streams with skin
    weights and joints, meshopt's ATTRIBUTES and TRIANGLES modes, its three filters, and
    fallback buffers without data; no meshopt filter at --level medium; and the KHR
    files' attribute streams all in version 1, with byte and 16-bit deltas (the 32-bit XOR
    ones are in the streams of the test after)."""
    modes, filters, fallbacks, draco, khr = set(), set(), 0, set(), set()
    for source in SOURCES:
        for variant in ("meshopt", "meshopt-medium", "draco", "meshopt-khr"):
            path = compressed.get(source, variant)
            doc = load_document(path)
            for where, obj in extension_objects(path):
                if where.startswith("/meshes"):
                    draco |= set(obj["attributes"])
                    continue
                modes.add(obj["mode"])
                filters.add((variant, obj.get("filter", "NONE")))
                assert where.endswith("KHR_meshopt_compression") == (variant == "meshopt-khr")
                if variant == "meshopt-khr" and obj["mode"] == "ATTRIBUTES":
                    stream = doc.buffer(obj["buffer"])[obj.get("byteOffset", 0):][
                        :obj["byteLength"]]
                    assert stream[0] == 0xA1, where
                    khr |= {b & 15 for b in bytes(stream[-(obj["byteStride"] // 4):])}
            fallbacks += sum(1 for b in doc.json.get("buffers", []) if "uri" not in b and any(
                b.get("extensions", {}).get(n, {}).get("fallback") for n in MESHOPT_NAMES))
    assert {"POSITION", "NORMAL", "TEXCOORD_0", "JOINTS_0", "WEIGHTS_0"} <= draco
    assert {"ATTRIBUTES", "TRIANGLES"} <= modes
    for variant in ("meshopt", "meshopt-khr"):
        assert {(variant, f) for f in ("OCTAHEDRAL", "QUATERNION", "EXPONENTIAL")} <= filters
    assert {f for v, f in filters if v == "meshopt-medium"} == {"NONE"}
    assert fallbacks >= 2 * len(SOURCES)
    assert {0, 1} <= khr                    # byte and 16-bit deltas


# --- meshopt's INDICES mode: a triangle strip ---------------------------------------------

def strip_file(folder):
    """A strip of 40 vertices as a TRIANGLE_STRIP primitive with indices (glTF-Transform
    compresses non-list indices in INDICES mode)."""
    b = GltfBuilder()
    k = np.arange(40)
    positions = np.column_stack([k // 2, k % 2, np.sin(k)]).astype(np.float32)
    order = np.concatenate([k[::2][::-1], k[1::2]])       # deltas in two directions
    strip = np.empty(40, np.uint16)
    strip[0::2], strip[1::2] = order[:20][::-1], order[20:]
    b.add("meshes", {"primitives": [{"attributes": {"POSITION": b.add_accessor(
        positions, min_max=True, target=34962)}, "indices": b.add_accessor(
        strip, target=34963), "mode": 5}]})
    b.add("nodes", {"mesh": 0})
    b.add("scenes", {"nodes": [0]})
    path = folder / "strip.glb"
    path.write_bytes(b.to_glb())
    return path


def test_a_meshopt_strip_decodes_in_indices_mode(tmp_path):
    from .compressed import transform

    source = strip_file(tmp_path)
    out = tmp_path / "out" / "strip.glb"
    transform([(source, out, "meshopt-medium")])
    modes = {obj["mode"] for _, obj in extension_objects(out)}
    assert "INDICES" in modes
    original, model = load_model(source), load_model(out)
    assert len(model.parts[0].faces) == len(original.parts[0].faces) == 38
    # In the scene (quantized positions come with a node transform), triangle by triangle.
    a = posed_parts(original)[0][original.parts[0].faces]
    b = posed_parts(model)[0][model.parts[0].faces]
    assert np.abs(a - b).max() <= BIND * 19


# --- malformed streams ----------------------------------------------------------------------

def stream_places(path) -> list[tuple[str, int, int]]:
    """(where, start, end) in the GLB's bytes of every compressed stream of a file."""
    data = path.read_bytes()
    length = struct.unpack_from("<I", data, 12)[0]
    root = json.loads(data[20:20 + length])
    bin_start = 20 + length + 8
    places = []
    for where, obj in extension_objects(path):
        if where.startswith("/meshes"):
            view = root["bufferViews"][obj["bufferView"]]
            start, size = view.get("byteOffset", 0), view["byteLength"]
        else:
            start, size = obj.get("byteOffset", 0), obj["byteLength"]
        places.append((where, bin_start + start, bin_start + start + size))
    return places


@pytest.mark.parametrize("variant", ["draco", "meshopt"])
def test_corrupted_streams_are_one_line(compressed, tmp_path, variant):
    """Truncated (shortened in place: zeros after) and bit-flipped streams either decode
    to something (then the load goes on, checked as any data is) or fail in one line at
    the extension's pointer; never another exception, never a crash."""
    source = next(s for s in SOURCES if s.name == "CesiumMan.glb") \
        if any(s.name == "CesiumMan.glb" for s in SOURCES) else SOURCES[0]
    path = compressed.get(source, variant)
    data = path.read_bytes()
    rng = np.random.default_rng(16)
    failures = 0
    places = stream_places(path)
    for trial in range(36):
        where, start, end = places[trial % len(places)]
        broken = bytearray(data)
        if trial % 3 == 0:
            cut = int(rng.integers(start, end))
            broken[cut:end] = bytes(end - cut)
        else:
            for _ in range(int(rng.integers(1, 6))):
                broken[int(rng.integers(start, end))] ^= 1 << int(rng.integers(0, 8))
        target = tmp_path / f"broken{trial}.glb"
        target.write_bytes(bytes(broken))
        try:
            load_everything(target)
            load_model(target)
        except FormatError as e:
            message = str(e)
            assert "\n" not in message and message.startswith(f"{target}: ")
            failures += 1
    assert failures >= 12       # most broken streams do not decode


@pytest.fixture(scope="module")
def meshopt_streams(tmp_path_factory):
    """Streams meshoptimizer's encoder makes (scripts/meshopt-v1.mjs streams) and what its
    decoder makes of them: [(entry, stream, decoded)]."""
    from .compressed import MESHOPT_PACKAGE, MESHOPT_SCRIPT, require_gltf_transform

    node = require_gltf_transform()
    if not MESHOPT_PACKAGE.exists():
        pytest.skip("node_modules/meshoptimizer is missing: run make setup (needs npm)")
    folder = tmp_path_factory.mktemp("meshopt-streams")
    result = subprocess.run([node, str(MESHOPT_SCRIPT), "streams", str(folder)], cwd=ROOT,
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    entries = json.loads((folder / "streams.json").read_text())
    return [(e, (folder / f"{e['name']}.stream").read_bytes(),
             (folder / f"{e['name']}.decoded").read_bytes()) for e in entries]


def test_version_1_streams_decode_as_meshoptimizer_decodes_them(meshopt_streams):
    """Every lane control and channel mode of the attribute codec's version 1, at the
    encoder's four levels and six strides, 1 to 1000 elements (several blocks): the same
    bytes as meshoptimizer's decoder. COLOR-filtered ones (8 and 16 bits a component, 2
    to 16 bits of precision): within one unit, as Appendix B specifies filters (1 ULP);
    the decoder rounds a few 16-bit halves the other way."""
    from skinrender.gltf.meshopt_codec import decode_buffer

    controls, channels, colours = set(), set(), 0
    for entry, stream, decoded in meshopt_streams:
        ours = decode_buffer(stream, entry["count"], entry["stride"], "ATTRIBUTES",
                             entry["filter"])
        if entry["filter"] == "NONE":
            assert ours == decoded, entry["name"]
            lanes = stream[1:1 + entry["stride"] // 4]
            controls |= {(b >> s) & 3 for b in lanes for s in (0, 2, 4, 6)}
            channels |= {b & 15 for b in stream[-(entry["stride"] // 4):]}
        else:
            kind = "<u2" if entry["stride"] == 8 else np.uint8
            difference = np.abs(np.frombuffer(ours, kind).astype(int)
                                - np.frombuffer(decoded, kind))
            assert difference.max() <= 1, entry["name"]
            assert np.mean(difference == 0) > 0.99, entry["name"]
            colours += 1
    assert controls == {0, 1, 2, 3} and channels == {0, 1, 2}
    assert colours >= 7


def test_a_version_1_stream_with_an_unknown_channel_mode_is_refused(meshopt_streams):
    from skinrender.gltf.meshopt_codec import CodecError, decode_attributes

    entry, stream, _ = next(e for e in meshopt_streams if e[0]["name"] == "v1-s8-n300-l2")
    for mode in (3, 0x10 | 1):             # no such mode; a rotation on 16-bit deltas
        broken = stream[:-2] + bytes([mode]) + stream[-1:]
        with pytest.raises(CodecError, match=f"channel 0 has mode 0x{mode:02x}"):
            decode_attributes(broken, entry["count"], entry["stride"])


def test_meshopt_streams_refuse_malformed_bytes():
    """The codec's own checks: wrong headers, short streams, trailing bytes."""
    from skinrender.gltf.meshopt_codec import CodecError, decode_attributes

    with pytest.raises(CodecError, match="header byte 0x00 is not 0xa0 or 0xa1"):
        decode_attributes(bytes(40), 1, 4)
    with pytest.raises(CodecError, match="cannot hold"):
        decode_attributes(b"\xa0" + bytes(8), 1, 4)
    with pytest.raises(CodecError, match="not where the tail starts"):
        decode_attributes(b"\xa0" + bytes(5) + bytes(32), 1, 4)
    with pytest.raises(CodecError, match="header byte 0xe9"):
        decode_triangles(b"\xe9" + bytes(20), 3)
    with pytest.raises(CodecError, match="numbers"):
        decode_indices(b"\xd1\x80\x80\x01\x02" + bytes(4), 3)
    assert decode_indices(b"\xd1\x04\x04" + bytes(4), 2).tolist() == [1, 2]


# --- the extensions' JSON, checked by the validation pass ---------------------------------

def with_json(path, edit, out):
    """The GLB at ``path`` with its JSON chunk edited by ``edit(root)``, written to ``out``."""
    data = path.read_bytes()
    length = struct.unpack_from("<I", data, 12)[0]
    root = json.loads(data[20:20 + length])
    edit(root)
    text = json.dumps(root).encode()
    text += b" " * (-len(text) % 4)
    rest = data[20 + length:]
    out.write_bytes(struct.pack("<4sII", b"glTF", 2, 12 + 8 + len(text) + len(rest))
                    + struct.pack("<II", len(text), 0x4E4F534A) + text + rest)
    return out


def meshopt_view(root, mode="ATTRIBUTES", name="EXT_meshopt_compression"):
    return next(v for v in root["bufferViews"]
                if v.get("extensions", {}).get(name, {}).get("mode") == mode)


def khr_view(root):
    return meshopt_view(root, name="KHR_meshopt_compression")


def draco_primitive(root):
    return root["meshes"][0]["primitives"][0]


BAD_JSON = [
    ("meshopt", "a mode that is not one", lambda r: meshopt_view(r)["extensions"][
        "EXT_meshopt_compression"].update(mode="LINES"), "/extensions/EXT_meshopt_compression/mode",
     "'LINES' is not one of 'ATTRIBUTES', 'TRIANGLES', 'INDICES'"),
    ("meshopt", "a filter on indices", lambda r: meshopt_view(r, "TRIANGLES")["extensions"][
        "EXT_meshopt_compression"].update(filter="OCTAHEDRAL"), "/extensions/EXT_meshopt_compression",
     "filter OCTAHEDRAL is only for ATTRIBUTES, not TRIANGLES"),
    ("meshopt", "a view of another length", lambda r: meshopt_view(r).update(
        byteLength=meshopt_view(r)["byteLength"] + 4), "/extensions/EXT_meshopt_compression",
     "but the bufferView's byteLength is"),
    ("meshopt", "data from the fallback", lambda r: meshopt_view(r)["extensions"][
        "EXT_meshopt_compression"].update(buffer=1), "/extensions/EXT_meshopt_compression/buffer",
     "buffer 1 is a fallback buffer"),
    ("meshopt-khr", "both meshopt extensions on a view", lambda r: khr_view(r)[
        "extensions"].update(EXT_meshopt_compression=khr_view(r)["extensions"][
            "KHR_meshopt_compression"]), "/extensions/EXT_meshopt_compression",
     "the bufferView also carries KHR_meshopt_compression: one of the two only"),
    ("meshopt-khr", "COLOR on 12-byte elements", lambda r: khr_view(r)["extensions"][
        "KHR_meshopt_compression"].update(filter="COLOR", byteStride=12,
                                          count=khr_view(r)["byteLength"] // 12),
     "/extensions/KHR_meshopt_compression", "byteStride 12 of the COLOR filter must be 4 or 8"),
    ("draco", "an attribute the primitive lacks", lambda r: draco_primitive(r)["extensions"][
        "KHR_draco_mesh_compression"]["attributes"].update(COLOR_0=9),
     "/meshes/0/primitives/0/extensions/KHR_draco_mesh_compression/attributes/COLOR_0",
     "COLOR_0 is not an attribute of the primitive"),
    ("draco", "an id twice", lambda r: draco_primitive(r)["extensions"][
        "KHR_draco_mesh_compression"]["attributes"].update(TEXCOORD_0=0),
     "/meshes/0/primitives/0/extensions/KHR_draco_mesh_compression/attributes/TEXCOORD_0",
     "Draco attribute id 0 is also"),
    ("draco", "an id the stream lacks", lambda r: draco_primitive(r)["extensions"][
        "KHR_draco_mesh_compression"]["attributes"].update(TEXCOORD_0=7),
     "/meshes/0/primitives/0/extensions/KHR_draco_mesh_compression/attributes/TEXCOORD_0",
     "the Draco stream has no attribute with id 7"),
    ("draco", "a count the stream does not have", lambda r: r["accessors"][
        draco_primitive(r)["indices"]].update(count=6),
     "/meshes/0/primitives/0/extensions/KHR_draco_mesh_compression",
     "indices), but accessor"),
]


@pytest.mark.parametrize("variant, what, edit, pointer, phrase", BAD_JSON,
                         ids=[b[1] for b in BAD_JSON])
def test_the_extensions_json_is_checked_at_its_pointer(compressed, tmp_path, variant, what,
                                                         edit, pointer, phrase):
    source = next((s for s in SOURCES if s.name == "CesiumMan.glb"), SOURCES[0])
    path = with_json(compressed.get(source, variant), edit, tmp_path / "bad.glb")
    with pytest.raises(FormatError) as info:
        load_everything(path)
    message = str(info.value)
    assert "\n" not in message and message.startswith(f"{path}: ")
    assert pointer in message.split(": ")[1] and phrase in message, message
