"""The stages joined up: a model's poses to skinned meshes to rendered frames.

Data flows one way: rotations (animation) -> transforms (rig) -> vertices (skinning)
-> images (rendering) -> files (output).
"""

from __future__ import annotations

import numpy as np

from .animation import blend_pose, walk_parameters, walk_phases
from .dual_quaternions import DualQuaternionBlend
from .model import Model
from .overlays import draw_skeleton
from .rendering import CameraPath, Renderer
from .rig import Rig
from .skinning import Influences, LinearBlend, vertex_normals

# Each is made once per mesh from rest (V, 3) vertices and normals, Influences and the
# joint count, then called per frame with (J, 3, 4) transforms.
SKINNING_METHODS = {"lbs": LinearBlend, "dqs": DualQuaternionBlend}


class Skinner:
    """Skins one model: local joint rotations in, posed vertices and normals out.

    method: "lbs" (linear blend skinning) or "dqs" (dual quaternion skinning).
    """

    def __init__(self, model: Model, method: str = "lbs"):
        if method not in SKINNING_METHODS:
            raise ValueError(f"unknown skinning method {method!r}")
        self.model = model
        self.method = method
        self.rig = Rig.from_model(model)
        self.influences = Influences.from_dense(model.weights)
        self.rest_normals = vertex_normals(model.vertices, model.faces)
        self.blend = SKINNING_METHODS[method](model.vertices, self.rest_normals,
                                              self.influences, model.joint_count)

    def skin(self, rotations: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(J, 4) local rotations -> posed (V, 3) vertices and (V, 3) normals."""
        return self.blend(self.rig.skinning_transforms(rotations))


def framing_points(model: Model, skinner: Skinner) -> np.ndarray:
    """(N, 3) the drawn vertices in every key pose, so the whole animation stays in frame."""
    used = np.unique(model.faces)
    points = [skinner.skin(pose)[0][used] for pose in model.poses]
    return np.concatenate(points)


def rest_centre(model: Model) -> np.ndarray:
    """(3,) centre of the rest pose's bounding box (of the vertices faces use)."""
    used = model.vertices[np.unique(model.faces)]
    return 0.5 * (used.min(axis=0) + used.max(axis=0))


def make_camera(model: Model, skinner: Skinner, size: tuple[int, int],
                orbit: bool = False) -> CameraPath:
    return CameraPath.framing(framing_points(model, skinner), rest_centre(model),
                              aspect=size[0] / size[1], orbit=orbit)


def walk_rotations(model: Model, frames: int, cycles: float = 1.0) -> np.ndarray:
    """(N, J, 4) each frame's local rotations along the walk cycle."""
    return blend_pose(model.poses, walk_parameters(frames, cycles))


def skeleton_overlay(image: np.ndarray, skinner: Skinner, rotations: np.ndarray,
                     camera_pose: np.ndarray) -> np.ndarray:
    """(H, W, 3) image with the skeleton at (J, 4) rotations drawn over it."""
    return draw_skeleton(image, skinner.rig.joint_positions(rotations), skinner.rig.parents,
                         camera_pose)


def render_walk(model: Model, writer, frames: int, cycles: float, size: tuple[int, int],
                backend: str = "auto", orbit: bool = False, progress=None,
                method: str = "lbs", skeleton: bool = False,
                colors: np.ndarray | None = None, jobs: int = 1) -> None:
    """Render every frame of the walk into ``writer`` (its append(frame) method).

    ``progress``, if given, is called with 1 after each frame. method: "lbs" or "dqs";
    skeleton: draw the skeleton over each frame; colors: (V, 3) vertex colours in [0, 1]
    (the weights view) instead of the grey material. ``jobs`` > 1 renders in that many
    worker processes (see :mod:`.parallel`), with the same frames.
    """
    view = dict(orbit=orbit, method=method, skeleton=skeleton, colors=colors)
    if jobs > 1:
        from .parallel import render_walk_parallel

        return render_walk_parallel(model, writer, frames, cycles, size, backend, jobs,
                                    progress, view)
    for frame in walk_frames(model, frames, cycles, size, backend, **view):
        writer.append(frame)
        if progress is not None:
            progress(1)


def walk_frames(model: Model, frames: int, cycles: float, size: tuple[int, int],
                backend: str = "auto", orbit: bool = False, method: str = "lbs",
                skeleton: bool = False, colors: np.ndarray | None = None, only=None):
    """Yield the walk's (H, W, 3) uint8 frames in order; ``only``: just these frame numbers.

    The view options are render_walk's.
    """
    skinner = Skinner(model, method)
    camera = make_camera(model, skinner, size, orbit=orbit)
    rotations = walk_rotations(model, frames, cycles)
    phases = walk_phases(frames, cycles)
    numbers = range(frames) if only is None else only
    if not len(numbers):
        return
    vertices, normals = skinner.skin(rotations[numbers[0]])
    with Renderer(model.faces, vertices, normals, size, backend, colors=colors) as renderer:
        for i, k in enumerate(numbers):
            if i:
                vertices, normals = skinner.skin(rotations[k])
            camera_pose = camera.pose(phases[k])
            renderer.set_camera(camera_pose)
            frame = renderer.render(vertices, normals)
            if skeleton:
                frame = skeleton_overlay(frame, skinner, rotations[k], camera_pose)
            yield frame


def render_still(model: Model, rotations: np.ndarray, size: tuple[int, int],
                 backend: str = "auto", method: str = "lbs", orbit: bool = False,
                 skeleton: bool = False, colors: np.ndarray | None = None) -> np.ndarray:
    """(J, 4) rotations -> one (H, W, 3) uint8 image from the fixed camera (or the orbit's
    first view); method, skeleton and colors as for render_walk."""
    skinner = Skinner(model, method)
    camera = make_camera(model, skinner, size, orbit=orbit)
    camera_pose = camera.pose()
    vertices, normals = skinner.skin(rotations)
    with Renderer(model.faces, vertices, normals, size, backend, colors=colors) as renderer:
        renderer.set_camera(camera_pose)
        image = renderer.render()
    return skeleton_overlay(image, skinner, rotations, camera_pose) if skeleton else image
