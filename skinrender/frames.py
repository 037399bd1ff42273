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
from .annotations import drawn_bounds, joints_visible
from .frame import Camera, Frame, RenderInfo
from .framing import frame_cameras, lowest_point
from .looks import View, make_renderer
from .model import Model
from .overlays import draw_skeleton
from .posing import Poser
from .rendering import CameraPath, Renderer
from .rendering.floor import Floor

# The floor's radius, in camera distances: its fade ends past the picture's sides, and
# its near edge stays in front of the camera (which is 0.94 distances away horizontally).
FLOOR_RADIUS = 0.8


@dataclass(frozen=True)
class Extras:
    """What the frame loop computes besides each image, for a dataset: ``depth``, the
    camera-plane distance image; ``mask``, the silhouette (from the same pass);
    ``annotations``, the joints, whether each is visible, and the model's bounds;
    ``flow`` (forward and backward), ``normals`` and ``parts`` (a
    :class:`..groundtruth.parts.PartLabels`, or None), from the triangle pass
    (:mod:`.groundtruth`); ``covered``, where the surface pass saw the model (a flow file
    format that marks the pixels where the flow is defined needs it)."""

    depth: bool = False
    mask: bool = False
    annotations: bool = False
    flow: bool = False
    normals: bool = False
    parts: object = None
    covered: bool = False

    @property
    def ground_truth(self) -> bool:
        return self.flow or self.normals or self.parts is not None

    @property
    def depth_pass(self) -> bool:
        """Whether the depth pass runs (the mask is read from it)."""
        return self.depth or self.mask


NO_EXTRAS = Extras()


@dataclass(frozen=True)
class Shot:
    """What to render: ``clip`` (anything with ``sample`` and ``framing``, see
    ``.animation``) of ``model`` at the frames of ``timeline``, seen as ``view``;
    ``camera``: a CameraPath to use instead of framing the clip; ``variation``: the
    run's random backgrounds and light (a :class:`..variation.run.RunVariation`)."""

    model: Model
    clip: object
    timeline: Timeline
    view: View
    camera: CameraPath | None = None
    variation: object = None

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


def render_frames(shot: Shot, only=None, extras: Extras = NO_EXTRAS,
                  info: RenderInfo | None = None):
    """Yield the shot's Frames in order, each frame in every view before the next
    frame; ``only``: just these frame numbers; ``extras``: what to compute besides the
    images; ``info``: handed to every frame. Each frame is posed once for all its views
    (and, for flow, its neighbours in the timeline once more)."""
    model, view, timeline = shot.model, shot.view, shot.timeline
    poser = Poser(model, view.method, view.up)
    cameras = shot.framed_cameras(poser)
    numbers = range(timeline.frames) if only is None else only
    if not len(numbers):
        return
    renderer = truth = None
    joint_parents = model.joint_parents
    parameters = getattr(shot.clip, "parameters", None)      # the walk's t
    drawn = [part.drawn for part in model.parts] if extras.annotations else None
    window = None
    if extras.flow:
        from .groundtruth.flow import PoseWindow

        window = PoseWindow(poser, shot.clip, timeline)
    try:
        for chunk in timeline.chunks(numbers):
            times = timeline.times(chunk)
            pose = shot.clip.sample(model.skeleton, times)
            world = poser.world(pose)
            phases = timeline.phases(chunk)
            walk = None if parameters is None else parameters(times)
            for i in range(len(chunk)):
                k = int(chunk[i])
                # With flow, the window poses each frame once: as the last one's
                # neighbour, then as this one (the same vertices as the batch's).
                parts = poser.pose_frame(world, pose, i) if window is None else window.posed(k)
                if renderer is None:
                    floor = shot_floor(shot, poser, cameras) if view.floor else None
                    renderer = make_renderer(model, view, floor)
                    truth = ground_truth(model, renderer, extras)
                joints = poser.joint_positions(world[i]) \
                    if view.skeleton or extras.annotations else None
                bounds = drawn_bounds(parts, drawn) if extras.annotations else None
                for v, camera in enumerate(cameras):
                    camera_pose = camera.pose(phases[i])
                    varied = vary(renderer, shot.variation, k, v, camera_pose, camera)
                    renderer.set_camera(camera_pose)
                    image = renderer.render(parts)
                    if view.skeleton:
                        image = draw_skeleton(image, joints, joint_parents, camera_pose)
                    frame = Frame(k, v, float(times[i]),
                                  None if walk is None else float(walk[i]), image,
                                  Camera(camera_pose, view.size), variation=varied, info=info)
                    frame = _with_extras(frame, renderer, extras, joints, bounds)
                    if truth is not None:
                        frame = _with_truth(frame, truth, parts, window, camera)
                    yield frame
    finally:
        if renderer is not None:
            renderer.close()


def _with_extras(frame: Frame, renderer: Renderer, extras: Extras, joints, bounds) -> Frame:
    """The frame with the depth, mask and annotations that ``extras`` asks for, read from
    what the renderer drew last."""
    if not (extras.depth_pass or extras.annotations):
        return frame
    depth = renderer.depth() if extras.depth_pass else None
    visible = None
    if extras.annotations:
        camera_points = frame.camera.to_camera(joints)
        visible = joints_visible(camera_points, renderer.depth(back=True))
    return dataclasses.replace(
        frame, depth=depth if extras.depth else None,
        mask=None if not extras.mask else depth > 0,
        joints_world=joints if extras.annotations else None, joints_visible=visible,
        bbox_world=bounds)


def ground_truth(model, renderer, extras: Extras):
    """What computes the frames' flow, normals and parts from the renderer's triangle
    pass (:class:`.groundtruth.files.GroundTruth`), or None when none is asked for."""
    if not extras.ground_truth:
        return None
    from .groundtruth.files import GroundTruth

    return GroundTruth(model, renderer, flow=extras.flow, normals=extras.normals,
                       parts=extras.parts, covered=extras.covered)


def vary(renderer, variation, frame: int, view: int, camera_pose, camera) -> dict | None:
    """Set the background and the key light of frame ``frame`` in view ``view`` of a run
    that draws them at random; returns the annotations' record of them (None without
    variation)."""
    if variation is None:
        return None
    if not hasattr(renderer, "base_lighting"):
        renderer.base_lighting = renderer.lighting      # the rig the variation turns
    lighting = variation.lighting(renderer.base_lighting, view)
    if variation.light:
        renderer.set_lighting(lighting)
    file = variation.background(frame, view)
    renderer.set_background(None if file is None else
                            variation.backgrounds.image(file, renderer.render_size))
    if not variation.record:
        return None
    from .variation.records import frame_variation

    return frame_variation(camera_pose, camera.centre,
                           None if file is None else variation.backgrounds.name(file),
                           lighting)


def _with_truth(frame: Frame, truth, parts, window, camera) -> Frame:
    """The frame with its flow (the neighbour frames of the view from ``window``),
    normals and parts, from the triangle pass of what the renderer drew last."""
    previous = following = None
    if window is not None:
        previous = (window.posed(frame.index - 1), window.camera(camera, frame.index - 1))
        following = (window.posed(frame.index + 1), window.camera(camera, frame.index + 1))
    computed = truth.compute(parts, frame.camera.pose, previous, following)
    return dataclasses.replace(frame, flow_forward=computed.flow_forward,
                               flow_backward=computed.flow_backward,
                               normals=computed.normals, parts=computed.parts,
                               covered=computed.covered)


def shot_floor(shot: Shot, poser: Poser, cameras: list[CameraPath]) -> Floor:
    """The floor at the lowest point that any frame of the shot reaches (so that the
    model never sinks into it), under the cameras' centre, wide enough for every view."""
    height = lowest_point(poser, shot.clip, shot.timeline)
    centre = cameras[0].centre
    return Floor(np.array([centre[0], height, centre[2]]),
                 FLOOR_RADIUS * max(camera.distance for camera in cameras))


def render_still(shot: Shot) -> np.ndarray:
    """The first frame of a shot (in its first view): one (H, W, 3) uint8 image."""
    frames = render_frames(shot, only=[0])
    try:
        return next(frames).image
    finally:
        frames.close()
