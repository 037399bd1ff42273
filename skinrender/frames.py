"""The frame loop: a shot (a model, a clip, a timeline and how to look at it) in, rendered
frames out, in order.

Data flows one way: times -> local poses (animation) -> world transforms (rig) -> posed
parts (posing) -> images (rendering). Sampling and forward kinematics run on batches of
frames; skinning runs once per frame, rendering once per frame and view.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .animation import Timeline
from .annotations import drawn_bounds, joints_visible, to_camera, world_to_camera
from .framing import frame_cameras
from .model import Model
from .overlays import draw_skeleton, heat_colours, weight_colours
from .posing import Poser
from .rendering import CameraPath, DrawPart, Renderer, homework_part, srgb_to_linear
from .rendering.parts import WHITE

ALL_JOINTS = "all"


@dataclass(frozen=True)
class View:
    """How to look at a model.

    size: (width, height); backend: auto, egl or osmesa; method: lbs or dqs; orbit: the
    orbit camera instead of the fixed view; skeleton: draw the joints over the image;
    weights: None, ALL_JOINTS (every joint's colour) or a joint index (its heat map);
    directions: the views, each a unit (x, y, z) from the model's centre towards the
    camera, rendered one after the other for every frame; none: the homework's view.
    """

    size: tuple[int, int]
    backend: str = "auto"
    method: str = "lbs"
    orbit: bool = False
    skeleton: bool = False
    weights: str | int | None = None
    directions: tuple[tuple[float, float, float], ...] = ()

    @property
    def count(self) -> int:
        """How many views each frame is rendered in."""
        return max(1, len(self.directions))


@dataclass(frozen=True)
class Extras:
    """What the frame loop computes besides each image, for a dataset: ``depth``, the
    camera-plane distance image; ``annotations``, the joints, whether each is visible, and
    the model's bounds."""

    depth: bool = False
    annotations: bool = False


NO_EXTRAS = Extras()


@dataclass(frozen=True)
class Frame:
    """One frame of a shot in one view.

    index: the frame number; view: which of the shot's views (0 with one); time: the
    clip's time, in seconds; t: the walk parameter (a walk clip only, else None); image:
    (H, W, 3) uint8; camera: (4, 4) the camera-to-world pose it was drawn from (looking
    down -z, y up). What :class:`Extras` asked for, else None: depth: (H, W) float32 the
    camera-plane distance of the model's surface at each pixel centre, in scene units, 0
    where there is none; joints: (J, 3) the joints' world positions; visible: (J,) bool;
    bounds: (2, 3) min and max corner of the drawn vertices.
    """

    index: int
    view: int
    time: float
    t: float | None
    image: np.ndarray
    camera: np.ndarray
    depth: np.ndarray | None = None
    joints: np.ndarray | None = None
    visible: np.ndarray | None = None
    bounds: np.ndarray | None = None


@dataclass(frozen=True)
class Shot:
    """What to render: ``clip`` (anything with ``sample`` and ``framing``, see
    :mod:`.animation`) of ``model`` at the frames of ``timeline``, seen as ``view``;
    ``camera``: a CameraPath to use instead of framing the clip."""

    model: Model
    clip: object
    timeline: Timeline
    view: View
    camera: CameraPath | None = None

    def framed_camera(self, poser: Poser) -> CameraPath:
        """The camera of the first view."""
        return self.framed_cameras(poser)[0]

    def framed_cameras(self, poser: Poser) -> list[CameraPath]:
        """One camera per view: ``camera``, or framed to the clip from each direction."""
        if self.camera is not None:
            return [self.camera]
        return frame_cameras([poser], self.clip, self.timeline,
                             self.view.size[0] / self.view.size[1], self.view.orbit,
                             self.view.directions)


def part_colours(model: Model, weights) -> list[np.ndarray | None]:
    """Per part, (V, 3) sRGB colours of the weights view, or None without it."""
    if weights is None:
        return [None] * len(model.parts)
    colours = []
    for part in model.parts:
        dense = model.joint_weights(part)
        colours.append(weight_colours(dense) if weights == ALL_JOINTS
                       else heat_colours(dense[:, int(weights)]))
    return colours


def render_frames(shot: Shot, only=None, extras: Extras = NO_EXTRAS):
    """Yield the shot's :class:`Frame` s in order, each frame in every view before the next
    frame; ``only``: just these frame numbers; ``extras``: what to compute besides the
    images. Each frame is posed once for all its views."""
    model, view, timeline = shot.model, shot.view, shot.timeline
    poser = Poser(model, view.method)
    cameras = shot.framed_cameras(poser)
    numbers = range(timeline.frames) if only is None else only
    if not len(numbers):
        return
    renderer = None
    joint_parents = model.joint_parents
    parameters = getattr(shot.clip, "parameters", None)      # the walk's t
    drawn = [np.unique(part.faces) for part in model.parts] if extras.annotations else None
    try:
        for chunk in timeline.chunks(numbers):
            times = timeline.times(chunk)
            pose = shot.clip.sample(model.skeleton, times)
            world = poser.world(pose)
            phases = timeline.phases(chunk)
            walk = None if parameters is None else parameters(times)
            for i in range(len(chunk)):
                parts = poser.pose_frame(world, pose, i)
                if renderer is None:
                    renderer = Renderer(draw_parts(model, view), view.size, view.backend)
                joints = poser.joint_positions(world[i]) \
                    if view.skeleton or extras.annotations else None
                bounds = drawn_bounds(parts, drawn) if extras.annotations else None
                for v, camera in enumerate(cameras):
                    camera_pose = camera.pose(phases[i])
                    renderer.set_camera(camera_pose)
                    image = renderer.render(parts)
                    if view.skeleton:
                        image = draw_skeleton(image, joints, joint_parents, camera_pose)
                    frame = Frame(int(chunk[i]), v, float(times[i]),
                                  None if walk is None else float(walk[i]), image, camera_pose)
                    yield _with_extras(frame, renderer, extras, joints, bounds)
    finally:
        if renderer is not None:
            renderer.close()


def _with_extras(frame: Frame, renderer: Renderer, extras: Extras, joints, bounds) -> Frame:
    """The frame with the depth and annotations that ``extras`` asks for, read from what
    the renderer drew last."""
    if extras == NO_EXTRAS:
        return frame
    depth = renderer.depth() if extras.depth else None
    visible = None
    if extras.annotations:
        camera_points = to_camera(joints, world_to_camera(frame.camera))
        visible = joints_visible(camera_points, renderer.depth(back=True))
    return dataclasses.replace(frame, depth=depth, joints=joints if extras.annotations else None,
                               visible=visible, bounds=bounds)


def draw_parts(model: Model, view: View) -> list[DrawPart]:
    """How each part is drawn: a folder's mesh in the homework's grey; a glTF part with its
    material, UVs and vertex colours (back faces culled unless double-sided); in the
    weights view, white under the weight colours."""
    drawn = []
    for part, colours in zip(model.parts, part_colours(model, view.weights)):
        if model.kind == "folder":
            drawn.append(homework_part(part.faces, part.vertices, colours))
            continue
        material, texcoords, vertex_colours = part.material, None, part.colors
        if colours is not None:
            material = dataclasses.replace(WHITE, double_sided=part.material.double_sided)
            vertex_colours = np.hstack([srgb_to_linear(colours), np.ones((len(colours), 1))])
        elif material.texture is not None:
            texcoords = part.texcoords[material.texcoord]
        drawn.append(DrawPart(faces=part.faces, material=material, texcoords=texcoords,
                              colors=vertex_colours, flat=part.normals is None,
                              cull=not material.double_sided))
    return drawn


def render_still(shot: Shot) -> np.ndarray:
    """The first frame of a shot (in its first view): one (H, W, 3) uint8 image."""
    frames = render_frames(shot, only=[0])
    try:
        return next(frames).image
    finally:
        frames.close()
