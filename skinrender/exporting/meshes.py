"""The model's parts as mesh primitives, every vertex kept in the part's order.

Parts are grouped back into meshes by the node that instanced them: a rigid part stays on
its node (its world transform places it); a skinned part goes with its skin on an
untransformed root node (glTF ignores a skinned mesh's own node transform, and the
validator warns about one that is not a root): its own node moved there where nothing
else depends on it, else a new node. Each primitive carries positions, the normals that
skinrender shades with (a folder's smooth rest normals, a glTF part's NORMAL, none for a
flat-shaded part), UV sets, COLOR_0, the influences, morph targets (a target that moves
at most half of the vertices as sparse accessors of just those; the targets' names in
the mesh's ``extras.targetNames``, as three.js and Blender read them), and the material
as skinrender draws it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..gltf.layout import ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER
from ..model import MeshPart, Model
from .materials import MaterialWriter

# glTF reserves the largest index of its type for primitive restart (the validator says
# so), so 16-bit indices reach vertex 65534.
MAX_SHORT_INDEX = 65534
# A stand-in for the zero normal of a vertex no face uses (or only degenerate faces): it
# is never drawn, and NORMAL must be unit length.
NO_NORMAL = (0.0, 0.0, 1.0)


@dataclass
class ExportedMeshes:
    """morph_nodes: source node -> the exported nodes holding its mesh's morph targets
    (where a clip's morph weights channels must point)."""

    morph_nodes: dict[int, list[int]] = field(default_factory=dict)


def add_meshes(builder, model: Model) -> ExportedMeshes:
    """Every part with triangles as a primitive; meshes on nodes as the module says."""
    from ..looks import View, draw_parts

    drawn = draw_parts(model, View((1, 1)))
    materials = MaterialWriter(builder)
    groups: dict[tuple, list] = {}
    for part, draw in zip(model.parts, drawn):
        if len(part.faces):          # a part with no triangles draws nothing
            groups.setdefault((part.node, part.skin), []).append((part, draw))
    exported = ExportedMeshes()
    movable = movable_nodes(model, groups)
    for (node, skin), members in groups.items():
        first = members[0][0]
        joint_count = 0 if skin is None else len(model.skins[skin].joints)
        mesh = {"primitives": [primitive(builder, materials, part, draw, joint_count)
                               for part, draw in members]}
        if first.name:
            mesh["name"] = first.name
        if first.morph_weights is not None:
            mesh["weights"] = first.morph_weights.tolist()
        if first.morph_names and len(first.morph_names) == first.morph_target_count:
            mesh["extras"] = {"targetNames": list(first.morph_names)}
        index = builder.add("meshes", mesh)
        if skin is None and node is not None:
            holder = node
        elif node in movable:
            holder = move_to_root(builder, node)
        else:
            name = model.name if node is None else model.skeleton.names[node]
            holder = builder.add("nodes", {"name": name})
        builder.json["nodes"][holder]["mesh"] = index
        if skin is not None:
            builder.json["nodes"][holder]["skin"] = skin
        if first.morph_weights is not None and node is not None:
            exported.morph_nodes.setdefault(node, []).append(holder)
    return exported


def movable_nodes(model: Model, groups: dict) -> set[int]:
    """Nodes whose skinned mesh can stay on them, the node moved to the root untransformed
    (which changes nothing a skinned mesh shows): a leaf that is no joint, that no clip
    moves, and that holds no rigid part. Another node would be left empty."""
    parents = model.skeleton.parents
    fixed = set(parents[parents >= 0].tolist()) | set(model.joints.tolist())
    fixed |= {c.node for clip in model.clips for c in getattr(clip, "channels", ())
              if c.path != "weights"}
    fixed |= {node for node, skin in groups if skin is None}
    return {node for node, skin in groups
            if skin is not None and node is not None and node not in fixed}


def move_to_root(builder, node: int) -> int:
    """Detach ``node`` from its parent and clear its transform; returns it."""
    for other in builder.json["nodes"]:
        if node in other.get("children", ()):
            other["children"].remove(node)
            if not other["children"]:
                del other["children"]
    for key in ("translation", "rotation", "scale", "matrix"):
        builder.json["nodes"][node].pop(key, None)
    return node


def primitive(builder, materials: MaterialWriter, part: MeshPart, draw,
              joint_count: int) -> dict:
    """One part as a primitive; ``draw`` is how skinrender draws it (material, culling)."""
    def vertex_accessor(values, **options) -> int:
        return builder.add_accessor(np.asarray(values, dtype=np.float32), target=ARRAY_BUFFER,
                                    **options)

    attributes = {"POSITION": vertex_accessor(part.vertices, min_max=True)}
    normals = shading_normals(part)
    if normals is not None:
        attributes["NORMAL"] = vertex_accessor(unit_normals(normals))
    for k, uv in enumerate(part.texcoords):
        attributes[f"TEXCOORD_{k}"] = vertex_accessor(uv)
    if part.colors is not None:
        attributes["COLOR_0"] = vertex_accessor(np.clip(part.colors, 0.0, 1.0))
    if part.skin is not None:
        for s, (joints, weights) in enumerate(influence_sets(part.joints, part.weights,
                                                             joint_count)):
            attributes[f"JOINTS_{s}"] = builder.add_accessor(joints, target=ARRAY_BUFFER)
            attributes[f"WEIGHTS_{s}"] = vertex_accessor(weights)
    entry = {"attributes": attributes, "indices": index_accessor(builder, part.faces),
             "material": materials.index(draw.material, double_sided=not draw.cull)}
    if part.morph_target_count:
        entry["targets"] = [morph_target(builder, part, t) for t in range(part.morph_target_count)]
    return entry


def shading_normals(part: MeshPart) -> np.ndarray | None:
    """(V, 3) the rest normals skinrender skins for this part, or None (flat shading)."""
    if part.normals is not None:
        return part.normals
    if part.smooth_normals:
        from ..skinning import vertex_normals

        return vertex_normals(part.vertices, part.faces)
    return None


def unit_normals(normals: np.ndarray) -> np.ndarray:
    """(V, 3) normals at unit length, NO_NORMAL where one is zero."""
    length = np.linalg.norm(normals, axis=1, keepdims=True)
    unit = np.divide(normals, length, out=np.zeros_like(normals, dtype=np.float64),
                     where=length > 0)
    unit[length[:, 0] == 0] = NO_NORMAL
    return unit


def index_accessor(builder, faces: np.ndarray) -> int:
    """(F, 3) triangles as unsigned short indices when they fit, else unsigned int."""
    dtype = np.uint16 if int(faces.max()) <= MAX_SHORT_INDEX else np.uint32
    return builder.add_accessor(np.asarray(faces, dtype=dtype).reshape(-1),
                                target=ELEMENT_ARRAY_BUFFER)


def influence_sets(joints: np.ndarray, weights: np.ndarray, joint_count: int):
    """(V, K) influences as glTF's sets of four: a list of ((V, 4) unsigned byte or short
    joints, (V, 4) float32 weights), padded with weight 0 on joint 0.

    In float32 each row still sums to 1 (the strongest weight takes the rounding), and a
    weight that rounds to 0 points at joint 0 (the validator wants unused slots so).
    """
    count, k = joints.shape
    sets = -(-k // 4)
    padded_joints = np.zeros((count, 4 * sets), dtype=np.int64)
    padded_weights = np.zeros((count, 4 * sets), dtype=np.float32)
    padded_joints[:, :k] = joints
    padded_weights[:, :k] = weights
    rows = np.arange(count)
    strongest = np.argmax(padded_weights, axis=1)
    others = padded_weights.astype(np.float64).sum(axis=1) - padded_weights[rows, strongest]
    padded_weights[rows, strongest] = (1.0 - others).astype(np.float32)
    padded_joints[padded_weights == 0] = 0
    dtype = np.uint8 if joint_count <= 256 else np.uint16
    return [(padded_joints[:, 4 * s:4 * s + 4].astype(dtype), padded_weights[:, 4 * s:4 * s + 4])
            for s in range(sets)]


def morph_target(builder, part: MeshPart, t: int) -> dict:
    """Target t's position (and normal) deltas: sparse, over zeros and without a
    bufferView, where it moves at most half of the vertices (those that a delta moves)."""
    deltas = {"POSITION": part.morph_positions[t].astype(np.float32)}
    if part.morph_normals is not None:
        deltas["NORMAL"] = part.morph_normals[t].astype(np.float32)
    moved = np.flatnonzero(np.any(np.concatenate(list(deltas.values()), axis=1) != 0, axis=1))
    sparse = 0 < len(moved) <= len(deltas["POSITION"]) // 2
    target = {}
    for key, values in deltas.items():
        options = {"sparse": moved, "buffer_view": False} if sparse else {"target": ARRAY_BUFFER}
        target[key] = builder.add_accessor(values, min_max=key == "POSITION", **options)
    return target
