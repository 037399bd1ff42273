"""Body-part labels: which part of the model each triangle belongs to, and the label image.

By default every joint (the model's ``joint_names``, in that order) is a part, and a
skinned triangle belongs to the joint with the largest weight summed over its three
vertices (a tie goes to the joint that comes first). A rigid part (a mesh placed by one
node, unskinned) belongs whole to its node's nearest joint, the node itself or an
ancestor; one with no joint above it is a part of its own, named after its node (or its
mesh, or "model" for a mesh in the model's own space), after the joints' parts.

A parts map groups joints: ``{"part name": ["joint", ...], ...}``, the parts in the map's
order. Every joint may be listed at most once; a joint not listed goes to the part of its
nearest listed ancestor; a joint with neither is an error that names it (no triangle
ends up in a part nobody asked for). Rigid parts follow their joint as above.

Labels: 0 where no surface, else 1 + the part (label i is part_names[i - 1]); 8-bit
while there are at most 255 parts, else 16-bit.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass

import numpy as np

from ..errors import FormatError
from .surface import SurfaceSamples

MAX_PARTS = 65535          # labels fit 16 bits


@dataclass(frozen=True)
class PartLabels:
    """names: the parts' names (label i is names[i - 1]); triangle_part: (F,) int64 the
    part of each triangle of the model, in the renderer's draw order."""

    names: tuple[str, ...]
    triangle_part: np.ndarray

    @property
    def dtype(self):
        """The label image's type: uint8 up to 255 parts, else uint16."""
        return np.uint8 if len(self.names) <= 255 else np.uint16

    def image(self, samples: SurfaceSamples) -> np.ndarray:
        """(H, W) labels of a frame: 0 where no surface, else 1 + the part."""
        labels = self.triangle_part.take(samples.triangles) + 1
        return samples.image(labels, dtype=self.dtype)

    def of_triangles(self, ids: np.ndarray) -> np.ndarray:
        """(H, W) labels of a frame's (H, W) triangle ids (0: no surface, else 1 + the
        triangle, as the triangle pass reads them): 0 where no surface, else 1 + the
        part."""
        table = np.concatenate([[0], self.triangle_part + 1]).astype(self.dtype)
        return table.take(ids)


def heaviest_joints(model, part) -> np.ndarray:
    """(F,) for each triangle of a skinned MeshPart, the index (into ``model.joints``) of
    the joint whose weights over its three corners sum highest (ties: the lower index)."""
    faces = np.asarray(part.faces, dtype=np.int64)
    column = np.searchsorted(model.joints, model.skins[part.skin].joints)
    joints = column[np.asarray(part.joints, dtype=np.int64)][faces].reshape(len(faces), -1)
    weights = np.asarray(part.weights, dtype=np.float64)[faces].reshape(len(faces), -1)
    count = max(model.joint_count, 1)
    keys = np.arange(len(faces))[:, None] * count + joints                  # (F, 3K)
    unique, inverse = np.unique(keys.reshape(-1), return_inverse=True)
    sums = np.bincount(inverse, weights=weights.reshape(-1), minlength=len(unique))
    face, joint = np.divmod(unique, count)
    order = np.lexsort((joint, -sums, face))          # by face, heaviest first, then index
    first = np.ones(len(order), dtype=bool)
    first[1:] = face[order][1:] != face[order][:-1]
    winner = np.zeros(len(faces), dtype=np.int64)
    winner[face[order][first]] = joint[order][first]
    return winner


def nearest_joint(model, node: int | None) -> int | None:
    """The index (into ``model.joints``) of ``node`` or its nearest ancestor that is a
    joint, or None."""
    position = {int(n): i for i, n in enumerate(model.joints)}
    parents = model.skeleton.parents
    while node is not None and node >= 0:
        if int(node) in position:
            return position[int(node)]
        node = int(parents[node])
    return None


def joint_labels(model) -> tuple[list[str], np.ndarray, list[np.ndarray]]:
    """The default parts: (names, (J,) each joint's part, per MeshPart its triangles'
    parts). Rigid parts without a joint above them get parts of their own."""
    names = list(model.joint_names)
    per_part = []
    own: dict[str, int] = {}
    for part in model.parts:
        if part.skin is not None and part.joints is not None:
            per_part.append(heaviest_joints(model, part))
            continue
        joint = nearest_joint(model, part.node)
        if joint is None:
            name = model.skeleton.names[part.node] if part.node is not None else \
                (part.name or "model")
            if name not in own:
                own[name] = len(names)
                names.append(name)
            joint = own[name]
        per_part.append(np.full(len(part.faces), joint, dtype=np.int64))
    return names, np.arange(model.joint_count), per_part


def default_parts(model) -> PartLabels:
    """One part per joint (see the module docstring)."""
    names, _, per_part = joint_labels(model)
    return _labels(names, per_part)


def mapped_parts(model, mapping: dict[str, list[str]], source: str = "parts map") -> PartLabels:
    """Parts grouped by a checked map (:func:`read_parts_map`); ``source`` names the map
    in errors: a joint the model lacks, a joint listed twice, joints under no listed one."""
    names, _, per_part = joint_labels(model)
    index = {name: i for i, name in enumerate(model.joint_names)}
    group = np.full(model.joint_count, -1, dtype=np.int64)
    for p, (part, joints) in enumerate(mapping.items()):
        for j, joint in enumerate(joints):
            where = f"{pointer(part)}/{j}"
            if joint not in index:
                raise FormatError(source, f"no joint {joint!r} in {model.name} (its joints: "
                                  f"{', '.join(model.joint_names)})", field=where)
            if group[index[joint]] >= 0:
                raise FormatError(source, f"joint {joint!r} is in two parts "
                                  f"({list(mapping)[group[index[joint]]]!r} and {part!r})",
                                  field=where)
            group[index[joint]] = p
    parents = model.joint_parents
    resolved = group.copy()
    for _ in range(model.joint_count):         # each round reaches one level further down
        todo = resolved < 0
        up = np.where(parents >= 0, parents, 0)
        inherit = todo & (parents >= 0) & (resolved[up] >= 0)
        if not inherit.any():
            break
        resolved[inherit] = resolved[up][inherit]
    orphans = [model.joint_names[i] for i in np.flatnonzero(resolved < 0)]
    if orphans:
        listed = ", ".join(repr(n) for n in orphans[:8]) + (", ..." if len(orphans) > 8 else "")
        raise FormatError(source, f"{len(orphans)} joint(s) neither listed nor under a listed "
                          f"joint: {listed} (list them, or one of their ancestors)")
    extra = names[model.joint_count:]        # rigid parts' own parts, after the map's
    table = np.concatenate([resolved, len(mapping) + np.arange(len(extra))])
    return _labels(list(mapping) + extra, [table[p] for p in per_part])


def _labels(names: list[str], per_part: list[np.ndarray]) -> PartLabels:
    if len(names) > MAX_PARTS:
        raise FormatError("parts", f"{len(names)} parts; labels hold at most {MAX_PARTS}")
    triangle_part = np.concatenate(per_part) if per_part else np.zeros(0, np.int64)
    return PartLabels(tuple(names), triangle_part.astype(np.int64))


def pointer(*keys) -> str:
    """A JSON pointer (RFC 6901) to the member named by ``keys``."""
    return "".join("/" + str(k).replace("~", "~0").replace("/", "~1") for k in keys)


def read_parts_map(path: str | os.PathLike) -> dict[str, list[str]]:
    """A parts map file: a JSON object of part names to lists of joint names. Every
    problem is a one-line FormatError with the file and the JSON pointer."""
    from ..files import read_bytes
    from ..formats._json import BadJson, parse_json

    data = read_bytes(path)
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise FormatError(path, f"not UTF-8 text (byte {e.start})") from None

    def no_repeats(pairs):
        seen = {}
        for key, value in pairs:
            if key in seen:
                raise FormatError(path, f"part {key!r} given twice", field=pointer(key))
            seen[key] = value
        return seen

    try:
        mapping = parse_json(text, object_pairs_hook=no_repeats)
    except BadJson as e:
        raise FormatError(path, str(e), line=e.line) from None
    return check_parts_map(mapping, path)


def check_parts_map(mapping, source: str | os.PathLike = "parts map") -> dict[str, list[str]]:
    """The map's shape: an object of non-empty names to non-empty lists of strings."""
    if not isinstance(mapping, dict) or not mapping:
        raise FormatError(source, "a parts map is a JSON object of part names to lists of "
                          "joint names, with at least one part")
    for name, joints in mapping.items():
        if not name.strip():
            raise FormatError(source, "a part needs a name", field=pointer(name))
        if not isinstance(joints, list) or not joints:
            raise FormatError(source, f"part {name!r} must list its joints (a non-empty "
                              "array of joint names)", field=pointer(name))
        for j, joint in enumerate(joints):
            if not isinstance(joint, str):
                raise FormatError(source, f"a joint name is a string, not {json.dumps(joint)}",
                                  field=pointer(name, j))
    return mapping


def write_labels(path: str | os.PathLike, labels: np.ndarray) -> None:
    """Save (H, W) uint8 or uint16 labels as a grey PNG of that depth (numpy and Pillow
    read it back as the same array)."""
    from ..output.png import save_png

    labels = np.ascontiguousarray(labels)
    if labels.dtype not in (np.uint8, np.uint16):
        raise ValueError(f"labels are uint8 or uint16, not {labels.dtype}")
    save_png(path, labels)
