"""The frame loop: a shot (a model, a clip, a timeline and how to look at it) in, rendered
frames out, in order.

Data flows one way: times -> local poses (animation) -> world transforms (rig) -> posed
parts (posing) -> images (rendering). Sampling and forward kinematics run on batches of
frames; skinning and rendering run per frame.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .animation import Timeline
from .framing import frame_camera, lowest_point
from .model import GREY, Model
from .overlays import draw_skeleton, heat_colours, weight_colours
from .posing import Poser
from .rendering import CameraPath, DrawPart, Renderer, homework_part, srgb_to_linear
from .rendering.floor import Floor
from .rendering.lights import HEADLIGHT, THREE_POINT, Lighting
from .rendering.parts import WHITE

ALL_JOINTS = "all"
MATERIALS = ("model", "grey")
# The floor's radius, in camera distances: its fade ends past the picture's sides, and
# its near edge stays in front of the camera (which is 0.94 distances away horizontally).
FLOOR_RADIUS = 0.8


@dataclass(frozen=True)
class View:
    """How to look at a model.

    size: (width, height); backend: auto, egl or osmesa; method: lbs or dqs; orbit: the
    orbit camera instead of the fixed view; skeleton: draw the joints over the image;
    weights: None, ALL_JOINTS (every joint's colour) or a joint index (its heat map);
    material: "model" (its own colours or glTF materials) or "grey" (the homework's);
    floor: a floor under the lowest point of the shot, with the key light's shadow;
    ssaa: supersampling factor (1: off; 2, 3: drawn at that many times the size).
    """

    size: tuple[int, int]
    backend: str = "auto"
    method: str = "lbs"
    orbit: bool = False
    skeleton: bool = False
    weights: str | int | None = None
    material: str = "model"
    floor: bool = False
    ssaa: int = 1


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
        if self.camera is not None:
            return self.camera
        return frame_camera([poser], self.clip, self.timeline,
                            self.view.size[0] / self.view.size[1], self.view.orbit)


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


def render_frames(shot: Shot, only=None):
    """Yield the shot's (H, W, 3) uint8 frames in order; ``only``: just these frame numbers."""
    model, view, timeline = shot.model, shot.view, shot.timeline
    poser = Poser(model, view.method)
    camera = shot.framed_camera(poser)
    numbers = range(timeline.frames) if only is None else only
    if not len(numbers):
        return
    renderer = None
    joint_parents = model.joint_parents
    try:
        for chunk in timeline.chunks(numbers):
            pose = shot.clip.sample(model.skeleton, timeline.times(chunk))
            world = poser.world(pose)
            phases = timeline.phases(chunk)
            for i in range(len(chunk)):
                parts = poser.pose_frame(world, pose, i)
                if renderer is None:
                    renderer = make_renderer(shot, poser, camera)
                camera_pose = camera.pose(phases[i])
                renderer.set_camera(camera_pose)
                frame = renderer.render(parts)
                if view.skeleton:
                    frame = draw_skeleton(frame, poser.joint_positions(world[i]), joint_parents,
                                          camera_pose)
                yield frame
    finally:
        if renderer is not None:
            renderer.close()


def make_renderer(shot: Shot, poser: Poser, camera: CameraPath) -> Renderer:
    """The shot's renderer: its parts, lights, floor and supersampling."""
    view = shot.view
    parts = draw_parts(shot.model, view)
    floor = shot_floor(shot, poser, camera) if view.floor else None
    return Renderer(parts, view.size, view.backend, ssaa=view.ssaa,
                    lighting=lighting(parts, view), floor=floor)


def shot_floor(shot: Shot, poser: Poser, camera: CameraPath) -> Floor:
    """The floor at the lowest point that any frame of the shot reaches (so that the
    model never sinks into it), under the camera's centre."""
    height = lowest_point(poser, shot.clip, shot.timeline)
    centre = np.array([camera.centre[0], height, camera.centre[2]])
    return Floor(centre, FLOOR_RADIUS * camera.distance)


def in_colour(part: DrawPart) -> bool:
    """Whether a part is drawn in colours of its own rather than the homework's grey:
    vertex colours, a texture or another base colour."""
    return (part.colors is not None or part.material.texture is not None
            or tuple(part.material.base_color[:3]) != tuple(GREY.base_color[:3]))


def lighting(parts: list[DrawPart], view: View) -> Lighting:
    """The three-point rig with the floor or where a part is drawn in colours of its own;
    the homework's headlight for the homework's grey and the weights view."""
    if view.floor:
        return THREE_POINT
    if view.weights is not None or not any(in_colour(part) for part in parts):
        return HEADLIGHT
    return THREE_POINT


def draw_parts(model: Model, view: View) -> list[DrawPart]:
    """How each part is drawn: a folder's mesh in the homework's grey, or white under its
    own vertex colours; a glTF part with its material, UVs and vertex colours (back faces
    culled unless double-sided); in the weights view, white under the weight colours;
    with material "grey", every part in the homework's grey."""
    drawn = []
    grey = view.material == "grey"
    for part, colours in zip(model.parts, part_colours(model, view.weights)):
        if model.kind == "folder":
            own = None if grey else part.colors
            drawn.append(homework_part(part.faces, part.vertices, colours, linear=own))
            continue
        material, texcoords, vertex_colours = part.material, None, part.colors
        if colours is not None:
            material = dataclasses.replace(WHITE, double_sided=part.material.double_sided)
            vertex_colours = np.hstack([srgb_to_linear(colours), np.ones((len(colours), 1))])
        elif grey:
            material = dataclasses.replace(GREY, double_sided=part.material.double_sided)
            vertex_colours = None
        elif material.texture is not None:
            texcoords = part.texcoords[material.texcoord]
        drawn.append(DrawPart(faces=part.faces, material=material, texcoords=texcoords,
                              colors=vertex_colours, flat=part.normals is None,
                              cull=not material.double_sided))
    return drawn


def render_still(shot: Shot) -> np.ndarray:
    """The first frame of a shot: one (H, W, 3) uint8 image."""
    frames = render_frames(shot, only=[0])
    try:
        return next(frames)
    finally:
        frames.close()
