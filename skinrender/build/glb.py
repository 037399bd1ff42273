"""A skinned, textured, animated character (one mesh, one skin, its clips) as .glb bytes.

The builders describe a character with the plain records below; :func:`character_glb`
writes them with :class:`skinrender.gltf.GltfBuilder`, so the same records give the same
bytes. Floats are stored as float32 (the builders round them first, so that a build is
the same on every machine).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..gltf import GltfBuilder
from ..gltf.layout import ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER

LINEAR_FILTER, TRILINEAR_FILTER, CLAMP_TO_EDGE = 9729, 9987, 33071


@dataclass(frozen=True)
class Joint:
    """name; parent: index into the joint list, -1 for the root; translation: (3,) rest
    offset from the parent (rest rotations are the identity)."""

    name: str
    parent: int
    translation: tuple[float, float, float]


@dataclass(frozen=True)
class Channel:
    """One animated property: ``target`` a joint's name or "mesh" (its morph weights);
    path: rotation (quaternions x, y, z, w as glTF stores them), translation or weights;
    times (K,); values (K, C), or (K, 3, C) in-tangent, value, out-tangent for CUBICSPLINE."""

    target: str
    path: str
    interpolation: str
    times: np.ndarray
    values: np.ndarray


@dataclass(frozen=True)
class Clip:
    name: str
    channels: tuple[Channel, ...]


@dataclass(frozen=True)
class SkinnedMesh:
    """positions, normals (V, 3); texcoords (V, 2); joints (V, 4) indices into the joint
    list and weights (V, 4) summing to 1; faces (F, 3); one morph target: morph_positions
    and morph_normals (V, 3) offsets, nonzero only for the vertices it moves."""

    positions: np.ndarray
    normals: np.ndarray
    texcoords: np.ndarray
    joints: np.ndarray
    weights: np.ndarray
    faces: np.ndarray
    morph_positions: np.ndarray
    morph_normals: np.ndarray
    morph_name: str


@dataclass(frozen=True)
class Character:
    name: str
    joints: tuple[Joint, ...]
    mesh: SkinnedMesh
    texture_png: bytes
    clips: tuple[Clip, ...]
    roughness: float = 0.6


def character_glb(character: Character) -> bytes:
    """The character as one .glb: nodes (the joints, then the mesh's node), a skin with
    inverse bind matrices, a textured material, the mesh with its morph target, the clips."""
    b = GltfBuilder(generator=f"skinrender.build ({character.name})")
    names = [j.name for j in character.joints]
    mesh_node = len(character.joints)
    _add_nodes(b, character, mesh_node)
    b.add("skins", {"name": character.name, "joints": list(range(len(names))), "skeleton": 0,
                    "inverseBindMatrices": b.add_accessor(_inverse_binds(character.joints))})
    _add_material(b, character)
    _add_mesh(b, character)
    for clip in character.clips:
        _add_clip(b, clip, {**{n: i for i, n in enumerate(names)}, "mesh": mesh_node})
    roots = [i for i, j in enumerate(character.joints) if j.parent < 0]
    b.add("scenes", {"name": character.name, "nodes": roots + [mesh_node]})
    b.json["scene"] = 0
    return b.to_glb()


def _add_nodes(b: GltfBuilder, character: Character, mesh_node: int) -> None:
    for i, joint in enumerate(character.joints):
        node = {"name": joint.name, "translation": [float(t) for t in joint.translation]}
        children = [k for k, other in enumerate(character.joints) if other.parent == i]
        if children:
            node["children"] = children
        b.add("nodes", node)
    # The skinned mesh's node sits at the scene's root without a transform: glTF ignores
    # a skinned mesh node's own transform, and the validator warns about one that has any.
    b.add("nodes", {"name": character.name, "mesh": 0, "skin": 0})
    assert len(b.json["nodes"]) == mesh_node + 1


def rest_world(joints) -> np.ndarray:
    """(J, 4, 4) joint-to-world rest transforms (translations only; parents come first)."""
    world = np.tile(np.eye(4), (len(joints), 1, 1))
    for i, joint in enumerate(joints):
        world[i, :3, 3] = joint.translation
        if joint.parent >= 0:
            world[i, :3, 3] += world[joint.parent, :3, 3]
    return world


def _inverse_binds(joints) -> np.ndarray:
    return np.linalg.inv(rest_world(joints)).astype(np.float32)


def _add_material(b: GltfBuilder, character: Character) -> None:
    image = b.add("images", {"name": f"{character.name}_base_colour",
                             "bufferView": b.add_buffer_view(character.texture_png),
                             "mimeType": "image/png"})
    # The texture is an atlas: clamping keeps its regions from wrapping into each other.
    b.add("samplers", {"magFilter": LINEAR_FILTER, "minFilter": TRILINEAR_FILTER,
                       "wrapS": CLAMP_TO_EDGE, "wrapT": CLAMP_TO_EDGE})
    b.add("textures", {"name": f"{character.name}_base_colour", "source": image, "sampler": 0})
    b.add("materials", {"name": character.name, "pbrMetallicRoughness": {
        "baseColorTexture": {"index": 0}, "metallicFactor": 0.0,
        "roughnessFactor": character.roughness}})


def _add_mesh(b: GltfBuilder, character: Character) -> None:
    m = character.mesh
    attributes = {
        "POSITION": b.add_accessor(m.positions.astype(np.float32), min_max=True,
                                   target=ARRAY_BUFFER),
        "NORMAL": b.add_accessor(m.normals.astype(np.float32), target=ARRAY_BUFFER),
        "TEXCOORD_0": b.add_accessor(m.texcoords.astype(np.float32), target=ARRAY_BUFFER),
        "JOINTS_0": b.add_accessor(m.joints.astype(np.uint8), target=ARRAY_BUFFER),
        "WEIGHTS_0": b.add_accessor(m.weights.astype(np.float32), target=ARRAY_BUFFER),
    }
    # Only the vertices the target moves are stored (a sparse accessor over zeros).
    moved = np.flatnonzero(np.any(m.morph_positions != 0, axis=1)
                           | np.any(m.morph_normals != 0, axis=1)).astype(np.uint16)
    target = {key: b.add_accessor(values.astype(np.float32), sparse=moved, buffer_view=False,
                                  min_max=key == "POSITION")
              for key, values in (("POSITION", m.morph_positions), ("NORMAL", m.morph_normals))}
    indices = b.add_accessor(m.faces.reshape(-1).astype(np.uint16), target=ELEMENT_ARRAY_BUFFER)
    b.add("meshes", {"name": character.name, "primitives": [{
        "attributes": attributes, "indices": indices, "material": 0, "targets": [target]}],
        "weights": [0.0], "extras": {"targetNames": [m.morph_name]}})


def _add_clip(b: GltfBuilder, clip: Clip, nodes: dict[str, int]) -> None:
    samplers, channels = [], []
    for channel in clip.channels:
        values = np.asarray(channel.values, dtype=np.float32)
        width = values.shape[-1]
        output = values.reshape(-1) if width == 1 else values.reshape(-1, width)
        samplers.append({"input": b.add_accessor(np.asarray(channel.times, np.float32),
                                                 min_max=True),
                         "output": b.add_accessor(output),
                         "interpolation": channel.interpolation})
        channels.append({"sampler": len(samplers) - 1,
                         "target": {"node": nodes[channel.target], "path": channel.path}})
    b.add("animations", {"name": clip.name, "samplers": samplers, "channels": channels})
