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
    drawn = [part.drawn for part in model.parts] if extras.annotations else None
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
                    floor = shot_floor(shot, poser, cameras) if view.floor else None
                    renderer = make_renderer(model, view, floor)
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
