"""Helpers for the glTF tests: a complete skinned model built in code, loading everything a
document holds, the one-line error check, and the Khronos validator (node)."""

from __future__ import annotations

import io
import json
import shutil
import subprocess

import numpy as np
import pytest

from skinrender.errors import FormatError
from skinrender.gltf import GltfBuilder, load_document

from .conftest import ROOT

VALIDATOR_SCRIPT = ROOT / "scripts" / "gltf-validate.mjs"
VALIDATOR_PACKAGE = ROOT / "node_modules" / "gltf-validator" / "package.json"


def png_header(width: int, height: int) -> bytes:
    """A PNG that says it is ``width`` x ``height`` (RGB) and holds no pixels: what a
    decompression bomb's header looks like, in 60 bytes."""
    import struct
    import zlib

    def chunk(kind: bytes, data: bytes) -> bytes:
        return (struct.pack(">I", len(data)) + kind + data
                + struct.pack(">I", zlib.crc32(kind + data)))

    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2,
                                                               0, 0, 0))
            + chunk(b"IDAT", zlib.compress(b"")) + chunk(b"IEND", b""))


def png_bytes(rgba: np.ndarray) -> bytes:
    from PIL import Image

    out = io.BytesIO()
    Image.fromarray(rgba).save(out, format="PNG")
    return out.getvalue()


def skinned_builder() -> GltfBuilder:
    """A small, valid, complete skinned model: a textured quad (2 triangles) with normals,
    UVs, a morph target, two joints, a skin, an animation of every path, a camera."""
    b = GltfBuilder()
    positions = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], np.float32)
    attributes = {
        "POSITION": b.add_accessor(positions, min_max=True, target=34962),
        "NORMAL": b.add_accessor(np.tile([0.0, 0.0, 1.0], (4, 1)).astype(np.float32),
                                 target=34962),
        "TEXCOORD_0": b.add_accessor(np.array([[0, 1], [1, 1], [1, 0], [0, 0]], np.float32),
                                     target=34962),
        "JOINTS_0": b.add_accessor(np.array([[0, 0, 0, 0], [0, 1, 0, 0], [1, 0, 0, 0],
                                             [0, 1, 0, 0]], np.uint8), target=34962),
        "WEIGHTS_0": b.add_accessor(np.array([[1, 0, 0, 0], [0.5, 0.5, 0, 0], [1, 0, 0, 0],
                                              [0.5, 0.5, 0, 0]], np.float32), target=34962),
    }
    target = {"POSITION": b.add_accessor(np.array([[0, 0, 1]] * 4, np.float32), min_max=True,
                                         target=34962)}
    indices = b.add_accessor(np.array([0, 1, 2, 0, 2, 3], np.uint16), target=34963)
    image = b.add("images", {"bufferView": b.add_buffer_view(png_bytes(
        np.full((2, 2, 4), [200, 100, 50, 255], np.uint8))), "mimeType": "image/png"})
    b.add("samplers", {"magFilter": 9729, "minFilter": 9987, "wrapS": 10497, "wrapT": 10497})
    b.add("textures", {"source": image, "sampler": 0})
    b.add("materials", {"pbrMetallicRoughness": {"baseColorTexture": {"index": 0},
                                                 "metallicFactor": 0.0}})
    b.add("meshes", {"primitives": [{"attributes": attributes, "indices": indices,
                                     "material": 0, "targets": [target]}], "weights": [0.0]})
    inverse_binds = np.stack([np.eye(4), np.eye(4)])
    inverse_binds[1, 1, 3] = -0.5
    skin_ibm = b.add_accessor(inverse_binds.astype(np.float32))
    b.add("nodes", {"name": "root", "children": [1], "camera": 0})
    b.add("nodes", {"name": "hip", "children": [2], "translation": [0.0, 0.0, 0.0]})
    b.add("nodes", {"name": "knee", "translation": [0.0, 0.5, 0.0]})
    b.add("nodes", {"name": "quad", "mesh": 0, "skin": 0})
    b.add("skins", {"joints": [1, 2], "skeleton": 0, "inverseBindMatrices": skin_ibm})
    b.add("cameras", {"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1}})
    times = b.add_accessor(np.array([0.0, 0.5, 1.0], np.float32), min_max=True)
    rotations = b.add_accessor(np.array([[0, 0, 0, 1], [0, 0, 0.3826834, 0.9238795],
                                         [0, 0, 0, 1]], np.float32))
    moves = b.add_accessor(np.array([[0, 0, 0], [0, 0.1, 0], [0, 0, 0]], np.float32))
    weights = b.add_accessor(np.array([0.0, 1.0, 0.0], np.float32))
    b.add("animations", {"samplers": [
        {"input": times, "output": rotations},
        {"input": times, "output": moves, "interpolation": "STEP"},
        {"input": times, "output": weights},
    ], "channels": [
        {"sampler": 0, "target": {"node": 2, "path": "rotation"}},
        {"sampler": 1, "target": {"node": 1, "path": "translation"}},
        {"sampler": 2, "target": {"node": 3, "path": "weights"}},
    ]})
    b.add("scenes", {"nodes": [0, 3]})
    b.json["scene"] = 0
    return b


def load_everything(path):
    """load_document, then every buffer, accessor and image: all the reads a loader does."""
    doc = load_document(path)
    for key, read in (("buffers", doc.buffer), ("accessors", doc.accessor),
                      ("images", doc.image)):
        for i in range(len(doc.json.get(key, []))):
            read(i)
    return doc


def expect_error(path, pointer: str | None, *phrases: str, read=load_everything) -> str:
    """``read(path)`` fails with one line that starts with the file and ``pointer`` (the
    place: a JSON pointer, 'GLB header', 'chunk 1', or None for the file alone or with a
    line number, path:line: ...) and
    contains each phrase. Returns the message."""
    with pytest.raises(FormatError) as info:
        read(path)
    message = str(info.value)
    assert "\n" not in message, message
    where = f"{path}: {pointer}: " if pointer is not None else f"{path}:"
    assert message.startswith(where), f"expected {where!r}..., got {message!r}"
    for phrase in phrases:
        assert phrase in message, f"{phrase!r} not in {message!r}"
    return message


def validator_reports(*paths) -> list[dict]:
    """The Khronos glTF validator's reports (errors, warnings, messages) for ``paths``."""
    node = shutil.which("node")
    if node is None:
        pytest.skip("node is not installed: the Khronos glTF validator cannot run")
    if not VALIDATOR_PACKAGE.exists():
        pytest.skip("node_modules/gltf-validator is missing: run make setup (needs npm)")
    result = subprocess.run([node, str(VALIDATOR_SCRIPT), *map(str, paths)],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    return [json.loads(line) for line in result.stdout.splitlines()]
