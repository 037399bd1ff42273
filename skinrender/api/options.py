"""The options of a render, parsed and checked once for the Python API and the CLI alike.

Each option takes the value a script would pass (``size=(640, 480)``, ``fps=24``) or the
text a command line gives (``"640x480"``, ``"30000/1001"``); both go through the same
parser here, and the CLI's option types call these parsers, so the two cannot disagree
on what a value means or which values are allowed. A bad value is an
``OptionError`` naming the option, which the CLI reports as a usage error (exit 2).

Light on purpose: ``skinrender --help`` imports it (no numpy).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, fields, replace
from fractions import Fraction

from .errors import OptionError
from .values import (BACKENDS, CAMERAS, DEPTH_FORMATS, FLOW_FORMATS, LIGHTS, MATERIALS, MAX_CYCLES, MAX_RENDER_SIZE,
                     MAX_SIZE, MAX_VIDEO_FPS, MAX_VIEWS, METHODS, MIN_FPS,
                     NORMALS_FORMATS, REST,
                     SSAA_FACTORS, UP_AXES, _is_int, check_ssaa, fps_text, ntsc_rate,
                     parse_choice, parse_flag, parse_float, parse_fps, parse_int,
                     parse_size, parse_view, parse_views)

__all__ = ["OptionError", "RenderOptions", "BACKENDS", "CAMERAS", "DEPTH_FORMATS",
           "FLOW_FORMATS", "LIGHTS", "MATERIALS", "NORMALS_FORMATS",
           "MAX_CYCLES", "MAX_RENDER_SIZE", "MAX_SIZE", "MAX_VIDEO_FPS", "MAX_VIEWS",
           "METHODS", "MIN_FPS", "REST", "SSAA_FACTORS", "UP_AXES", "check_ssaa",
           "fps_text", "ntsc_rate", "parse_choice", "parse_flag", "parse_float",
           "parse_fps", "parse_int", "parse_size", "parse_view", "parse_views"]

@dataclass(frozen=True)
class RenderOptions:
    """Every option of ``skinrender.render``, parsed and checked (see its docstring
    for what each means). Make one with ``checked``, which takes the values a script
    or a command line gives."""

    clip: str | int | None = None
    fps: Fraction = Fraction(30)
    frames: int | None = None
    cycles: float = 1.0
    size: tuple[int, int] = (800, 600)
    method: str = "lbs"
    skeleton: bool = False
    weights: str | int | bool | None = None
    camera: str = "fixed"
    view: tuple[float, float] | None = None
    views: int | str | None = None
    depth: bool = False
    mask: bool = False
    annotations: bool = False
    material: str = "model"
    floor: bool = False
    ssaa: int = 1
    backend: str = "auto"
    jobs: int = 1
    pose: int | str | None = None
    t: float | None = None
    at: float | None = None
    up: str = "y"
    motion: object = None
    motion_clip: str | int | None = None
    map: object = None
    foot_lock: bool = True
    flow: bool = False
    normals: bool = False
    parts: object = None
    coco: bool = False
    seed: int | None = None
    background: object = None
    light: str = "default"
    depth_format: str = "npy"
    flow_format: str = "npy"
    normals_format: str = "npy"
    instances: bool = False
    amodal: bool = False

    @classmethod
    def checked(cls, **values) -> "RenderOptions":
        """Parse and check ``values`` (option name -> value; None means the default)."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(values) - known)
        if unknown:
            raise OptionError(unknown[0], f"no such option (the options are "
                              f"{', '.join(sorted(known))})")
        given = {k: v for k, v in values.items() if v is not None}
        parsed = {name: PARSERS[name](value) for name, value in given.items()}
        options = replace(cls(), **parsed)
        options._check_together()
        return options

    def with_values(self, **values) -> "RenderOptions":
        """These options with ``values`` (option name -> value) parsed and put in."""
        options = replace(self, **{name: PARSERS[name](value) for name, value in values.items()})
        options._check_together()
        return options

    def _check_together(self) -> None:
        still = [name for name in ("pose", "t", "at") if getattr(self, name) is not None]
        if len(still) > 1 or (still and still[0] != "at" and self.clip is not None):
            names = tuple(still + (["clip"] if self.clip is not None and "at" not in still
                                   else []))
            raise OptionError(names, "give at most one of pose, t and clip (with at) for a "
                              "still")
        if self.is_still:
            animated = [name for name in ("frames", "views", "jobs", "flow")
                        if getattr(self, name) != getattr(RenderOptions, name)]
            if animated:
                raise OptionError(tuple(animated), "apply to animations, not to a still "
                                  f"({still[0] if still else 'clip'} = ...)")
        check_ssaa(self.size, self.ssaa)
        for name in ("depth", "flow", "normals"):
            given = getattr(self, f"{name}_format")
            if given != "npy" and not getattr(self, name):
                raise OptionError((f"{name}_format", name), f"{given!r} says how the "
                                  f"{name} is written, and no {name} is asked for")
        if self.random_views and self.view is not None:
            raise OptionError(("view", "views"), "random views draw their own directions")
        from .motion import check_motion_options

        check_motion_options(self.motion, self.motion_clip, self.map, self.clip,
                             self.foot_lock)
        if self.motion is not None and (self.pose is not None or self.t is not None):
            raise OptionError(("pose" if self.pose is not None else "t", "motion"),
                              "a key pose or a point of the walk is the model's own; a "
                              "still of the motion is at = seconds")

    @property
    def is_still(self) -> bool:
        """One image (a key pose, a point of the walk, an instant of a clip, the rest)."""
        return self.pose is not None or self.t is not None or self.at is not None

    @property
    def view_count(self) -> int | None:
        """How many views ``views`` asks for (None without it)."""
        if self.views is None:
            return None
        return int(self.views.split(":")[1]) if isinstance(self.views, str) else self.views

    @property
    def random_views(self) -> bool:
        return isinstance(self.views, str)

    @property
    def varied(self) -> bool:
        """Whether anything is drawn at random (then the annotations record the seed)."""
        return self.random_views or self.background is not None or self.light == "random" \
            or self.seed is not None

    @property
    def ground_truth(self) -> tuple[str, ...]:
        """The ground-truth outputs asked for, by option name."""
        return tuple(name for name in ("flow", "normals", "parts")
                     if getattr(self, name) not in (False, None))


def _weights(value):
    if value is True or value is False or value is None:
        return value or None
    if isinstance(value, str) or _is_int(value):
        return value
    raise OptionError("weights", f"{value!r} is not True (every joint), a joint's name or "
                      "an index")


def _parts(value):
    """True (a part per joint), False, a parts map's path, or a dict {part: [joints]}."""
    if isinstance(value, (bool, dict)) or isinstance(value, (str, os.PathLike)):
        return value or None
    raise OptionError("parts", f"{value!r} is not True, a parts map's path or a dict")


def _background(value):
    """A background image or a folder of them, checked before anything renders (a folder
    without images, a file that is not one: an OptionError): a BackgroundImages."""
    if hasattr(value, "choose"):
        return value
    if not isinstance(value, (str, os.PathLike)):
        raise OptionError("background", f"{value!r} is not an image's or a folder's path")
    from ..errors import SkinrenderError
    from ..output.stores import is_url, local_path
    from ..variation import BackgroundImages

    value = local_path(value)       # file:///x.png is /x.png, as for OUT
    if is_url(value):       # else read as the local path 's3:/bucket/...', and so named
        raise OptionError("background", f"{value}: a URL is not read; give a local image "
                          "or folder")
    try:
        return BackgroundImages(value)
    except SkinrenderError as e:
        raise OptionError("background", str(e)) from None


def _depth_format(value):
    """A depth format; ``exr`` only where the openexr package is installed (it is an
    extra), told before anything renders."""
    value = parse_choice(value, "depth_format", DEPTH_FORMATS)
    if value == "exr":
        import importlib.util

        if importlib.util.find_spec("OpenEXR") is None:
            raise OptionError("depth_format", "'exr' needs the openexr package (pip install "
                              "skinrender[exr])")
    return value


def _pose(value):
    if value == REST:
        return REST
    return parse_int(value, "pose", low=1)


def _clip(value, name: str = "clip"):
    if isinstance(value, bool) or not (isinstance(value, str) or _is_int(value)):
        raise OptionError(name, f"{value!r} is not a clip's name or index")
    return value if isinstance(value, str) else int(value)


PARSERS = {
    "clip": _clip,
    "fps": parse_fps,
    "frames": lambda v: parse_int(v, "frames", low=1),
    "cycles": lambda v: parse_float(v, "cycles", low=0, high=MAX_CYCLES, low_open=True),
    "size": parse_size,
    "method": lambda v: parse_choice(v, "method", METHODS),
    "skeleton": lambda v: parse_flag(v, "skeleton"),
    "weights": _weights,
    "camera": lambda v: parse_choice(v, "camera", CAMERAS),
    "view": parse_view,
    "views": parse_views,
    "depth": lambda v: parse_flag(v, "depth"),
    "mask": lambda v: parse_flag(v, "mask"),
    "annotations": lambda v: parse_flag(v, "annotations"),
    "material": lambda v: parse_choice(v, "material", MATERIALS),
    "floor": lambda v: parse_flag(v, "floor"),
    "ssaa": lambda v: parse_choice(v, "ssaa", SSAA_FACTORS),
    "backend": lambda v: parse_choice(v, "backend", BACKENDS),
    "jobs": lambda v: parse_int(v, "jobs", low=1),
    "pose": _pose,
    "t": lambda v: parse_float(v, "t", low=-1, high=1),
    "at": lambda v: parse_float(v, "at"),
    "up": lambda v: parse_choice(v, "up", UP_AXES),
    "motion": lambda v: v,                # checked with the options it goes with
    "motion_clip": lambda v: _clip(v, "motion_clip"),
    "map": lambda v: v,
    "foot_lock": lambda v: parse_flag(v, "foot_lock"),
    "flow": lambda v: parse_flag(v, "flow"),
    "normals": lambda v: parse_flag(v, "normals"),
    "parts": lambda v: _parts(v),
    "coco": lambda v: parse_flag(v, "coco"),
    "seed": lambda v: parse_int(v, "seed", low=0),
    "background": lambda v: _background(v),
    "light": lambda v: parse_choice(v, "light", LIGHTS),
    "depth_format": lambda v: _depth_format(v),
    "flow_format": lambda v: parse_choice(v, "flow_format", FLOW_FORMATS),
    "normals_format": lambda v: parse_choice(v, "normals_format", NORMALS_FORMATS),
    "instances": lambda v: parse_flag(v, "instances"),
    "amodal": lambda v: parse_flag(v, "amodal"),
}
