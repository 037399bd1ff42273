"""A checked scene (:class:`.spec.SceneSpec`) resolved once into what the frame loop
renders: every model loaded once however many characters share it, every motion
retargeted onto its character's model, the clips, the set, the timeline and the camera,
handed down as one :class:`..frames.Shot` (``characters`` and ``set`` filled).
"""

from __future__ import annotations

import inspect
import os
from dataclasses import dataclass

import numpy as np

from ..errors import FormatError, SkinrenderError
from .cast import Character
from .spec import CharacterSpec, SceneSpec, SetSpec

DEFAULT_FPS = 30.0
HIPS_NAMES = ("hips", "pelvis", "mixamorig:hips", "root")


@dataclass(frozen=True)
class ResolvedScene:
    """A scene with everything loaded: ``characters`` (Character, in scene order),
    ``set`` (a Character of a static model, or None), ``camera`` (the camera's spec, or
    None: framed), ``duration`` seconds and ``fps`` (None: the defaults), ``spec`` the
    SceneSpec it came from, ``inputs`` (what, [files]) that were read."""

    characters: tuple
    set: object = None
    camera: dict | None = None
    duration: float | None = None
    fps: float | None = None
    spec: SceneSpec | None = None
    inputs: tuple = ()


class Loader:
    """Loads each model and motion once (by what names it and its options), with the
    functions the API layer hands down: ``load`` (``skinrender.load``'s signature),
    ``motion`` (:func:`..api.motion.resolve_motion`'s) and ``clip``
    (:func:`..api.choices.pick_clip`'s), so that scenes never reach up into the API."""

    def __init__(self, load, motion=None, clip=None):
        self._load, self._motion, self._clip = load, motion, clip
        self._models: dict = {}
        self.motions: dict = {}         # (model, motion, options) -> its Motion

    def model(self, name: str, **options):
        given = {k: v for k, v in options.items() if v is not None}
        key = (name, repr(sorted(given.items())))
        if key not in self._models:
            accepted = inspect.signature(self._load).parameters
            missing = [k for k in given if k not in accepted]
            if missing or (name == "human" and "body" not in accepted):
                raise SkinrenderError(f"{name}: {', '.join(missing) or 'human'} needs the "
                                      "human model (skinrender --model human)")
            self._models[key] = self._load(name, **given)
        return self._models[key]

    @property
    def loaded(self) -> list:
        return list(self._models.values())


def resolve_characters(spec: SceneSpec, loader: Loader) -> ResolvedScene:
    """Load what ``spec`` names and resolve each character's clip (its motion
    retargeted onto its model); a crowd must be drawn first (:func:`.crowds.resolve`).
    A character whose model, motion or clip cannot be had is a SceneFileError at its
    entry (the field the option names: model, motion, clip, body, ...)."""
    characters = tuple(_located(spec, k, c, loader) for k, c in enumerate(spec.characters))
    set_character = None if spec.set is None else _set(spec.set)
    return ResolvedScene(characters, set_character, spec.camera, spec.duration, spec.fps,
                         spec, tuple(loader.loaded))


def _located(scene: SceneSpec, k: int, spec: CharacterSpec, loader: Loader) -> Character:
    """Character ``k``, or its problem as the scene file's, at the field at fault."""
    from .spec import SceneFileError

    stage = "model"
    try:
        model = _model(spec, loader)
        stage = "motion" if spec.motion is not None else "clip"
        return _character(spec, loader, model)
    except (SceneFileError, FormatError):     # a model file's own error names its place
        raise
    except SkinrenderError as e:
        if scene.source is None:
            raise
        names = getattr(e, "names", ())
        field = names[0] if names else stage
        problem = getattr(e, "problem", None) or str(e)
        if len(names) > 1:
            problem = f"{' and '.join(names)}: {problem}"
        raise SceneFileError(scene.source, f"/characters/{k}/{field}", problem) from None


def _model(spec: CharacterSpec, loader: Loader):
    return loader.model(spec.model, body=spec.body, rig=spec.rig, seed=spec.seed,
                        betas=None if spec.betas is None else list(spec.betas))


def _character(spec: CharacterSpec, loader: Loader, model=None) -> Character:
    model = _model(spec, loader) if model is None else model
    if spec.motion is not None:       # retargeted once per model and motion
        key = (id(model), spec.motion, spec.motion_clip, spec.map, spec.foot_lock)
        if key not in loader.motions:
            loader.motions[key] = loader._motion(
                model, spec.motion, spec.motion_clip, spec.map,
                lambda path: loader.model(os.fspath(path)), foot_lock=spec.foot_lock)
        motion = loader.motions[key]
        model, clip = motion.model_for(model), motion.clip
    elif spec.clip is not None:
        clip = loader._clip(model, spec.clip)
    else:
        clip = default_clip(model)
    return Character(model, clip, spec.start, spec.speed, tuple(spec.position),
                     spec.heading, spec.scale, spec.name)


def default_clip(model):
    """A character without a motion: its walk between key poses, else its first clip,
    else its rest pose held."""
    from ..animation import LocalPose, Still
    from .single import key_pose_walk

    walk = key_pose_walk(model)
    if walk is not None:
        return walk
    if model.clips:
        return model.clips[0]
    return Still(LocalPose.rest(model.skeleton))


def _set(spec: SetSpec) -> Character:
    from ..animation import LocalPose, Still
    from .sets import load_set

    model = load_set(spec.file)
    return Character(model, Still(LocalPose.rest(model.skeleton)), 0.0, 1.0,
                     tuple(spec.position), spec.heading, spec.scale, "set")


def scene_timeline(scene: ResolvedScene, fps=None, frames: int | None = None):
    """The scene's Timeline: ``duration`` (default: the shortest motion's length from
    its start at its speed; a scene of stills: one frame) at ``fps`` (the option's, else
    the file's, else 30); ``frames``: this many evenly over the duration instead."""
    from ..animation import Timeline

    rate = float(fps) if fps is not None else scene.fps or DEFAULT_FPS
    duration = scene.duration
    if duration is None:
        lengths = [(c.clip.duration - c.start) / c.speed for c in scene.characters
                   if getattr(c.clip, "duration", 0.0) > 0]
        lengths = [length for length in lengths if length > 0]
        duration = min(lengths) if lengths else 0.0
    if duration <= 0:
        return Timeline(frames or 1, 1.0 / rate, 0.0, rate)
    if frames is None:
        from ..animation.timeline import MAX_PLAY_FRAMES

        count = max(1, round(duration * rate))
        if count > MAX_PLAY_FRAMES:
            problem = (f"the scene lasts {duration:g} s: {count} frames at {rate:g} fps, "
                       f"more than the {MAX_PLAY_FRAMES} a render plays; give the frames to "
                       "spread over it (--frames N) or a lower --fps")
            source = scene.spec.source if scene.spec is not None else None
            if scene.duration is not None and source is not None:
                from .spec import SceneFileError

                raise SceneFileError(source, "/duration", problem)
            raise SkinrenderError(problem)
        return Timeline(count, 1.0 / rate, duration, rate)
    return Timeline(frames, duration / frames, duration, rate)


def hips_joint(model) -> int:
    """The index (into the model's joints) of its hips: a joint named as hips commonly
    are, else the first root joint."""
    names = [n.lower() for n in model.joint_names]
    for name in HIPS_NAMES:
        if name in names:
            return names.index(name)
    for i, name in enumerate(names):
        if name.endswith("hips") or name.endswith("pelvis"):
            return i
    return 0


def scene_camera(scene: ResolvedScene, cast, timeline, aspect: float):
    """The scene's camera as the frame loop takes it (a :class:`.tracks.TrackCamera`
    over frames -1 .. F, the flow's neighbours included), or None: framed."""
    if scene.camera is None:
        return None
    from .cameras import camera_path
    from .tracks import TrackCamera

    numbers = np.arange(-1, timeline.frames + 1)
    times = timeline.times(numbers)
    hips = None
    if scene.camera.get("type") == "follow":
        k = int(scene.camera.get("character", 0))
        joint = hips_joint(cast.characters[k].model)
        hips = np.stack([joints[k][joint] for joints in cast_joints(cast, times)])
    return TrackCamera(camera_path(scene.camera, times, hips, aspect))


def cast_joints(cast, times: np.ndarray):
    """Yield, per time of (F,) ``times``, every character's (J_k, 3) world joints."""
    from ..animation.timeline import CHUNK_FRAMES

    for begin in range(0, len(times), CHUNK_FRAMES):
        state = cast.sample(times[begin:begin + CHUNK_FRAMES])
        for i in range(len(times[begin:begin + CHUNK_FRAMES])):
            yield cast.joints(state, i)


def scene_shot(scene: ResolvedScene, view, fps=None, frames: int | None = None):
    """The Shot of a resolved scene seen as ``view`` (a :class:`..looks.View`)."""
    from .frames import Shot
    from .cast import Cast

    timeline = scene_timeline(scene, fps, frames)
    first = scene.characters[0]
    cast = Cast(scene.characters, view.method, view.up, scene.set)
    camera = scene_camera(scene, cast, timeline, view.size[0] / view.size[1])
    return Shot(first.model, first.clip, timeline, view, camera,
                characters=tuple(scene.characters), set=scene.set)


def character_header(scene: ResolvedScene) -> tuple:
    """What the annotations say of each character at their top: its model, joint names
    and parents, its placement, and its body parameters where a parametric body."""
    header = []
    for k, c in enumerate(scene.characters):
        entry = {"index": k, "name": c.name or c.model.name, "model": c.model.source
                 or c.model.name, "joint_names": list(c.model.joint_names),
                 "joint_parents": [int(p) for p in c.model.joint_parents],
                 "position": list(c.position), "heading": c.heading, "scale": c.scale,
                 "start": c.start, "speed": c.speed, "clip": getattr(c.clip, "name", None)}
        # What the model adds to a dataset's annotations (a person's body parameters and
        # measures, for --model human).
        for key, value in (getattr(c.model, "annotations", None) or {}).items():
            entry.setdefault(key, value)
        body = getattr(c.model, "body", None)
        betas = getattr(body, "betas", None)
        if betas is not None:
            entry["betas"] = [float(b) for b in np.asarray(betas).reshape(-1)]
        if getattr(body, "gender", None) is not None:
            entry["gender"] = str(body.gender)
        header.append(entry)
    return tuple(header)
