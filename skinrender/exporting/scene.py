"""The node hierarchy and the skins.

Every node of the model's skeleton becomes the node of the same index (a folder's joint
j is node j), with its name, children and rest transform: translation, rotation (x, y,
z, w as glTF orders them) and scale where they differ from glTF's defaults, or the
``matrix`` of a glTF source node whose rest transform is not T · R · S. Skins list their
joints with the inverse bind matrices. Meshes are placed by :mod:`.meshes`; the scene
holds every root at the end.
"""

from __future__ import annotations

import numpy as np

from ..model import Model, Skeleton
from ..rig import compose

# A rest transform within this (relative) distance of T · R · S is written as TRS: that
# is every TRS node and every decomposable matrix; a shear stays a matrix.
MATRIX_TOLERANCE = 1e-9


def wxyz_to_xyzw(q: np.ndarray) -> np.ndarray:
    """(..., 4) quaternions from skinrender's (w, x, y, z) to glTF's (x, y, z, w)."""
    q = np.asarray(q, dtype=np.float64)
    return np.concatenate([q[..., 1:], q[..., :1]], axis=-1)


def add_nodes(builder, skeleton: Skeleton) -> None:
    """One node per skeleton node, in order, with its children and rest transform."""
    composed = compose(skeleton.translations, skeleton.rotations, skeleton.scales)
    off = np.abs(composed - skeleton.rest_local).max(axis=(1, 2))
    size = 1.0 + np.abs(skeleton.rest_local).max(axis=(1, 2))
    is_matrix = off > MATRIX_TOLERANCE * size
    rotations = wxyz_to_xyzw(skeleton.rotations)
    children = [[] for _ in range(len(skeleton))]
    for child in np.flatnonzero(skeleton.parents >= 0):
        children[skeleton.parents[child]].append(int(child))
    for n, name in enumerate(skeleton.names):
        node = {"name": name}
        if children[n]:
            node["children"] = children[n]
        if is_matrix[n]:
            node["matrix"] = skeleton.rest_local[n].T.reshape(-1).tolist()
        else:
            node.update(_trs(skeleton.translations[n], rotations[n], skeleton.scales[n]))
        builder.add("nodes", node)


def _trs(translation, rotation, scale) -> dict:
    """The TRS properties that differ from glTF's defaults."""
    trs = {}
    if np.any(translation != 0):
        trs["translation"] = translation.tolist()
    if np.any(rotation != (0.0, 0.0, 0.0, 1.0)):
        trs["rotation"] = rotation.tolist()
    if np.any(scale != 1):
        trs["scale"] = scale.tolist()
    return trs


def add_skins(builder, model: Model) -> None:
    """One skin per model skin: its joints and inverse bind matrices (float32, the bottom
    row exactly 0 0 0 1 as the validator wants). Joints under several roots (a folder
    skeleton may have several) get one untransformed common root node, "skeleton", as
    glTF skins need."""
    for skin in model.skins:
        matrices = np.array(skin.inverse_bind, dtype=np.float32)
        matrices[:, 3] = (0.0, 0.0, 0.0, 1.0)
        entry = {"joints": [int(j) for j in skin.joints],
                 "inverseBindMatrices": builder.add_accessor(matrices)}
        if skin.name:
            entry["name"] = skin.name
        builder.add("skins", entry)
    parents = model.skeleton.parents
    roots = [{_root(parents, int(j)) for j in skin.joints} for skin in model.skins]
    separate = sorted(set().union(*(r for r in roots if len(r) > 1)))
    if separate:
        builder.add("nodes", {"name": "skeleton", "children": separate})


def _root(parents: np.ndarray, node: int) -> int:
    while parents[node] >= 0:
        node = int(parents[node])
    return node


def add_scene(builder) -> None:
    """One scene, the default, holding every root node (joints outside the source's scene
    included: a skin's joints must be in the scene of its mesh)."""
    nodes = builder.json.get("nodes", [])
    children = {c for node in nodes for c in node.get("children", ())}
    builder.add("scenes", {"nodes": [n for n in range(len(nodes)) if n not in children]})
    builder.json["scene"] = 0
