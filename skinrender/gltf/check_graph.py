"""Validation of nodes and scenes: each node's fields, and the node hierarchy as a forest.

The hierarchy must be a set of disjoint trees (glTF 2.0, 3.5.1): no node is its own
ancestor, none has two parents, and a scene lists only root nodes. Also checked here: a
node with a skin has a mesh whose primitives all carry JOINTS_0 and WEIGHTS_0; a node's
morph weights match its mesh's targets; matrix excludes translation/rotation/scale. A
skin's ``skeleton`` that is not a common root of its joints is no error: it is only a
hint, which three.js and Blender ignore (the loader tells it in a notice, skins.py).
"""

from __future__ import annotations


def check_nodes(fields) -> list[int | None]:
    """Checks every node and the hierarchy; returns each node's parent (None for a root)."""
    nodes = fields.objects(fields.root, "", "nodes")
    for n, node, ptr in nodes:
        _check_node(fields, node, ptr)
    parents: list[int | None] = [None] * len(nodes)
    for n, node, ptr in nodes:
        for c, child in enumerate(node.get("children", [])):
            where = f"{ptr}/children/{c}"
            if child == n:
                raise fields.error(where, f"node {n} lists itself as its child")
            if parents[child] is not None:
                raise fields.error(where, f"node {child} already has parent {parents[child]} "
                                   f"(a node has at most one parent)")
            parents[child] = n
    _check_acyclic(fields, parents)
    return parents


def _check_node(fields, node, ptr) -> None:
    fields.indices(node, ptr, "children", "nodes")
    mesh = fields.index(node, ptr, "mesh", "meshes")
    skin = fields.index(node, ptr, "skin", "skins")
    fields.index(node, ptr, "camera", "cameras")
    if fields.numbers(node, ptr, "matrix", length=16) is not None:
        for key in ("translation", "rotation", "scale"):
            if key in node:
                raise fields.error(f"{ptr}/{key}", "must not be given with a matrix")
    fields.numbers(node, ptr, "translation", length=3)
    fields.numbers(node, ptr, "rotation", length=4, minimum=-1, maximum=1)
    fields.numbers(node, ptr, "scale", length=3)
    weights = fields.numbers(node, ptr, "weights")
    if skin is not None:
        if mesh is None:
            raise fields.error(f"{ptr}/skin", "a node with a skin must have a mesh")
        _check_skinned_mesh(fields, mesh, ptr)
    if weights is not None:
        targets = _target_count(fields, mesh)
        if len(weights) != targets:
            raise fields.error(f"{ptr}/weights", f"{len(weights)} weights for {targets} "
                               f"morph targets" + ("" if mesh is None else f" of mesh {mesh}"))


def _check_skinned_mesh(fields, mesh, ptr) -> None:
    for p, prim in enumerate(fields.root["meshes"][mesh]["primitives"]):
        for name in ("JOINTS_0", "WEIGHTS_0"):
            if name not in prim["attributes"]:
                raise fields.error(f"{ptr}/skin", f"the node has a skin, but primitive {p} of "
                                   f"mesh {mesh} has no {name}")


def _target_count(fields, mesh) -> int:
    if mesh is None:
        return 0
    return len(fields.root["meshes"][mesh]["primitives"][0].get("targets", ()))


def _check_acyclic(fields, parents) -> None:
    """With at most one parent each, a node is in a cycle exactly when walking up from it
    never reaches a root; colour nodes as they are settled so that each is walked once."""
    settled = [False] * len(parents)
    for start in range(len(parents)):
        path, on_path, n = [], set(), start
        while n is not None and not settled[n]:
            if n in on_path:
                cycle = path[path.index(n):] + [n]
                chain = " -> ".join(str(k) for k in reversed(cycle))
                raise fields.error(f"/nodes/{n}", f"node {n} is its own ancestor (children: "
                                   f"{chain})")
            path.append(n)
            on_path.add(n)
            n = parents[n]
        for k in path:
            settled[k] = True


def check_scenes(fields, parents) -> None:
    for _, scene, ptr in fields.objects(fields.root, "", "scenes"):
        for i, n in enumerate(fields.indices(scene, ptr, "nodes", "nodes") or []):
            if parents[n] is not None:
                raise fields.error(f"{ptr}/nodes/{i}", f"node {n} is a child of node "
                                   f"{parents[n]}; a scene lists only root nodes")
    fields.index(fields.root, "", "scene", "scenes")
