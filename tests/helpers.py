"""Shortcuts for tests of one-part models (the homework folders): a model's arrays, and
skinning or rendering given joint rotations, all through the public pipeline."""

from __future__ import annotations

import numpy as np

from skinrender.animation import LocalPose, Still, Timeline
from skinrender.scene.frames import Shot, render_still
from skinrender.looks import ALL_JOINTS, View
from skinrender.posing import Poser


def mesh(model):
    """The single part of a folder model."""
    assert len(model.parts) == 1
    return model.parts[0]


def dense_weights(model) -> np.ndarray:
    """(V, J) weights of a folder model's mesh."""
    return model.joint_weights(mesh(model))


class Skinner:
    """Skin a folder model at (J, 4) joint rotations (the homework's key-pose form)."""

    def __init__(self, model, method: str = "lbs"):
        self.model = model
        self.poser = Poser(model, method)

    def world(self, rotations) -> np.ndarray:
        """(J, 4) or (F, J, 4) rotations -> (J, 4, 4) or (F, J, 4, 4) joint transforms."""
        rotations = np.asarray(rotations, dtype=np.float64)
        world = self.poser.world(LocalPose.of_rotations(self.model.skeleton, rotations))
        return world[0] if rotations.ndim == 2 else world

    def skin(self, rotations) -> tuple[np.ndarray, np.ndarray]:
        """(J, 4) rotations -> posed (V, 3) vertices and normals of the mesh."""
        pose = LocalPose.of_rotations(self.model.skeleton, rotations)
        posed = self.poser.pose_frame(self.poser.world(pose), pose, 0)[0]
        return posed.vertices, posed.normals

    def joint_positions(self, rotations) -> np.ndarray:
        return self.world(rotations)[..., :3, 3]


def walk_framed(model, rotations) -> Still:
    """A still of (J, 4) rotations framed like the walk (every key pose in view)."""
    walk = next((c for c in model.clips if c.name == "walk"), None)
    framing = None if walk is None else (walk, Timeline.walk(walk, 1))
    return Still(LocalPose.of_rotations(model.skeleton, rotations), framing)


def still(model, rotations, size, backend: str = "osmesa", method: str = "lbs",
          orbit: bool = False, skeleton: bool = False, weights=None,
          **look) -> np.ndarray:
    """(J, 4) rotations rendered as ``pose`` renders them: one (H, W, 3) uint8 image.
    weights: None, "all" or a joint index (the weights view); look: View's material,
    floor and ssaa."""
    view = View(size=size, backend=backend, method=method, orbit=orbit, skeleton=skeleton,
                weights=ALL_JOINTS if weights == "all" else weights, **look)
    return render_still(Shot(model, walk_framed(model, rotations), Timeline.still(), view))


def with_mesh(model, **changes):
    """The folder model with its mesh part changed (dataclasses.replace on the part)."""
    import dataclasses

    return dataclasses.replace(model, parts=(dataclasses.replace(mesh(model), **changes),))


def chain_transforms(parents, offsets, rest, rotations) -> np.ndarray:
    """F(j) A(j)^-1 of a homework joint chain at (..., J, 4) rotations: (..., J, 3, 4)."""
    from skinrender.model import Skin
    from skinrender.rig import forward_kinematics, skinning_transforms

    skin = Skin(joints=np.arange(len(parents)),
                inverse_bind=np.linalg.inv(forward_kinematics(parents, offsets, rest)))
    return skinning_transforms(forward_kinematics(parents, offsets, rotations), skin)


def walk_camera(model, size, method: str = "lbs", orbit: bool = False):
    """The CameraPath that walk and pose use for a folder model."""
    from skinrender.scene.framing import frame_camera

    walk = next(c for c in model.clips if c.name == "walk")
    return frame_camera([Poser(model, method)], walk, Timeline.walk(walk, 1), size[0] / size[1],
                        orbit)


def walk_rotations(model, frames: int, cycles: float = 1.0) -> np.ndarray:
    """(N, J, 4) the walk's joint rotations, frame by frame."""
    from skinrender.animation import blend_pose, walk_parameters

    return blend_pose(model.key_poses, walk_parameters(frames, cycles))
