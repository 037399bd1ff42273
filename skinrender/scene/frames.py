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

from ..animation import Timeline
from ..frame import Camera, Frame, RenderInfo
from ..groundtruth.flow import PoseWindow
from ..looks import View, make_renderer
from ..model import Model
from ..posing import Poser
from ..rendering import CameraPath
from ..rendering.camera import YFOV
from ..rendering.floor import Floor
from .cast import Cast, Character
from .framing import cast_cameras, cast_lowest_point, frame_cameras, lowest_point
from .truth import SceneTruth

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
    format that marks the pixels where the flow is defined needs it); ``instances``, whose
    character each pixel shows (from the triangle pass); ``amodal``, each character's
    whole silhouette (a depth pass of it alone)."""

    depth: bool = False
    mask: bool = False
    annotations: bool = False
    flow: bool = False
    normals: bool = False
    parts: object = None
    instances: bool = False
    amodal: bool = False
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
    ``camera``: a CameraPath to use instead of framing the clip (or a scene's camera
    track, :class:`.scene.tracks.TrackCamera`); ``variation``: the run's random
    backgrounds and light (a :class:`..variation.run.RunVariation`). ``characters``: a
    scene's :class:`.scene.cast.Character` list (``model`` and ``clip`` are then the
    first one's), or None: the model and clip alone, a scene of one; ``set``: a
    scene's static environment, a Character drawn with them (no instance, no joints)."""

    model: Model
    clip: object
    timeline: Timeline
    view: View
    camera: object = None
    variation: object = None
    characters: tuple | None = None
    set: object = None

    def cast(self) -> Cast:
        """The characters posed together (a scene of one without ``characters``)."""
        characters = self.characters or (Character(self.model, self.clip),)
        return Cast(characters, self.view.method, self.view.up, self.set)

    def framed_camera(self, poser: Poser) -> CameraPath:
        """The camera of the first view."""
        return self.framed_cameras(poser)[0]

    def framed_cameras(self, poser: Poser | Cast) -> list[CameraPath]:
        """One camera per view: ``camera``, or framed to the characters from each
        direction (``poser``: the shot's Cast, or for a shot of one its Poser)."""
        if self.camera is not None:
            return [self.camera]
        if isinstance(poser, Poser):
            return frame_cameras([poser], self.clip, self.timeline,
                                 self.view.size[0] / self.view.size[1], self.view.orbit,
                                 self.view.directions)
        return cast_cameras(poser, self.timeline, self.view.size[0] / self.view.size[1],
                            self.view.orbit, self.view.directions)


def camera_at(camera, timeline: Timeline, k: int, phase: float) -> tuple[np.ndarray, float]:
    """(4, 4) pose and vertical field of view (radians) of ``camera`` at frame ``k``
    (its phase ``phase``): a CameraPath's, or a scene's camera track's."""
    if hasattr(camera, "frame_pose"):
        return camera.frame_pose(k), camera.frame_yfov(k)
    return camera.pose(phase), YFOV


def render_frames(shot: Shot, only=None, extras: Extras = NO_EXTRAS,
                  info: RenderInfo | None = None):
    """Yield the shot's Frames in order, each frame in every view before the next
    frame; ``only``: just these frame numbers; ``extras``: what to compute besides the
    images; ``info``: handed to every frame. Each frame is posed once for all its views
    (and, for flow, its neighbours in the timeline once more). Every render goes this
    way: a scene's characters (and its set) are drawn together, a single model is a
    scene of one."""
    view, timeline = shot.view, shot.timeline
    cast = shot.cast()
    cameras = shot.framed_cameras(cast)
    numbers = range(timeline.frames) if only is None else only
    if not len(numbers):
        return
    renderer = truth = None
    parameters = getattr(shot.clip, "parameters", None) if cast.single else None  # walk t
    window = PoseWindow.of_cast(cast, timeline) if extras.flow else None
    looks = SceneTruth(cast, extras, view.skeleton)
    try:
        for chunk in timeline.chunks(numbers):
            times = timeline.times(chunk)
            state = cast.sample(times)
            phases = timeline.phases(chunk)
            walk = None if parameters is None else parameters(times)
            for i in range(len(chunk)):
                k = int(chunk[i])
                # With flow, the window poses each frame once: as the last one's
                # neighbour, then as this one (the same vertices as the batch's).
                parts = cast.posed(state, i) if window is None else window.posed(k)
                if renderer is None:
                    floor = shot_floor(shot, cast, cameras) \
                        if view.floor and cast.set is None else None
                    renderer = make_renderer(cast.draw_models(), view, floor,
                                             shadows=cast.set is not None)
                    truth = ground_truth(cast, renderer, extras)
                posed = looks.pose(state, i, parts)
                for v, camera in enumerate(cameras):
                    camera_pose, yfov = camera_at(camera, timeline, k, phases[i])
                    varied = vary(renderer, shot.variation, k, v, camera_pose, camera)
                    renderer.set_camera(camera_pose, yfov)
                    started = []
                    begin = None if truth is None else \
                        (lambda: started.append(_truth_start(truth, parts, window, camera, k)))
                    image = renderer.render(parts, begin)
                    drawn_camera = Camera(camera_pose, view.size, yfov)
                    image = looks.overlay(image, posed, drawn_camera)
                    frame = Frame(k, v, float(times[i]),
                                  None if walk is None else float(walk[i]), image,
                                  drawn_camera, variation=varied, info=info)
                    frame = looks.read(frame, renderer, posed)
                    if truth is not None:
                        frame = _with_truth(frame, truth.finish(started[0]))
                    yield frame
    finally:
        if renderer is not None:
            renderer.close()


def ground_truth(cast: Cast, renderer, extras: Extras):
    """What computes the frames' flow, normals and parts from the renderer's triangle
    pass (:class:`.groundtruth.files.GroundTruth`), or None when none is asked for."""
    if not extras.ground_truth:
        return None
    from ..groundtruth.files import GroundTruth

    return GroundTruth(cast.draw_models(), renderer, flow=extras.flow,
                       normals=extras.normals, parts=extras.parts, covered=extras.covered)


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
    from ..variation.records import frame_variation

    return frame_variation(camera_pose, camera.centre,
                           None if file is None else variation.backgrounds.name(file),
                           lighting)


def _truth_start(truth, parts, window, camera, k: int):
    """Frame ``k``'s surface pass begun, for its flow (the neighbour frames of the view
    from ``window``), normals and parts: drawn from the frame's upload before the colour
    pass, which a CPU rasterizer then draws while the colour pass is set up; read by
    ``truth.finish``."""
    previous = following = None
    if window is not None:
        previous = (window.posed(k - 1), window.camera(camera, k - 1))
        following = (window.posed(k + 1), window.camera(camera, k + 1))
    return truth.start(parts, previous, following)


def _with_truth(frame: Frame, computed) -> Frame:
    """The frame with its ground truth (a :class:`..groundtruth.files.FrameTruth`)."""
    return dataclasses.replace(frame, flow_forward=computed.flow_forward,
                               flow_backward=computed.flow_backward,
                               normals=computed.normals, parts=computed.parts,
                               covered=computed.covered)


def shot_floor(shot: Shot, cast: Cast | Poser, cameras: list) -> Floor:
    """The floor at the lowest point that any frame of the shot reaches (so that no
    character ever sinks into it), under the cameras' centre, wide enough for every
    view (``cast``: the shot's Cast, or for a shot of one its Poser)."""
    height = lowest_point(cast, shot.clip, shot.timeline) if isinstance(cast, Poser) \
        else cast_lowest_point(cast, shot.timeline)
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
