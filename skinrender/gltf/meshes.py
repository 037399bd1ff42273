"""glTF mesh primitives to the model's MeshParts, one per primitive of each drawn node.

Vertices stay in accessor order, never merged, reordered or dropped. Triangle strips and
fans become triangles (glTF 2.0, 3.7.2.1); points and lines are skipped with a notice.
Skin weights are renormalized per vertex, as three.js does, because real files carry
sums other than 1.
"""

from __future__ import annotations

import re

import numpy as np

from ..model import MeshPart
from ..skinning import normalize_rows
from .limits import check_magnitude
from .plugins import texture_uv

TRIANGLES, STRIP, FAN = 4, 5, 6
MODE_NAMES = {0: "points", 1: "lines", 2: "line loops", 3: "line strips"}
WEIGHT_SUM_TOLERANCE = 1e-3
NEGATIVE_WEIGHT_TOLERANCE = 1e-6


def triangles(mode: int, indices: np.ndarray) -> np.ndarray:
    """(n,) vertex indices of a triangles, strip or fan primitive -> (F, 3) triangles,
    counter-clockwise as the spec orders them."""
    if mode == TRIANGLES:
        return indices[:len(indices) - len(indices) % 3].reshape(-1, 3)
    count = max(len(indices) - 2, 0)
    i = np.arange(count)
    if mode == STRIP:   # p_i = {v_i, v_(i + 1 + i % 2), v_(i + 2 - i % 2)}
        return np.stack([indices[i], indices[i + 1 + i % 2], indices[i + 2 - i % 2]], axis=1)
    return np.stack([indices[i + 1], indices[i + 2], np.repeat(indices[:1], count)], axis=1)


class Parts:
    """The parts of one document; notices collects what the user is told once."""

    def __init__(self, doc, materials, skins):
        self.doc = doc
        self.materials = materials
        self.skins = skins
        self.notices: list[str] = []
        self.renormalized = 0
        self.skipped: dict[str, int] = {}

    def for_nodes(self, nodes: list[int]) -> list[MeshPart]:
        """Every drawable primitive of these nodes, by node index, then primitive index."""
        parts = []
        for n in nodes:
            node = self.doc.json["nodes"][n]
            if "mesh" in node:
                parts += self.for_mesh(n, node)
        if self.renormalized:
            self.notices.append(f"{self.renormalized} vertices had skin weights that do not "
                                "sum to 1; renormalized (as three.js does)")
        for kind, count in self.skipped.items():
            self.notices.append(f"skipped {count} primitive{'s' * (count > 1)} of {kind} "
                                "(skinrender draws triangles)")
        return parts

    def for_mesh(self, n: int, node: dict) -> list[MeshPart]:
        index = node["mesh"]
        mesh = self.doc.json["meshes"][index]
        defaults = node.get("weights", mesh.get("weights"))
        parts = []
        for p, primitive in enumerate(mesh["primitives"]):
            where = f"/meshes/{index}/primitives/{p}"
            mode = primitive.get("mode", TRIANGLES)
            if mode in MODE_NAMES:
                self.skipped[MODE_NAMES[mode]] = self.skipped.get(MODE_NAMES[mode], 0) + 1
                continue
            if "POSITION" not in primitive["attributes"]:
                continue        # the spec: a primitive without positions is not drawn
            parts.append(self.part(n, node, mesh, primitive, where, defaults))
        return parts

    def part(self, n, node, mesh, primitive, where, defaults) -> MeshPart:
        doc, attributes = self.doc, primitive["attributes"]
        vertices = check_magnitude(doc, np.asarray(doc.accessor(attributes["POSITION"]),
                                                   dtype=np.float64),
                                   f"{where}/attributes/POSITION", "vertex")
        count = len(vertices)
        faces = self.faces(primitive, where, count)
        normals = None
        if "NORMAL" in attributes:
            normals = normalize_rows(self.attribute(attributes, "NORMAL", where, count))
        texcoords = []
        for k in range(len(attributes)):
            if f"TEXCOORD_{k}" not in attributes:
                break
            texcoords.append(self.attribute(attributes, f"TEXCOORD_{k}", where, count))
        material = self.materials.material(primitive.get("material"))
        if material.texture is not None:
            info = self.doc.json["materials"][primitive["material"]]["pbrMetallicRoughness"][
                "baseColorTexture"]
            index, uv = texture_uv(info, tuple(texcoords))
            if uv is None:
                raise doc.error(f"{where}/attributes", f"the material's base colour texture "
                                f"reads TEXCOORD_{index}, which this primitive lacks")
            texcoords[index] = uv       # material.texcoord is this set already
        colors = None
        if "COLOR_0" in attributes:
            colors = self.attribute(attributes, "COLOR_0", where, count)
            if colors.shape[1] == 3:
                colors = np.hstack([colors, np.ones((count, 1))])
        skin = node.get("skin")
        joints = weights = None
        if skin is not None and "JOINTS_0" in attributes and "WEIGHTS_0" in attributes:
            joints, weights = self.influences(attributes, where, count, skin)
        else:
            skin = None
        morph_positions, morph_normals, morph_weights = self.targets(primitive, where, count,
                                                                     defaults)
        names = () if morph_weights is None else self.target_names(mesh, where,
                                                                  len(morph_weights))
        return MeshPart(vertices=vertices, faces=faces, material=material,
                        normals=normals, texcoords=tuple(texcoords), colors=colors, skin=skin,
                        joints=joints, weights=weights, node=n,
                        morph_positions=morph_positions, morph_normals=morph_normals,
                        morph_weights=morph_weights, morph_names=names,
                        name=mesh.get("name", ""), source=where,
                        attributes=tuple(sorted(attributes)))

    def target_names(self, mesh: dict, where: str, count: int) -> tuple[str, ...]:
        """The morph targets' names from the mesh's ``extras.targetNames`` (the convention
        of three.js, Blender and most exporters: extras are free-form, so a list that is
        not ``count`` strings is passed over, with a notice), or ()."""
        extras = mesh.get("extras")
        names = extras.get("targetNames") if isinstance(extras, dict) else None
        if names is None:
            return ()
        if (isinstance(names, list) and len(names) == count
                and all(isinstance(name, str) for name in names)):
            return tuple(names)
        mesh_ptr = where.rsplit("/primitives/", 1)[0]
        notice = (f"{mesh_ptr}/extras/targetNames is not {count} names (one per morph "
                  "target): the targets are left unnamed")
        if notice not in self.notices:
            self.notices.append(notice)
        return ()

    def attribute(self, attributes, name, where, count) -> np.ndarray:
        values = np.asarray(self.doc.accessor(attributes[name]), dtype=np.float64)
        if len(values) != count:
            raise self.doc.error(f"{where}/attributes/{name}", f"{len(values)} values for "
                                 f"{count} vertices (POSITION has {count})")
        return values

    def faces(self, primitive, where, count) -> np.ndarray:
        mode = primitive.get("mode", TRIANGLES)
        if "indices" in primitive:
            indices = np.asarray(self.doc.accessor(primitive["indices"]), dtype=np.int64)
            beyond = np.flatnonzero(indices >= count)
            if beyond.size:
                i = int(beyond[0])
                raise self.doc.error(f"{where}/indices", f"index {int(indices[i])} (entry {i}) "
                                     f"is past the {count} vertices")
        else:
            indices = np.arange(count, dtype=np.int64)
        if mode == TRIANGLES and len(indices) % 3:
            raise self.doc.error(f"{where}/indices" if "indices" in primitive else where,
                                 f"{len(indices)} indices do not make whole triangles")
        return triangles(mode, indices)

    def influences(self, attributes, where, count, skin) -> tuple[np.ndarray, np.ndarray]:
        """(V, 4 s) joints and renormalized weights from JOINTS_0..s-1 / WEIGHTS_0..s-1."""
        sets = sorted(int(m[1]) for name in attributes
                      if (m := re.fullmatch(r"JOINTS_(\d+)", name)) and f"WEIGHTS_{m[1]}" in attributes)
        joint_count = len(self.skins[skin].joints)
        joints, weights, tolerance = [], [], 0.0
        for s in sets:
            j = np.asarray(self.doc.accessor(attributes[f"JOINTS_{s}"]), dtype=np.int64)
            w = self.attribute(attributes, f"WEIGHTS_{s}", where, count)
            if len(j) != count:
                raise self.doc.error(f"{where}/attributes/JOINTS_{s}",
                                     f"{len(j)} values for {count} vertices")
            used = w > 0
            beyond = np.argwhere(used & (j >= joint_count))
            if beyond.size:
                v, c = (int(x) for x in beyond[0])
                raise self.doc.error(f"{where}/attributes/JOINTS_{s}", f"vertex {v} uses joint "
                                     f"{int(j[v, c])}, but the skin has {joint_count} joints")
            negative = np.argwhere(w < -NEGATIVE_WEIGHT_TOLERANCE)
            if negative.size:
                v, c = (int(x) for x in negative[0])
                raise self.doc.error(f"{where}/attributes/WEIGHTS_{s}",
                                     f"vertex {v} has a negative weight {w[v, c]:.6g}")
            accessor = self.doc.json["accessors"][attributes[f"WEIGHTS_{s}"]]
            step = {5121: 255, 5123: 65535}.get(accessor["componentType"])
            tolerance += WEIGHT_SUM_TOLERANCE if step is None else 4 * 0.5 / step
            joints.append(np.where(used, j, 0))
            weights.append(np.clip(w, 0.0, None))
        joints, weights = np.hstack(joints), np.hstack(weights)
        sums = weights.sum(axis=1)
        self.renormalized += int((np.abs(sums - 1.0) > max(tolerance, WEIGHT_SUM_TOLERANCE)).sum())
        # As three.js: a vertex with no weight at all follows the joint in its first slot.
        empty = sums <= 0
        weights[empty, 0], sums[empty] = 1.0, 1.0
        return joints, weights / sums[:, None]

    def targets(self, primitive, where, count, defaults):
        """(T, V, 3) position and normal deltas and (T,) default weights, or Nones."""
        targets = primitive.get("targets")
        if not targets:
            return None, None, None
        positions = np.zeros((len(targets), count, 3))
        normals = np.zeros((len(targets), count, 3)) if any("NORMAL" in t for t in targets) else None
        for t, target in enumerate(targets):
            for name, array in (("POSITION", positions), ("NORMAL", normals)):
                if name in target:
                    values = np.asarray(self.doc.accessor(target[name]), dtype=np.float64)
                    if len(values) != count:
                        raise self.doc.error(f"{where}/targets/{t}/{name}", f"{len(values)} "
                                             f"values for {count} vertices")
                    if name == "POSITION":
                        check_magnitude(self.doc, values, f"{where}/targets/{t}/POSITION",
                                        "vertex")
                    array[t] = values
        weights = np.zeros(len(targets)) if defaults is None else np.asarray(defaults, float)
        if len(weights) != len(targets):
            raise self.doc.error(f"{where}/targets", f"{len(targets)} morph targets, but "
                                 f"{len(weights)} default weights")
        return positions, normals, weights
