"""A skinned model, whatever file it came from: a node hierarchy, skins, mesh parts and
animation clips.

Both front doors produce it: a homework model folder (:mod:`.formats.folder`, through
:mod:`.loading`) and a glTF 2.0 file (:mod:`.gltf`). Everything downstream (forward
kinematics, skinning, rendering, output) consumes only this.

Conventions: quaternions are (w, x, y, z); transforms are (4, 4) matrices acting on
column vectors; colours are linear RGB(A) in [0, 1] unless a name says sRGB.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np


def nearest_joint_parents(parents: np.ndarray, joints: np.ndarray) -> np.ndarray:
    """(J,) for each of ``joints`` (node indices) the index into ``joints`` of its nearest
    ancestor among them, or -1."""
    position = {int(n): i for i, n in enumerate(joints)}
    result = np.full(len(joints), -1, dtype=np.int64)
    for i, node in enumerate(joints):
        up = parents[node]
        while up >= 0 and int(up) not in position:
            up = parents[up]
        result[i] = -1 if up < 0 else position[int(up)]
    return result


@dataclass(frozen=True)
class Skeleton:
    """The node hierarchy with each node's rest (bind-pose) local transform.

    names: N node names; parents: (N,) int64, -1 for roots; translations (N, 3),
    rotations (N, 4) unit quaternions and scales (N, 3): the rest TRS; rest_local:
    (N, 4, 4) the rest local transforms (T · R · S, or a glTF node's ``matrix`` exactly,
    which no clip may animate). Node indices are the file's own (glTF node order, or
    joint order for a folder); ``levels`` groups them by depth for forward kinematics.
    """

    names: tuple[str, ...]
    parents: np.ndarray
    translations: np.ndarray
    rotations: np.ndarray
    scales: np.ndarray
    rest_local: np.ndarray

    def __len__(self) -> int:
        return len(self.parents)

    @cached_property
    def levels(self) -> tuple[np.ndarray, ...]:
        """Node indices by depth: roots first, then their children, and so on."""
        return hierarchy_levels(self.parents)


def hierarchy_levels(parents: np.ndarray) -> tuple[np.ndarray, ...]:
    """(N,) parents (an acyclic forest) -> node indices grouped by depth, roots first."""
    parents = np.asarray(parents, dtype=np.int64)
    depth = np.full(len(parents), -1)
    depth[parents < 0] = 0
    level = 0
    while (depth < 0).any():
        children = (depth < 0) & (depth[np.maximum(parents, 0)] == level) & (parents >= 0)
        if not children.any():
            raise ValueError("the node hierarchy has a cycle")
        level += 1
        depth[children] = level
    return tuple(np.flatnonzero(depth == d) for d in range(level + 1))


@dataclass(frozen=True)
class Skin:
    """Which nodes deform a mesh, and their inverse bind matrices.

    joints: (J,) int64 node indices; inverse_bind: (J, 4, 4).
    """

    joints: np.ndarray
    inverse_bind: np.ndarray
    name: str = ""


@dataclass(frozen=True, eq=False)
class Texture:
    """An image and how to sample it.

    source: the (H, W, 4) uint8 sRGB(A) pixels, or an image decoded on first use (an
    object with ``size`` (W, H), ``pixels(longest)`` and ``label``: a glTF image, see
    :class:`.gltf.images.LazyImage`), shared by every texture that uses it; filters and
    wraps are OpenGL enums as in glTF (None: the renderer's default).
    """

    source: object
    mag_filter: int | None = None
    min_filter: int | None = None
    wrap_s: int = 10497          # REPEAT, glTF's default
    wrap_t: int = 10497
    name: str = ""

    @property
    def image(self) -> np.ndarray:
        """(H, W, 4) uint8: every pixel (decoded now if it was not)."""
        return self.pixels()

    @property
    def size(self) -> tuple[int, int]:
        """(width, height), without decoding."""
        if isinstance(self.source, np.ndarray):
            return self.source.shape[1], self.source.shape[0]
        return self.source.size

    @property
    def label(self) -> str:
        """What messages call the image."""
        return getattr(self.source, "label", None) or f"texture {self.name or '(unnamed)'}"

    def pixels(self, longest: int | None = None) -> np.ndarray:
        """(H, W, 4) uint8, reduced (block means) so that no side exceeds ``longest``."""
        if not isinstance(self.source, np.ndarray):
            return self.source.pixels(longest)
        image = self.source
        factor = 1 if longest is None else max(1, -(-max(image.shape[:2]) // longest))
        if factor == 1:
            return image
        from PIL import Image

        return np.asarray(Image.fromarray(image, "RGBA").reduce(factor), dtype=np.uint8)


@dataclass(frozen=True)
class Material:
    """glTF's metallic-roughness material, as far as skinrender draws it.

    base_color: (4,) linear RGBA factor; texture: the base-colour texture (sRGB), read
    with UV set ``texcoord``; alpha_mode: OPAQUE, MASK (cut at alpha_cutoff) or BLEND;
    double_sided: draw back faces too (otherwise they are culled).
    """

    name: str = ""
    base_color: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0)
    texture: Texture | None = None
    texcoord: int = 0
    metallic: float = 1.0
    roughness: float = 1.0
    alpha_mode: str = "OPAQUE"
    alpha_cutoff: float = 0.5
    double_sided: bool = False


# The homework's look: a light grey (0.8), not metallic, drawn as pyrender's default.
GREY = Material(name="grey", base_color=(0.8, 0.8, 0.8, 1.0), metallic=0.0, roughness=0.7)


@dataclass(frozen=True)
class PoseCorrectives:
    """Vertex offsets that follow the pose (SMPL's pose blend shapes, ``posedirs``),
    added to the rest vertices before skinning as morph targets are.

    joints: (C,) the nodes whose local rotations drive them; directions: (9 C, V, 3) the
    offset per unit of each entry of R(c) - I, the C matrices flattened row by row.
    """

    joints: np.ndarray
    directions: np.ndarray


@dataclass(frozen=True)
class MeshPart:
    """One drawn primitive: its vertices in accessor (or mesh.obj) order, never merged,
    reordered or dropped, and how it is deformed.

    vertices: (V, 3); faces: (F, 3) counter-clockwise triangles; normals: (V, 3) from the
    file, or None (then flat normals are computed from the posed faces, as glTF says, or
    smooth ones for a folder model, see ``smooth_normals``); texcoords: UV sets, each
    (V, 2); colors: (V, 4) linear RGBA or None; skin: index into Model.skins, or None
    for a rigid part; joints, weights: (V, K) influences (joints index the skin's
    joints; weights rows sum to 1); node: the node whose world transform places a rigid
    part (None: the model's own space); morph_positions, morph_normals: (T, V, 3) target
    deltas; morph_weights: (T,) defaults; morph_names: the T targets' names, or () where
    they have none; source: where it came from, for messages.
    """

    vertices: np.ndarray
    faces: np.ndarray
    material: Material = GREY
    normals: np.ndarray | None = None
    smooth_normals: bool = False
    texcoords: tuple[np.ndarray, ...] = ()
    colors: np.ndarray | None = None
    skin: int | None = None
    joints: np.ndarray | None = None
    weights: np.ndarray | None = None
    node: int | None = None
    morph_positions: np.ndarray | None = None
    morph_normals: np.ndarray | None = None
    morph_weights: np.ndarray | None = None
    morph_names: tuple[str, ...] = ()
    correctives: PoseCorrectives | None = None
    name: str = ""
    source: str = ""
    attributes: tuple[str, ...] = ()

    @property
    def morph_target_count(self) -> int:
        return 0 if self.morph_positions is None else len(self.morph_positions)

    @cached_property
    def drawn(self) -> np.ndarray:
        """(U,) the sorted indices of the vertices some face uses (the others are not
        drawn: they frame nothing and move no clip plane)."""
        return np.unique(self.faces)


@dataclass(frozen=True)
class Model:
    """A skinned model ready to animate.

    skeleton: every node; skins; parts: the drawn primitives in draw order (for glTF:
    node index, then primitive index); clips: named animations (``animation``'s clips);
    key_poses: (P, N, 4) local rotations of the homework's key poses (pose 1 is the rest
    pose), or None; joint_names: the names of ``joints``, the nodes that some skin uses,
    in node order; name: for messages; source: the folder or file it was loaded from;
    kind: "folder", "gltf", "bvh", "smpl" (a SMPL-family body) or "amass" (an AMASS
    motion, no mesh); info: what the loader wants ``skinrender info`` to
    show (title -> lines); notices: what the user should hear once (vertices
    renormalized...); end_sites: bone tips that are not nodes (a BVH file's End Sites),
    as (node, (x, y, z) offset in the node's frame) pairs; inputs: every file its load
    read (a folder's files; a glTF file and the buffers and images it names; a BVH file),
    as :class:`.files.FileRead` paths in the order read, filled by
    :func:`.loading.load_model` for any format whose reader reads through
    :func:`.files.read_bytes` (() for a model built in code). No output may overwrite one.
    body: the parametric body it was built from (a :class:`.people.body.Body`), so that
    a motion's shape and gender can rebuild it; None for any other model.
    annotations: entries the model adds to the top of a dataset's annotations (a human's
    ``body``: its shape parameters and measures), JSON values.
    """

    skeleton: Skeleton
    skins: tuple[Skin, ...]
    parts: tuple[MeshPart, ...]
    clips: tuple = ()
    key_poses: np.ndarray | None = None
    name: str = "model"
    source: str = ""
    kind: str = "folder"
    info: dict = field(default_factory=dict)
    notices: tuple[str, ...] = ()
    end_sites: tuple = ()
    inputs: tuple = ()
    body: object = None
    annotations: dict = field(default_factory=dict)

    @property
    def joints(self) -> np.ndarray:
        """(J,) node indices of every node that some skin uses, ascending."""
        if not self.skins:
            return np.zeros(0, dtype=np.int64)
        return np.unique(np.concatenate([skin.joints for skin in self.skins]))

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(self.skeleton.names[n] for n in self.joints)

    @property
    def joint_count(self) -> int:
        return len(self.joints)

    @property
    def joint_parents(self) -> np.ndarray:
        """(J,) for each joint the index (into ``joints``) of its nearest ancestor that is
        a joint too, or -1: the bones that the skeleton view draws."""
        return nearest_joint_parents(self.skeleton.parents, self.joints)

    def nothing_to_draw(self) -> str | None:
        """Why a model without parts cannot be drawn (one line, naming its source), or None
        when it has parts. A glTF file may have none: an empty scene, points or lines
        only, or an animation-only file (a skeleton and clips)."""
        if self.parts:
            return None
        if self.kind == "amass":
            return (f"{self.source or self.name}: an AMASS motion, nothing to draw: play it "
                    "on a model with --motion")
        what = (f"{self.joint_count} joints and {len(self.clips)} clips but no mesh"
                if self.skins else "no triangles in the default scene and no skin")
        return f"{self.source or self.name}: nothing to draw: {what}"

    @property
    def pose_count(self) -> int:
        return 0 if self.key_poses is None else len(self.key_poses)

    @property
    def vertex_count(self) -> int:
        return sum(len(part.vertices) for part in self.parts)

    @property
    def face_count(self) -> int:
        return sum(len(part.faces) for part in self.parts)

    def clip(self, key: str | int):
        """A clip by name, or by index as ``info`` lists it; KeyError when there is none."""
        if isinstance(key, int) or (isinstance(key, str) and key.isdigit()
                                    and not any(c.name == key for c in self.clips)):
            index = int(key)
            if 0 <= index < len(self.clips):
                return self.clips[index]
            raise KeyError(key)
        for clip in self.clips:
            if clip.name == key:
                return clip
        raise KeyError(key)

    def joint_weights(self, part: MeshPart) -> np.ndarray:
        """(V, J) the part's weights over the model's ``joints`` (zeros for a rigid part)."""
        dense = np.zeros((len(part.vertices), self.joint_count))
        if part.skin is None:
            return dense
        column = np.searchsorted(self.joints, self.skins[part.skin].joints)
        np.add.at(dense, (np.arange(len(part.vertices))[:, None], column[part.joints]),
                  part.weights)
        return dense
