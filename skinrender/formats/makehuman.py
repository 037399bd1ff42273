"""MakeHuman's data files, as the CC0 MakeHuman/MPFB2 assets that the ``anny`` wheel ships
hold them: the base mesh (an OBJ of quads in groups), targets (``*.target.gz``: lines
``index dx dy dz``, in decimetres, y up, facing +z), rigs (``rig.*.json``: bones with a
parent and a head placed by a vertex, the mean of listed vertices, or the centre of a
``joint-*`` cube group) and weights (``weights.*.json``: bone -> [[vertex, weight], ...]).

Every reader takes the file's bytes (the caller reads them) and its name for messages,
and fails with one :class:`..errors.FormatError` naming the file and the line or field.
"""

from __future__ import annotations

import gzip
import zlib
from dataclasses import dataclass

import numpy as np

from ..errors import FormatError
from ._json import BadJson, parse_json


def read_target(data: bytes, name: str, vertex_count: int) -> tuple[np.ndarray, np.ndarray]:
    """A gzipped target -> (N,) int64 vertex indices and (N, 3) float64 offsets (file
    units), in file order."""
    try:
        text = gzip.decompress(data).decode("ascii")
    except (OSError, EOFError, zlib.error, UnicodeDecodeError) as e:
        raise FormatError(name, f"not a gzipped text target ({e})") from None
    rows = [line.split() for line in text.splitlines() if line.strip()
            and not line.lstrip().startswith("#")]
    for number, row in enumerate(rows, 1):
        if len(row) != 4:
            raise FormatError(name, f"expected 'index dx dy dz', got {len(row)} values",
                              line=number)
    if not rows:
        return np.zeros(0, dtype=np.int64), np.zeros((0, 3))
    table = np.array(rows)
    try:
        index = table[:, 0].astype(np.int64)
        offsets = table[:, 1:].astype(np.float64)
    except ValueError as e:
        raise FormatError(name, f"not a number: {e}") from None
    bad = np.flatnonzero((index < 0) | (index >= vertex_count) | ~np.isfinite(offsets).all(1))
    if len(bad):
        raise FormatError(name, f"vertex {index[bad[0]]} is not one of the base mesh's "
                          f"{vertex_count} vertices, or its offset is not finite",
                          line=int(bad[0]) + 1)
    return index, offsets


@dataclass(frozen=True)
class BaseMesh:
    """The base mesh: vertices (V, 3) and texture coordinates (T, 2) in file order, and
    each group's faces as (F, 4) vertex and (F, 4) texture-coordinate indices (a
    triangle repeats its last corner)."""

    vertices: np.ndarray
    texcoords: np.ndarray
    groups: dict[str, tuple[np.ndarray, np.ndarray]]


def read_base_obj(data: bytes, name: str) -> BaseMesh:
    """MakeHuman's base.obj: ``v``, ``vt``, ``g`` and ``f v/vt ...`` lines (3 or 4
    corners); a group named again continues."""
    try:
        lines = data.decode("utf-8").splitlines()
    except UnicodeDecodeError as e:
        raise FormatError(name, f"not UTF-8 text ({e.reason})") from None
    vertices, texcoords, groups = [], [], {}
    current = groups.setdefault("noname", ([], []))
    for number, line in enumerate(lines, 1):
        words = line.split()
        if not words or words[0].startswith("#"):
            continue
        try:
            if words[0] == "v":
                vertices.append([float(w) for w in words[1:4]])
            elif words[0] == "vt":
                texcoords.append([float(w) for w in words[1:3]])
            elif words[0] == "g":
                current = groups.setdefault(" ".join(words[1:]), ([], []))
            elif words[0] == "f":
                corners = [w.split("/") for w in words[1:]]
                if len(corners) not in (3, 4) or any(len(c) < 2 or not c[1] for c in corners):
                    raise ValueError("a face has 3 or 4 corners, each 'v/vt'")
                corners += corners[-1:] * (4 - len(corners))
                current[0].append([int(c[0]) - 1 for c in corners])
                current[1].append([int(c[1]) - 1 for c in corners])
        except ValueError as e:
            raise FormatError(name, str(e), line=number) from None
    v = np.array(vertices, dtype=np.float64).reshape(-1, 3)
    t = np.array(texcoords, dtype=np.float64).reshape(-1, 2)
    packed = {}
    for group, (faces, uvs) in groups.items():
        if not faces:
            continue
        f, u = np.array(faces, dtype=np.int64), np.array(uvs, dtype=np.int64)
        if f.min() < 0 or f.max() >= len(v) or u.min() < 0 or u.max() >= len(t):
            raise FormatError(name, f"a face of group {group!r} names a vertex or texture "
                              "coordinate the file does not have")
        packed[group] = (f, u)
    return BaseMesh(vertices=v, texcoords=t, groups=packed)


@dataclass(frozen=True)
class Rig:
    """A MakeHuman rig: bone names in depth-first order from the root (each bone's
    children in the file's order), (B,) parents (-1 for the root), and each head's
    placement: ("VERTEX", [index]), ("MEAN", [indices]) or ("CUBE", group name)."""

    names: tuple[str, ...]
    parents: np.ndarray
    heads: tuple[tuple[str, object], ...]


def read_rig(data: bytes, name: str) -> Rig:
    """``rig.*.json``: {bone: {"parent": name or "", "head": {"strategy": ...}}} (or under
    a "bones" key)."""
    document = _json(data, name)
    bones = document.get("bones", document) if isinstance(document, dict) else None
    if not isinstance(bones, dict) or not bones:
        raise FormatError(name, "expected an object of bones")
    parent_of = {}
    for bone, entry in bones.items():
        parent = entry.get("parent", "") if isinstance(entry, dict) else None
        if not isinstance(parent, str) or (parent and parent not in bones):
            raise FormatError(name, f"parent {parent!r} is not a bone of the rig",
                              field=f"/{bone}/parent")
        parent_of[bone] = parent
    roots = [b for b, p in parent_of.items() if not p]
    if len(roots) != 1:
        raise FormatError(name, f"expected one root bone, found {len(roots)}")
    children: dict[str, list[str]] = {b: [] for b in bones}
    for bone, parent in parent_of.items():
        if parent:
            children[parent].append(bone)
    order, stack = [], [roots[0]]
    while stack:                       # depth first, children in file order
        bone = stack.pop()
        order.append(bone)
        stack.extend(reversed(children[bone]))
    if len(order) != len(bones):
        raise FormatError(name, "the bones' parents form a cycle")
    index = {b: i for i, b in enumerate(order)}
    parents = np.array([index[parent_of[b]] if parent_of[b] else -1 for b in order])
    heads = tuple(_placement(bones[b].get("head"), name, f"/{b}/head") for b in order)
    return Rig(names=tuple(order), parents=parents, heads=heads)


def _placement(head, name: str, field: str) -> tuple[str, object]:
    strategy = head.get("strategy") if isinstance(head, dict) else None
    if strategy == "VERTEX" and isinstance(head.get("vertex_index"), int):
        return "VERTEX", [head["vertex_index"]]
    if strategy == "MEAN" and isinstance(head.get("vertex_indices"), list) \
            and head["vertex_indices"] and all(isinstance(i, int) for i in head["vertex_indices"]):
        return "MEAN", list(head["vertex_indices"])
    if strategy == "CUBE" and isinstance(head.get("cube_name"), str):
        return "CUBE", head["cube_name"]
    raise FormatError(name, f"unknown head placement {strategy!r} (expected VERTEX with "
                      "vertex_index, MEAN with vertex_indices, or CUBE with cube_name)",
                      field=field)


def read_weights(data: bytes, name: str, vertex_count: int) -> dict[str, tuple[np.ndarray,
                                                                                np.ndarray]]:
    """``weights.*.json`` -> {bone: ((N,) int64 vertices, (N,) float64 weights)}."""
    document = _json(data, name)
    weights = document.get("weights") if isinstance(document, dict) else None
    if not isinstance(weights, dict):
        raise FormatError(name, "expected an object with a 'weights' object")
    result = {}
    for bone, pairs in weights.items():
        try:
            table = np.array(pairs, dtype=np.float64).reshape(-1, 2)
        except (TypeError, ValueError):
            raise FormatError(name, "expected [[vertex, weight], ...]",
                              field=f"/weights/{bone}") from None
        index = table[:, 0].astype(np.int64)
        if (index != table[:, 0]).any() or (index < 0).any() or (index >= vertex_count).any() \
                or not np.isfinite(table[:, 1]).all() or (table[:, 1] < 0).any():
            raise FormatError(name, "a vertex index that the base mesh lacks, or a weight "
                              "that is not a finite number >= 0", field=f"/weights/{bone}")
        result[bone] = (index, table[:, 1])
    return result


def _json(data: bytes, name: str):
    try:
        return parse_json(data.decode("utf-8"))
    except UnicodeDecodeError as e:
        raise FormatError(name, f"not UTF-8 text ({e.reason})") from None
    except BadJson as e:
        raise FormatError(name, str(e), line=e.line) from None
