"""Small glTF scenes built in code for the tests, and an independent reference for what the
specification says they look like.

The reference (``spec_*``) is written from the glTF 2.0 text alone, with plain loops and
its own matrix algebra: it shares no code with skinrender's loader, rig or skinning.
"""

from __future__ import annotations

import math

import numpy as np

from skinrender.gltf import GltfBuilder

ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER = 34962, 34963
FLOAT, UNSIGNED_SHORT = 5126, 5123


# --- the reference ------------------------------------------------------------------------

def quat_xyzw(axis, degrees) -> list[float]:
    """A glTF rotation (x, y, z, w) of ``degrees`` about ``axis``."""
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    half = math.radians(degrees) / 2
    return [*(axis * math.sin(half)), math.cos(half)]


def spec_rotation(q) -> np.ndarray:
    """(x, y, z, w) unit quaternion -> 3x3, the textbook formula."""
    x, y, z, w = np.asarray(q, float) / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def spec_local(node: dict, trs: dict | None = None) -> np.ndarray:
    """A node's local matrix: ``matrix`` (column-major), else T * R * S, with the TRS
    values in ``trs`` (an animation's) replacing the node's own."""
    if "matrix" in node and not trs:
        return np.array(node["matrix"], float).reshape(4, 4).T
    trs = trs or {}
    t = trs.get("translation", node.get("translation", [0, 0, 0]))
    r = trs.get("rotation", node.get("rotation", [0, 0, 0, 1]))
    s = trs.get("scale", node.get("scale", [1, 1, 1]))
    m = np.eye(4)
    m[:3, :3] = spec_rotation(r) @ np.diag(s)
    m[:3, 3] = t
    return m


def spec_world(nodes: list[dict], animated: dict | None = None) -> list[np.ndarray]:
    """Every node's global transform, parent by parent; animated: node -> TRS overrides."""
    animated = animated or {}
    parent = {c: i for i, n in enumerate(nodes) for c in n.get("children", [])}

    def world(i):
        local = spec_local(nodes[i], animated.get(i))
        return local if i not in parent else world(parent[i]) @ local
    return [world(i) for i in range(len(nodes))]


def spec_skin(vertices, joints, weights, joint_nodes, inverse_bind, world) -> np.ndarray:
    """v' = sum_i w_i * G(joint_i) * IBM_i * v, one vertex at a time (weights renormalized
    as three.js does)."""
    out = np.zeros((len(vertices), 3))
    for v in range(len(vertices)):
        total = sum(weights[v])
        m = np.zeros((4, 4))
        for j, w in zip(joints[v], weights[v]):
            if w:
                m += (w / total) * world[joint_nodes[j]] @ inverse_bind[j]
        out[v] = (m @ [*vertices[v], 1.0])[:3]
    return out


def spec_rigid(vertices, world_matrix) -> np.ndarray:
    return np.array([(world_matrix @ [*v, 1.0])[:3] for v in vertices])


# --- meshes -------------------------------------------------------------------------------

def strip(rows: int = 9, height: float = 2.0, width: float = 0.2):
    """A flat ribbon along y: (2 rows, 3) vertices, (F, 3) faces, +z normals."""
    y = np.linspace(0.0, height, rows)
    vertices = np.stack([np.tile([-width, width], rows), np.repeat(y, 2), np.zeros(2 * rows)], 1)
    faces = []
    for r in range(rows - 1):
        a = 2 * r
        faces += [[a, a + 1, a + 3], [a, a + 3, a + 2]]
    return vertices, np.array(faces), np.tile([0.0, 0, 1], (2 * rows, 1))


def box(size: float = 0.2):
    """A closed box: 8 vertices, 12 outward counter-clockwise triangles."""
    c = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float) * size
    faces = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                      [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])
    return c, faces


def add_mesh(b: GltfBuilder, vertices, faces=None, normals=None, joints=None, weights=None,
             extra: dict | None = None, name: str = "", targets=None, weights_default=None,
             material: int | None = None, mode: int | None = None) -> int:
    attributes = {"POSITION": b.add_accessor(np.asarray(vertices, np.float32), min_max=True,
                                             target=ARRAY_BUFFER)}
    if normals is not None:
        attributes["NORMAL"] = b.add_accessor(np.asarray(normals, np.float32),
                                              target=ARRAY_BUFFER)
    if joints is not None:
        joints, weights = np.asarray(joints), np.asarray(weights, np.float32)
        for s in range(joints.shape[1] // 4):
            attributes[f"JOINTS_{s}"] = b.add_accessor(
                joints[:, 4 * s:4 * s + 4].astype(np.uint16), target=ARRAY_BUFFER)
            attributes[f"WEIGHTS_{s}"] = b.add_accessor(weights[:, 4 * s:4 * s + 4],
                                                       target=ARRAY_BUFFER)
    attributes.update(extra or {})
    primitive = {"attributes": attributes}
    if faces is not None:
        primitive["indices"] = b.add_accessor(np.asarray(faces).reshape(-1).astype(np.uint16),
                                              target=ELEMENT_ARRAY_BUFFER)
    if material is not None:
        primitive["material"] = material
    if mode is not None:
        primitive["mode"] = mode
    if targets:
        primitive["targets"] = [{k: b.add_accessor(np.asarray(v, np.float32))
                                 for k, v in target.items()} for target in targets]
    mesh = {"primitives": [primitive], "name": name}
    if weights_default is not None:
        mesh["weights"] = list(weights_default)
    return b.add("meshes", mesh)


def add_sampler(b, animation: dict, times, values, interpolation="LINEAR") -> int:
    animation.setdefault("samplers", []).append({
        "input": b.add_accessor(np.asarray(times, np.float32), min_max=True),
        "output": b.add_accessor(np.asarray(values, np.float32)),
        "interpolation": interpolation})
    return len(animation["samplers"]) - 1


def add_channel(b, animation: dict, node: int, path: str, times, values,
                interpolation="LINEAR") -> None:
    sampler = add_sampler(b, animation, times, values, interpolation)
    animation.setdefault("channels", []).append(
        {"sampler": sampler, "target": {"node": node, "path": path}})


# --- the rig scene ------------------------------------------------------------------------

RIG_NODES = [
    {"name": "Armature", "translation": [0, 1, 0], "rotation": quat_xyzw([0, 0, 1], 30),
     "scale": [2, 2, 2], "children": [1, 5]},
    {"name": "hip", "children": [2]},
    {"name": "spacer", "translation": [0, 0.5, 0], "children": [3]},   # not a joint
    {"name": "knee", "translation": [0, 0.5, 0], "children": [4]},
    {"name": "tip", "translation": [0, 1, 0], "mesh": 1},                # rigid, below
    # A skinned node with its own transform: the specification says to ignore it.
    {"name": "body", "translation": [10, 0, 0], "rotation": quat_xyzw([1, 0, 0], 90),
     "mesh": 0, "skin": 0},
    {"name": "prop", "matrix": [0, 0, -1, 0, 0, 1, 0, 0, 1, 0, 0, 0, 3, 0.5, -1, 1],
     "mesh": 1},
    {"name": "second", "mesh": 2, "skin": 1},
    {"name": "outside", "translation": [-2, 0, 0]},                      # a joint no scene holds
]


def rig_scene() -> tuple[GltfBuilder, dict]:
    """Joints under a transformed non-joint root, a non-joint between joints, a rigid box
    below them and another at a root with a ``matrix``, two skins (the second without
    inverse bind matrices, with a joint outside the scene), and two clips.

    Returns the builder and the plain arrays the tests compare against."""
    b = GltfBuilder()
    nodes = [dict(n) for n in RIG_NODES]
    b.json["nodes"] = nodes
    b.json["scenes"] = [{"nodes": [0, 6, 7]}]
    b.json["scene"] = 0
    vertices, faces, normals = strip()
    # Weights: the lower half follows the hip, the upper half blends into the knee.
    knee_share = np.clip((vertices[:, 1] - 0.6) / 0.8, 0, 1)
    joints = np.tile([0, 1, 0, 0], (len(vertices), 1))
    weights = np.stack([1 - knee_share, knee_share, 0 * knee_share, 0 * knee_share], 1)
    add_mesh(b, vertices, faces, normals, joints, weights, name="ribbon")
    box_vertices, box_faces = box()
    add_mesh(b, box_vertices, box_faces, name="box")
    quad = np.array([[0, 0, 0], [0.5, 0, 0], [0.5, 0.5, 0], [0, 0.5, 0]], float)
    add_mesh(b, quad, [[0, 1, 2], [0, 2, 3]], None, [[0, 1, 0, 0]] * 4,
             [[1, 0, 0, 0], [0.5, 0.5, 0, 0], [0, 1, 0, 0], [0.25, 0.75, 0, 0]], name="quad")
    bind = spec_world(nodes)
    inverse_bind = np.array([np.linalg.inv(bind[n]) for n in (1, 3)])
    b.json["skins"] = [
        {"joints": [1, 3], "skeleton": 1, "name": "legs",
         "inverseBindMatrices": b.add_accessor(inverse_bind.astype(np.float32))},
        {"joints": [3, 8], "name": "loose"},
    ]
    move = {"name": "move"}
    add_channel(b, move, 3, "rotation", [0, 1], [quat_xyzw([0, 0, 1], 0),
                                                 quat_xyzw([0, 0, 1], 90)])
    add_channel(b, move, 1, "translation", [0, 0.5, 1], [[0, 0, 0], [0.5, 0, 0], [1, 0, 0]],
                "STEP")
    # CUBICSPLINE: per key an in-tangent, the value and an out-tangent.
    add_channel(b, move, 4, "scale", [0, 2],
                [[0, 0, 0], [1, 1, 1], [1, 0, 0], [0, 1, 0], [2, 2, 2], [0, 0, 0]],
                "CUBICSPLINE")
    add_channel(b, move, 8, "rotation", [0.5, 1.5], [quat_xyzw([0, 1, 0], 0),
                                                     quat_xyzw([0, 1, 0], 60)])
    still = {"name": "still"}
    add_channel(b, still, 3, "rotation", [0.0], [quat_xyzw([1, 0, 0], 45)])
    b.json["animations"] = [move, still]
    arrays = dict(nodes=nodes, strip=(vertices, faces, normals, joints, weights),
                  box=(box_vertices, box_faces), quad=quad, inverse_bind=inverse_bind,
                  quad_joints=np.array([[0, 1, 0, 0]] * 4),
                  quad_weights=np.array([[1, 0, 0, 0], [0.5, 0.5, 0, 0], [0, 1, 0, 0],
                                         [0.25, 0.75, 0, 0]], float))
    return b, arrays


def rig_reference(arrays: dict, animated: dict | None = None) -> list[np.ndarray]:
    """The rig scene's drawn parts as the specification places them, in draw order (node
    4's box, node 5's ribbon, node 6's box, node 7's quad), for local TRS overrides
    ``animated`` (node -> {path: value})."""
    world = spec_world(arrays["nodes"], animated)
    vertices, _, _, joints, weights = arrays["strip"]
    box_vertices, _ = arrays["box"]
    identities = np.tile(np.eye(4), (2, 1, 1))
    return [spec_rigid(box_vertices, world[4]),
            spec_skin(vertices, joints, weights, [1, 3], arrays["inverse_bind"], world),
            spec_rigid(box_vertices, world[6]),
            spec_skin(arrays["quad"], arrays["quad_joints"], arrays["quad_weights"], [3, 8],
                      identities, world)]


def write(builder: GltfBuilder, folder, name: str = "scene", form: str = "glb"):
    """The scene as ``name.glb``, an embedded ``name.gltf``, or a ``.gltf`` with its buffer
    beside it (form "external": under a name that needs percent-encoding)."""
    if form == "glb":
        path = folder / f"{name}.glb"
        path.write_bytes(builder.to_glb())
    elif form == "embedded":
        path = folder / f"{name}.gltf"
        path.write_text(builder.to_gltf_embedded())
    else:
        text, data = builder.to_gltf("my%20data%C3%A9.bin")
        path = folder / f"{name}.gltf"
        path.write_text(text)
        (folder / "my dataé.bin").write_bytes(data)
    return path
