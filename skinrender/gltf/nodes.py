"""glTF nodes to the model's Skeleton, and which nodes the default scene draws.

Every node of the file becomes a node of the skeleton, in file order (joints may lie
outside the scene). A node's rest transform is its ``matrix`` exactly, or T · R · S from
its translation, rotation and scale (glTF's defaults where absent).
"""

from __future__ import annotations

import numpy as np

from ..model import Skeleton
from ..quaternions import matrix_to_quaternion, normalize_quaternions
from ..rig import compose
from .limits import check_magnitude


def xyzw_to_wxyz(q: np.ndarray) -> np.ndarray:
    """(..., 4) quaternions from glTF's (x, y, z, w) to skinrender's (w, x, y, z)."""
    q = np.asarray(q, dtype=np.float64)
    return np.concatenate([q[..., 3:], q[..., :3]], axis=-1)


def column_major(values) -> np.ndarray:
    """A glTF 16-number column-major matrix as a (4, 4) array acting on column vectors."""
    return np.asarray(values, dtype=np.float64).reshape(4, 4).T


def decompose(matrix: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(4, 4) T · R · S -> (3,) translation, (4,) rotation (w, x, y, z), (3,) scale; a
    mirroring matrix gets a negative x scale."""
    linear = matrix[:3, :3]
    scale = np.linalg.norm(linear, axis=0)
    if np.linalg.det(linear) < 0:
        scale[0] = -scale[0]
    safe = np.where(scale == 0, 1.0, scale)
    return matrix[:3, 3].copy(), matrix_to_quaternion(linear / safe), scale


def load_skeleton(doc) -> Skeleton:
    """All of the document's nodes as a Skeleton (names: ``name``, else ``node<i>``)."""
    nodes = doc.json.get("nodes", [])
    n = len(nodes)
    parents = np.full(n, -1, dtype=np.int64)
    translations, rotations, scales = np.zeros((n, 3)), np.zeros((n, 4)), np.ones((n, 3))
    rest_local = np.zeros((n, 4, 4))
    names = []
    for i, node in enumerate(nodes):
        for child in node.get("children", []):
            parents[child] = i
        for key in ("matrix", "translation", "scale"):
            if key in node:
                check_magnitude(doc, np.asarray(node[key], dtype=np.float64), f"/nodes/{i}/{key}",
                                "component")
        names.append(node.get("name") or f"node{i}")
        if "matrix" in node:
            rest_local[i] = column_major(node["matrix"])
            translations[i], rotations[i], scales[i] = decompose(rest_local[i])
            continue
        translations[i] = node.get("translation", (0.0, 0.0, 0.0))
        rotation = xyzw_to_wxyz(node.get("rotation", (0.0, 0.0, 0.0, 1.0)))
        if not np.any(rotation):
            raise doc.error(f"/nodes/{i}/rotation", "is (0, 0, 0, 0), which is no rotation")
        rotations[i] = normalize_quaternions(rotation)
        scales[i] = node.get("scale", (1.0, 1.0, 1.0))
        rest_local[i] = compose(translations[i], rotations[i], scales[i])
    return Skeleton(names=tuple(names), parents=parents, translations=translations,
                    rotations=rotations, scales=scales, rest_local=rest_local)


def scene_nodes(doc) -> list[int]:
    """Indices of the nodes the default scene holds (``scene``, else scene 0; a file with
    no scenes shows every root node), ascending: the order parts are drawn in."""
    root = doc.json
    nodes = root.get("nodes", [])
    scenes = root.get("scenes", [])
    if scenes:
        roots = scenes[root.get("scene", 0)].get("nodes", [])
    else:
        children = {c for node in nodes for c in node.get("children", [])}
        roots = [i for i in range(len(nodes)) if i not in children]
    seen, stack = set(), list(roots)
    while stack:
        i = stack.pop()
        if i not in seen:
            seen.add(i)
            stack.extend(nodes[i].get("children", []))
    return sorted(seen)
