"""``skinrender.render``: a model's animation (or one still) as an iterator of frames.

The options are checked first (``.options``, no model needed), then what they name in
the model (a clip, a joint, a key pose); the frames are drawn only when iterated, by one
renderer and OpenGL context that lives as long as the iterator (or by ``jobs`` worker
processes), and released when it ends or is closed.
"""

from __future__ import annotations

import os
from fractions import Fraction

from .motion import options_motion
from .options import RenderOptions
from .shots import part_labels, shot_for

TYPE_CHECKING = False
if TYPE_CHECKING:     # the annotations' names, for type checkers
    from ..model import Model



class Render:
    """The frames of one render, in order (each frame in every view before the next
    frame): an iterator of ``skinrender.Frame``.

    Attributes: ``model``; ``options`` (the checked ``.RenderOptions``); ``info``
    (what every frame shares: fps, the frame and view counts, size, joint names); and
    ``fps``, ``size``, ``frames``, ``views`` from it. ``len()`` is the number of frames
    it yields (frames x views). The renderer starts at the first frame and is released at
    the last one, on ``close``, or when a ``with`` block ends.
    """

    def __init__(self, model, options: RenderOptions, loader=None):
        import dataclasses

        from ..scene.frames import Extras, RenderInfo

        from ..scene.build import ResolvedScene

        if options.varied and options.seed is None:       # drawn once, and recorded
            from ..variation import draw_seed

            options = dataclasses.replace(options, seed=draw_seed())
        self.options = options
        self.scene = model if isinstance(model, ResolvedScene) else None
        characters = None
        if self.scene is not None:       # a scene: resolved once, handed down as it is
            from .scene import scene_parts, scene_shot_for

            self.motion = None
            shot = scene_shot_for(self.scene, options)
            model = shot.model
            parts = scene_parts(self.scene, options.parts)
            from ..scene.build import character_header

            characters = character_header(self.scene)
        else:
            self.motion = options_motion(model, options, loader)
            if self.motion is not None:
                model = self.motion.model_for(model)
            shot = shot_for(model, options, self.motion)
            parts = part_labels(model, options.parts)
        self.model = model
        self.shot = dataclasses.replace(shot, variation=run_variation(options))
        # A COCO file needs the mask and the joints, asked for or not; a scene's
        # per-character records need whose pixels are whose.
        scene = self.scene is not None
        annotations = options.annotations or options.coco or (scene and options.amodal)
        self.extras = Extras(depth=options.depth, mask=options.mask or options.coco,
                             annotations=annotations,
                             flow=options.flow, normals=options.normals, parts=parts,
                             instances=options.instances or (scene and annotations),
                             amodal=options.amodal,
                             covered=options.flow and options.flow_format != "npy")
        timeline, view = self.shot.timeline, self.shot.view
        self.info = RenderInfo(
            fps=options.fps, frames=timeline.frames, views=view.count,
            by_view=options.views is not None, size=view.size,
            model="scene" if scene else model.name,
            joint_names=tuple(model.joint_names),
            joint_parents=tuple(int(p) for p in model.joint_parents),
            part_names=None if parts is None else tuple(parts.names),
            seed=options.seed if options.varied else None,
            # a scene's characters carry their own models' entries
            model_annotations=() if scene and len(self.scene.characters) > 1
            else tuple(model.annotations.items()), characters=characters)
        self._frames = None
        self._closed = False

    @property
    def read_from(self) -> list:
        """What the render reads, for the check that no output writes over it: the
        model, the motion's model, and the files options name (a joint map, a parts map,
        the background images), as ``api.targets.refuse_inputs`` takes them."""
        options = self.options
        sources = [self.model] if self.scene is None else list(self.scene.inputs)
        if self.scene is not None and self.scene.set is not None:
            sources.append(self.scene.set.model)
        if self.motion is not None:
            sources.append(self.motion.read_from())
        sources += option_files(("the joint map", options.map), ("the parts map", options.parts))
        if options.background is not None:
            sources.append(("the background images", list(options.background.files)))
        return sources

    @property
    def fps(self):
        return self.info.fps

    @property
    def size(self) -> tuple[int, int]:
        return self.info.size

    @property
    def frames(self) -> int:
        return self.info.frames

    @property
    def views(self) -> int:
        return self.info.views

    def __len__(self) -> int:
        return self.info.frames * self.info.views

    def __iter__(self) -> "Render":
        return self

    def __next__(self):
        if self._closed:
            raise StopIteration
        if self._frames is None:
            self._frames = self._start()
        try:
            return next(self._frames)
        except StopIteration:
            self.close()
            raise

    def _start(self):
        if self.options.jobs > 1:
            from ..parallel import render_parallel

            return render_parallel(self.shot, self.options.jobs, self.extras, self.info)
        from ..scene.frames import render_frames

        return render_frames(self.shot, extras=self.extras, info=self.info)

    def close(self) -> None:
        """Release the renderer (or end the workers) now; the iterator ends."""
        self._closed = True
        if self._frames is not None:
            self._frames.close()
            self._frames = None

    def __enter__(self) -> "Render":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self):
        if getattr(self, "_frames", None) is not None:
            self.close()


def model_of(model):
    """A Model as given, or loaded from a bundled name or a path (else OptionError)."""
    from .arguments import model_argument

    if isinstance(model_argument(model), (str, os.PathLike)):
        from .load import load

        return load(model)
    return model


def option_files(*named) -> list:
    """(what, [path]) for each (what, value) whose value is a file's path (an option that
    names a file to read), as ``api.targets.refuse_inputs`` takes them."""
    return [(what, [os.fspath(value)]) for what, value in named
            if isinstance(value, (str, os.PathLike))]


def run_variation(options: RenderOptions):
    """The random backgrounds and key light of a run that asks for them (a
    ``..variation.run.RunVariation``), or None."""
    if not options.varied:
        return None
    from ..variation.run import RunVariation

    return RunVariation(options.seed, options.background, options.light == "random")


def render(model, *, clip: str | int | None = None,
           fps: int | float | str | Fraction | None = None,
           frames: int | None = None, cycles: float = 1.0,
           size: tuple[int, int] | str = (800, 600), method: str = "lbs",
           skeleton: bool = False, weights: bool | str | int | None = None,
           camera: str = "fixed", view: tuple[float, float] | str | None = None,
           views: int | None = None, depth: bool = False,
           mask: bool = False, annotations: bool = False, material: str = "model",
           floor: bool = False, ssaa: int = 1, backend: str = "auto", jobs: int = 1,
           pose: int | str | None = None, t: float | None = None,
           at: float | None = None, up: str = "y", motion: str | os.PathLike | Model = None,
           motion_clip: str | int | None = None, map: str | dict | None = None,
           foot_lock: bool = True, flow: bool = False, normals: bool = False,
           parts: bool | str | dict | None = None,
           coco: bool = False, seed: int | None = None,
           background: str | os.PathLike | None = None, light: str = "default",
           depth_format: str = "npy", flow_format: str = "npy",
           normals_format: str = "npy", instances: bool = False,
           amodal: bool = False) -> Render:
    """Render ``model`` (a ``skinrender.Model``, or a name or path to
    ``skinrender.load``): an iterator of Frames, drawn as it is
    iterated. The options are the commands' (``skinrender walk``, ``play``, ``pose``),
    with the same defaults and the same pixels.

    What is shown (default: the walk between a model folder's key poses, as ``skinrender
    walk`` renders it; a model without key poses plays its first clip):

    - clip: a clip by name or by index as ``skinrender info`` lists it, played from its
      start to its end (``skinrender play``);
    - fps: frames per second, a number or a fraction such as ``"30000/1001"`` (0.01 to
      240; frame k of a clip is at k / fps seconds; 29.97, 23.976 and 59.94 mean N/1.001);
    - frames: how many frames (the walk: 60; a clip: round(duration x fps), or this many
      evenly over it);
    - cycles: walk cycles over all frames (the walk only; whole numbers loop);
    - motion: another file's motion played on the model (a BVH take, or a clip of a glTF
      file, also one with no mesh; a path or a Model): its joints matched by name and by
      the humanoid conventions skinrender knows, bound by name where the two files share
      the rig, else retargeted; motion_clip: which of its clips (a name or an index; the
      first by default); map: a MAP.json's path, or a dict {source joint: model joint},
      that overrides or completes the matching; foot_lock: where a source foot is
      planted, hold the character's foot still (a two-bone leg IK after retargeting,
      blended in and out; False: the retargeted pose as it is, ``--no-foot-lock``);
    - pose: one still of a key pose (counted from 1, 1 the rest pose) or ``"rest"``;
      t: one still of the walk at parameter t in [-1, 1]; at: one still at this many
      seconds of ``clip``, of the motion, or of the first clip. A still is framed like the
      animation it belongs to.

    How it looks:

    - size: (width, height) in pixels, or ``"800x600"`` (1 to 8192 each);
    - method: ``"lbs"`` (linear blend skinning) or ``"dqs"`` (dual quaternion skinning);
    - skeleton: draw the joints and bones over the mesh;
    - weights: colour the mesh by its skinning weights (True: every joint's colour), or by
      one joint's (a name or an index) as a heat map;
    - camera: ``"fixed"`` (the (2, 1, 2) view) or ``"orbit"`` (once round per cycle);
    - view: the camera's direction, (azimuth, elevation) in degrees from the model's
      front (+z) towards +x, and above the horizontal;
    - views: K cameras evenly around the model, from ``view`` on (1 to 360), or
      ``"random:K"``: K cameras drawn at random (azimuth uniform in [0, 360), elevation in
      [-10, 45] degrees); each frame is drawn in every view before the next frame;
    - background: an image behind the model, or a folder of them (one drawn for each
      frame and view), scaled to cover the frame; no ground truth sees it;
    - light: ``"default"``, or ``"random"``: the key light turned within 30 degrees,
      scaled within 20 % and warmed or cooled, drawn once per view;
    - seed: makes every random choice reproducible (a whole number >= 0; without it one
      is drawn and recorded in ``info.seed``);
    - material: ``"model"`` (its own colours, textures) or ``"grey"`` (the homework's);
    - floor: a floor under the lowest point of the animation, with the key light's shadow;
    - ssaa: 1, 2 or 3: draw at that many times the size and average down (smooth edges);
    - up: the model's up axis, ``"y"`` (glTF's) or ``"z"`` (turned upright: +z up, its
      -y front towards +z);
    - backend: ``"auto"`` (EGL, else OSMesa), ``"egl"`` or ``"osmesa"``;
    - jobs: render in this many worker processes (the same frames).

    What each frame carries besides ``index``, ``view``, ``time``, ``t``, ``image`` (H, W, 3)
    uint8 and ``camera``:

    - depth: (H, W) float32 camera-plane distance of the surface at each pixel centre in
      the model's units, 0 where there is none;
    - mask: (H, W) bool, where the model covers the pixel's centre;
    - annotations: ``joints_world`` (J, 3), ``joints_visible`` (J,) bool and
      ``bbox_world`` (2, 3), with ``joints_camera`` and ``joints_pixel`` from the camera;
    - flow: ``flow_forward`` and ``flow_backward``, (H, W, 2) float32: where the surface
      point at each pixel centre is in the next (previous) frame of the view, (du right,
      dv down) in pixels, 0 where no surface (a point hidden there still moves);
    - normals: (H, W, 3) float32 unit shading normals in the camera's OpenCV axes, turned
      towards the camera, 0 where no surface;
    - parts: (H, W) labels, 0 where no surface, else 1 + the part (True: one part per
      joint, a triangle to its heaviest joint; a parts map's path or a dict {part name:
      [joints]} groups joints); ``info.part_names`` names them;
    - coco: what ``write(..., coco=path)`` needs for a COCO keypoint file (the mask and
      the joints, also when not asked for);
    - in a run that draws at random, ``variation``: where the camera looked from, the
      background image and the key light of the frame.

    How ``write`` saves them beside PNG frames (the datasets page says each format's
    exact meaning):

    - depth_format: ``"npy"`` (float32), ``"png16"`` (16-bit millimetres) or ``"exr"``
      (float32 OpenEXR, channel Z; needs ``pip install skinrender[exr]``);
    - flow_format: ``"npy"``, ``"kitti"`` (KITTI's 16-bit PNG) or ``"flo"``
      (Middlebury's .flo), where the frames also carry ``covered``, the pixels where
      the flow is defined;
    - normals_format: ``"npy"`` or ``"png16"`` (16-bit RGB, (n + 1) / 2).

    A scene (``skinrender.Scene``) in place of the model renders all its characters
    (see the docs' Scenes page); each frame then carries:

    - ``characters``: one ``CharacterFrame`` per character in scene order (with
      annotations): ``joints_world``, ``joints_visible`` (hidden by another character or
      the set: False), ``bbox_world``, ``pixels``, ``amodal``, ``visible_fraction``;
    - instances: (H, W) uint16, 0 where no character is, else 1 + its index;
    - amodal: each character's whole silhouette as if nothing covered it.

    A bad option raises ``skinrender.OptionError`` naming it, before anything is
    loaded or drawn. One renderer (one OpenGL context) serves the whole iterator and is
    released when it ends or is closed (``with skinrender.render(...) as frames:``).

    Example:

        fox = skinrender.load("Fox.glb")
        for frame in skinrender.render(fox, clip="Run", size=(320, 240), mask=True):
            print(frame.index, frame.time, frame.image.shape, frame.mask.sum())
    """
    options = RenderOptions.checked(
        clip=clip, fps=fps, frames=frames, cycles=cycles, size=size, method=method,
        skeleton=skeleton, weights=weights, camera=camera, view=view, views=views,
        depth=depth, mask=mask, annotations=annotations, material=material, floor=floor,
        ssaa=ssaa, backend=backend, jobs=jobs, pose=pose, t=t, at=at, up=up, motion=motion,
        motion_clip=motion_clip, map=map, foot_lock=foot_lock, flow=flow, normals=normals,
        parts=parts, coco=coco, seed=seed, background=background, light=light,
        depth_format=depth_format, flow_format=flow_format, normals_format=normals_format,
        instances=instances, amodal=amodal)
    from .scene import Scene

    if isinstance(model, Scene):
        import dataclasses

        from .values import parse_fps

        scene = model.resolved(options.fps if fps is not None else None, options.frames)
        if fps is None and scene.fps is not None:
            options = dataclasses.replace(options, fps=parse_fps(scene.fps))
        return Render(scene, options)
    return Render(model_of(model), options)
