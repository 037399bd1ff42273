"""The frame loop: a shot (a model, a clip, a timeline and how to look at it) in, rendered
frames out, in order.

Data flows one way: times -> local poses (animation) -> world transforms (rig) -> posed
parts (posing) -> images (rendering). Sampling and forward kinematics run on batches of
frames; skinning runs once per frame, rendering once per frame and view.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from .animation import Timeline
from .annotations import (drawn_bounds, intrinsics, joints_visible, project, to_camera,
                          world_to_camera)
from .framing import frame_cameras, lowest_point
from .looks import View, make_renderer
from .model import Model
from .overlays import draw_skeleton
from .posing import Poser
from .rendering import YFOV, CameraPath, Renderer
from .rendering.floor import Floor

# The floor's radius, in camera distances: its fade ends past the picture's sides, and
# its near edge stays in front of the camera (which is 0.94 distances away horizontally).
FLOOR_RADIUS = 0.8


@dataclass(frozen=True)
class Extras:
    """What the frame loop computes besides each image, for a dataset: ``depth``, the
    camera-plane distance image; ``mask``, the silhouette (from the same pass);
    ``annotations``, the joints, whether each is visible, and the model's bounds."""

    depth: bool = False
    mask: bool = False
    annotations: bool = False

    @property
    def depth_pass(self) -> bool:
        """Whether the depth pass runs (the mask is read from it)."""
        return self.depth or self.mask


NO_EXTRAS = Extras()


@dataclass(frozen=True)
class Camera:
    """The pinhole camera a frame was drawn with.

    pose: (4, 4) camera-to-world, as OpenGL looks (down -z, y up); size: (width, height)
    of the image in pixels; yfov: the vertical field of view in radians. The OpenCV view
    of it (x right, y down, z forward; pixel (0, 0) is the image's top-left corner, so
    the top-left pixel's centre is (0.5, 0.5)) is what the annotations give:
    ``world_to_camera``, ``fx``, ``fy``, ``cx``, ``cy``, ``K``.
    """

    pose: np.ndarray
    size: tuple[int, int]
    yfov: float = YFOV

    @property
    def world_to_camera(self) -> np.ndarray:
        """(4, 4) OpenCV world-to-camera: [x, y, z, 1]_camera = M · [x, y, z, 1]_world."""
        return world_to_camera(self.pose)

    @property
    def intrinsics(self) -> tuple[float, float, float, float]:
        """(fx, fy, cx, cy) in pixels."""
        return intrinsics(self.size, self.yfov)

    @property
    def fx(self) -> float:
        return self.intrinsics[0]

    @property
    def fy(self) -> float:
        return self.intrinsics[1]

    @property
    def cx(self) -> float:
        return self.intrinsics[2]

    @property
    def cy(self) -> float:
        return self.intrinsics[3]

    @property
    def K(self) -> np.ndarray:  # noqa: N802  (the usual name of the intrinsic matrix)
        """(3, 3) the intrinsic matrix [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]."""
        fx, fy, cx, cy = self.intrinsics
        return np.array([[fx, 0.0, cx], [0.0, fy, cy], [0.0, 0.0, 1.0]])

    def to_camera(self, points: np.ndarray) -> np.ndarray:
        """(N, 3) world points -> (N, 3) OpenCV camera coordinates (z: the depth)."""
        return to_camera(points, self.world_to_camera)

    def project(self, points: np.ndarray) -> np.ndarray:
        """(N, 3) world points -> (N, 2) pixel coordinates (u right, v down); NaN for a
        point not in front of the camera."""
        return project(self.to_camera(points), self.size, self.yfov)


@dataclass(frozen=True)
class RenderInfo:
    """What every frame of one render shares: fps (a Fraction; frame k is shown at
    k / fps), frames: how many frames, views: how many views each frame is drawn in
    (``by_view``: given as ``views``, each view in a folder of its own when written),
    size: (width, height), model: the model's name, joint_names: the names of the
    joints the annotations list, in order, joint_parents: (J,) each joint's parent
    joint (-1 for a root)."""

    fps: Fraction
    frames: int
    views: int
    by_view: bool
    size: tuple[int, int]
    model: str
    joint_names: tuple[str, ...]
    joint_parents: tuple[int, ...]


@dataclass(frozen=True)
class Frame:
    """One frame of a render in one view.

    index: the frame number; view: which of the render's views (0 with one); time: the
    clip's time, in seconds; t: the walk parameter (a walk only, else None); image:
    (H, W, 3) uint8 RGB; camera: the ``Camera`` it was drawn with. When asked for,
    else None: depth: (H, W) float32 camera-plane distance of the model's surface at each
    pixel centre, in the model's units, 0 where there is none; mask: (H, W) bool, where
    the model covers the pixel's centre (exactly depth > 0); joints_world: (J, 3) the
    joints' world positions; joints_visible: (J,) bool, whether each joint is seen;
    bbox_world: (2, 3) min and max corner of the posed drawn vertices. info: what the
    render's frames share (``RenderInfo``).
    """

    index: int
    view: int
    time: float
    t: float | None
    image: np.ndarray
    camera: Camera
    depth: np.ndarray | None = None
    mask: np.ndarray | None = None
    joints_world: np.ndarray | None = None
    joints_visible: np.ndarray | None = None
    bbox_world: np.ndarray | None = None
    info: RenderInfo | None = None

    @property
    def joints_camera(self) -> np.ndarray | None:
        """(J, 3) the joints in OpenCV camera coordinates (z: the depth), or None."""
        return None if self.joints_world is None else self.camera.to_camera(self.joints_world)

    @property
    def joints_pixel(self) -> np.ndarray | None:
        """(J, 2) the joints' pixel coordinates (u, v), NaN for a joint behind the camera;
        or None."""
        return None if self.joints_world is None else self.camera.project(self.joints_world)


@dataclass(frozen=True)
class Shot:
    """What to render: ``clip`` (anything with ``sample`` and ``framing``, see
    ``.animation``) of ``model`` at the frames of ``timeline``, seen as ``view``;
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


def render_frames(shot: Shot, only=None, extras: Extras = NO_EXTRAS,
                  info: RenderInfo | None = None):
    """Yield the shot's Frames in order, each frame in every view before the next
    frame; ``only``: just these frame numbers; ``extras``: what to compute besides the
    images; ``info``: handed to every frame. Each frame is posed once for all its views."""
    model, view, timeline = shot.model, shot.view, shot.timeline
    poser = Poser(model, view.method, view.up)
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
                                  None if walk is None else float(walk[i]), image,
                                  Camera(camera_pose, view.size), info=info)
                    yield _with_extras(frame, renderer, extras, joints, bounds)
    finally:
        if renderer is not None:
            renderer.close()


def _with_extras(frame: Frame, renderer: Renderer, extras: Extras, joints, bounds) -> Frame:
    """The frame with the depth, mask and annotations that ``extras`` asks for, read from
    what the renderer drew last."""
    if extras == NO_EXTRAS:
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
