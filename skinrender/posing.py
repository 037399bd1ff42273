"""Posing: a model's local pose in, every drawn part's posed vertices and normals out.

Per frame and part: morph targets first (v + Σ w_t Δ_t) and pose correctives (a SMPL
body's ``posedirs``, driven by its joints' local rotations), then skinning with the part's
skin, v' = Σ_i w_i G(j_i) IBM(j_i) v (LBS or DQS), or, for a rigid part, its node's
world transform. A skinned part ignores its own node's transform, as glTF specifies.
Forward kinematics runs once per batch of frames (:mod:`.rig`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .dual_quaternions import DualQuaternionBlend
from .errors import SkinrenderError
from .model import MeshPart, Model
from .quaternions import quaternion_to_matrix
from .rig import local_transforms, skinning_transforms, world_transforms
from .skinning import Influences, LinearBlend, normalize_rows, vertex_normals

# Each is made once per mesh from rest (V, 3) vertices and normals, Influences and the
# joint count, then called per frame with (J, 3, 4) transforms.
SKINNING_METHODS = {"lbs": LinearBlend, "dqs": DualQuaternionBlend}
# The world's up axis as the file has it -> the rotation that stands it upright (y up,
# the renderer's): a z-up file (Blender's, most BVH exports of it) turns -90 degrees about
# x, which takes +z to +y and its front, -y, to +z (where a y-up character faces).
UP_AXES = {"y": np.eye(4),
           "z": np.array([[1.0, 0, 0, 0], [0, 0, 1, 0], [0, -1, 0, 0], [0, 0, 0, 1]])}
RIGID_TOLERANCE = 1e-4       # DQS needs joint transforms whose 3x3 part is a rotation


@dataclass(frozen=True)
class PosedPart:
    """One part in one frame, in world space.

    vertices: (V, 3); faces: (F, 3) counter-clockwise as drawn (a rigid part under a
    mirroring transform has its corners reversed, as glTF's winding rule says); normals:
    (V, 3) unit vertex normals, or None for a flat-shaded part, which has face_normals:
    (F, 3) instead; mirrored: whether faces are the part's own faces reversed.
    """

    vertices: np.ndarray
    faces: np.ndarray
    normals: np.ndarray | None
    face_normals: np.ndarray | None = None
    mirrored: bool = False


def face_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(V, 3) vertices, (F, 3) counter-clockwise faces -> (F, 3) unit face normals."""
    corners = vertices[faces]
    return normalize_rows(np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]))


def corrective_features(skeleton, pose, joints: np.ndarray, frame) -> np.ndarray:
    """The pose features of frame(s) ``frame`` of a LocalPose: R(c) - I of the (C,)
    ``joints``' local rotations (their rest rotations where the pose leaves them),
    flattened row by row: (9 C,), or (F, 9 C) for an index array of F frames."""
    rotations = np.where(pose.animated[joints, None], pose.rotations[frame][..., joints, :],
                         skeleton.rotations[joints])
    features = quaternion_to_matrix(rotations) - np.eye(3)
    return features.reshape(features.shape[:-3] + (-1,))


class PartPoser:
    """What posing one part needs, set up once: its rest rows, influences and blend."""

    def __init__(self, part: MeshPart, skins, method: str):
        self.part = part
        self.flat = part.normals is None and not part.smooth_normals
        if part.normals is not None:
            normals = np.asarray(part.normals, dtype=np.float64)
        elif part.smooth_normals:
            normals = vertex_normals(part.vertices, part.faces)
        else:
            normals = np.zeros_like(part.vertices)
        self.rest_normals = normals
        self.mirrored_faces = np.ascontiguousarray(part.faces[:, ::-1])
        self.blend = None
        if part.skin is not None:
            influences = Influences.strongest_first(part.joints, part.weights)
            self.blend = SKINNING_METHODS[method](part.vertices, normals, influences,
                                                  len(skins[part.skin].joints))
            self.skin = skins[part.skin]

    def morphed(self, weights: np.ndarray | None,
                features: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """The (V, 3) rest vertices and normals with the morph targets applied at (T,)
        weights (the part's defaults when None), and the pose correctives at (9 C,)
        features (:func:`corrective_features`; none when None)."""
        part = self.part
        moved = features is not None and part.correctives is not None
        if part.morph_positions is None and not moved:
            return part.vertices, self.rest_normals
        vertices, normals = part.vertices, self.rest_normals
        if part.morph_positions is not None:
            weights = part.morph_weights if weights is None else weights
            vertices = vertices + np.tensordot(weights, part.morph_positions, axes=1)
        if moved:
            vertices = vertices + np.tensordot(features, part.correctives.directions, axes=1)
        if part.morph_normals is not None and not self.flat and not moved:
            normals = normalize_rows(normals + np.tensordot(weights, part.morph_normals, axes=1))
        elif part.smooth_normals or (moved and not self.flat):
            normals = vertex_normals(vertices, part.faces)
        return vertices, normals

    def pose(self, world: np.ndarray, weights: np.ndarray | None,
             root: np.ndarray | None = None, features: np.ndarray | None = None) -> PosedPart:
        """(N, 4, 4) world transforms of one frame -> this part, posed; ``root``: (4, 4)
        where a rigid part without a node goes (the world's own turn, default none);
        ``features``: the frame's pose features for the part's correctives."""
        part = self.part
        vertices, normals = self.morphed(weights, features)
        faces, mirrored = part.faces, False
        if self.blend is not None:
            transforms = skinning_transforms(world, self.skin)
            changed = part.morph_positions is not None or (
                features is not None and part.correctives is not None)
            rest = np.ascontiguousarray(vertices.T) if changed else None
            rest_normals = np.ascontiguousarray(normals.T) if changed else None
            posed, turned = self.blend(transforms, rest, rest_normals)
        else:
            placement = (np.eye(4) if root is None else root) if part.node is None \
                else world[part.node]
            posed = vertices @ placement[:3, :3].T + placement[:3, 3]
            # Normals go through the inverse transpose, right under non-uniform scale.
            turned = normalize_rows(normals @ np.linalg.inv(placement[:3, :3]))
            if np.linalg.det(placement[:3, :3]) < 0:
                faces, mirrored = self.mirrored_faces, True
        if self.flat:
            return PosedPart(posed, faces, None, face_normals(posed, faces), mirrored)
        return PosedPart(posed, faces, turned, mirrored=mirrored)


class Poser:
    """Poses one model: local poses in, posed parts and joint positions out.

    method: "lbs" (linear blend skinning) or "dqs" (dual quaternion skinning); up: the
    file's up axis, "y" or "z" (then the whole world is turned upright, see UP_AXES).
    """

    def __init__(self, model: Model, method: str = "lbs", up: str = "y"):
        if method not in SKINNING_METHODS:
            raise ValueError(f"unknown skinning method {method!r}")
        self.model = model
        self.method = method
        self.up = UP_AXES[up]
        self.upright = up != "y"
        self.parts = [PartPoser(part, model.skins, method) for part in model.parts]

    def world(self, pose) -> np.ndarray:
        """A LocalPose of F frames -> (F, N, 4, 4) node-to-world transforms (turned upright
        for a z-up model)."""
        world = world_transforms(self.model.skeleton, local_transforms(self.model.skeleton, pose))
        return self.up @ world if self.upright else world

    def pose_frame(self, world: np.ndarray, pose, frame: int) -> list[PosedPart]:
        """Every part in frame ``frame`` of a batch: world (F, N, 4, 4) from :meth:`world`.
        A model without parts (an animation-only glTF) has nothing to draw: one line."""
        if not self.parts:
            raise SkinrenderError(self.model.nothing_to_draw())
        posed = []
        for part in self.parts:
            weights = pose.morph_weights.get(part.part.node)
            features = None if part.part.correctives is None else corrective_features(
                self.model.skeleton, pose, part.part.correctives.joints, frame)
            posed.append(part.pose(world[frame], None if weights is None else weights[frame],
                                   self.up if self.upright else None, features))
        return posed

    def pose_frames(self, pose):
        """Yield every frame of a LocalPose as a list of PosedPart."""
        world = self.world(pose)
        for frame in range(len(pose)):
            yield self.pose_frame(world, pose, frame)

    def joint_positions(self, world: np.ndarray) -> np.ndarray:
        """(..., N, 4, 4) world transforms -> (..., J, 3) positions of the model's joints."""
        # The translations first: an index array beside an integer index (the 3) would put
        # the joints' axis first for several frames.
        return world[..., :3, 3][..., self.model.joints, :]

    def check_rigid(self, world: np.ndarray, describe_frame=None) -> None:
        """DQS only blends rigid transforms: raise naming the first joint whose G · IBM
        scales or shears in any of the (F, N, 4, 4) frames."""
        if self.method != "dqs":
            return
        for skin in self.model.skins:
            linear = skinning_transforms(world, skin)[..., :3, :3]
            gram = np.einsum("...ji,...jk->...ik", linear, linear)
            error = np.abs(gram - np.eye(3)).max(axis=(-2, -1))        # (F, J)
            if (error > RIGID_TOLERANCE).any():
                frame, joint = (int(i) for i in np.argwhere(error > RIGID_TOLERANCE)[0])
                node = int(skin.joints[joint])
                scale = np.sqrt(np.linalg.eigvalsh(gram[frame, joint]))
                when = f" at {describe_frame(frame)}" if describe_frame else ""
                raise SkinrenderError(
                    f"{self.model.source or self.model.name}: joint "
                    f"{self.model.skeleton.names[node]!r} (node {node}) is scaled by "
                    f"{scale.min():.4g}..{scale.max():.4g}{when}; dual quaternion skinning "
                    "needs rigid joints (use --method lbs)")
