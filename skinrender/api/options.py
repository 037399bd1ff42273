"""The options of a render, parsed and checked once for the Python API and the CLI alike.

Each option takes the value a script would pass (``size=(640, 480)``, ``fps=24``) or the
text a command line gives (``"640x480"``, ``"30000/1001"``); both go through the same
parser here, and the CLI's option types call these parsers, so the two cannot disagree
on what a value means or which values are allowed. A bad value is an
``OptionError`` naming the option, which the CLI reports as a usage error (exit 2).

Light on purpose: ``skinrender --help`` imports it (no numpy).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, fields, replace
from fractions import Fraction

from ..errors import SkinrenderError

MAX_SIZE = 8192
# The largest frame drawn (size times ssaa): Mesa's llvmpipe renders up to 16384.
MAX_RENDER_SIZE = 16384
MIN_FPS = 0.01
MAX_VIDEO_FPS = 240
MAX_VIEWS = 360
# Phases 2π·cycles·k/N stay exact to about 1e-9 radians up to here (and finite far beyond).
MAX_CYCLES = 1e6
METHODS = ("lbs", "dqs")
CAMERAS = ("fixed", "orbit")
MATERIALS = ("model", "grey")
BACKENDS = ("auto", "egl", "osmesa")
SSAA_FACTORS = (1, 2, 3)
UP_AXES = ("y", "z")       # a model's up axis: y (glTF's, the renderer's) or z
REST = "rest"            # pose=REST: the rest (bind) pose
# The NTSC family N/1.001, which 29.97, 23.976 (or 23.98), 59.94 ... mean.
NTSC_RATES = [Fraction(n * 1000, 1001) for n in (24, 30, 48, 60, 120, 240)]


class OptionError(SkinrenderError):
    """A value no option takes, or options that exclude each other.

    ``names``: the options at fault (Python names, ``"size"``; the CLI shows them as
    ``--size``); ``problem``: what is wrong, in words that fit after "Invalid value for
    '--size': ".
    """

    def __init__(self, names: str | tuple[str, ...], problem: str):
        self.names = (names,) if isinstance(names, str) else tuple(names)
        self.problem = problem
        super().__init__(f"{' and '.join(self.names)}: {problem}")


# -- values ------------------------------------------------------------------------------

def parse_size(value, name: str = "size") -> tuple[int, int]:
    """``(W, H)`` or ``"WxH"`` -> (width, height) in pixels, each 1 to MAX_SIZE."""
    if isinstance(value, str):
        match = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", value)
        if not match:
            raise OptionError(name, f"{value!r} is not a size like 800x600")
        width, height = int(match[1]), int(match[2])
    else:
        try:
            width, height = value
        except (TypeError, ValueError):
            raise OptionError(name, f"{value!r} is not a size like (800, 600) or "
                              "'800x600'") from None
        if not all(_is_int(v) for v in (width, height)):
            raise OptionError(name, f"{value!r}: width and height are whole numbers of "
                              "pixels")
        width, height = int(width), int(height)
    if not (1 <= width <= MAX_SIZE and 1 <= height <= MAX_SIZE):
        raise OptionError(name, f"{_shown(value)}: width and height must be 1 to "
                          f"{MAX_SIZE} pixels")
    return width, height


def parse_fps(value, name: str = "fps", low: float = MIN_FPS,
              high: float = MAX_VIDEO_FPS) -> Fraction:
    """Frames per second as an exact fraction: ``30``, ``12.5`` (25/2), ``"30000/1001"``, a
    Fraction; the decimals 29.97, 23.976 (or 23.98), 59.94, 47.952, 119.88 and 239.76 mean
    N/1.001 exactly. A float means the decimal it prints as (``0.3`` is 3/10)."""
    if isinstance(value, bool):
        raise OptionError(name, f"{value!r} is not a frame rate like 30, 12.5 or 30000/1001")
    if isinstance(value, Fraction):
        rate, text = value, None
    else:
        text = repr(value) if isinstance(value, float) else str(value).strip()
        try:
            rate = Fraction(text)        # the decimal as written, not a binary float
        except (ValueError, ZeroDivisionError):
            raise OptionError(name, f"{value!r} is not a frame rate like 30, 12.5 or "
                              "30000/1001") from None
    if not Fraction(str(low)) <= rate <= Fraction(str(high)):
        raise OptionError(name, f"{text or rate} is not {low:g} to {high:g} frames per "
                          "second")
    return rate if text is None else ntsc_rate(text, rate)


def ntsc_rate(text: str, rate: Fraction) -> Fraction:
    """N/1.001 where ``text`` is that rate rounded to 2 or more decimals, else ``rate``."""
    decimals = len(text.partition(".")[2]) if re.fullmatch(r"\d+\.\d+", text) else 0
    if decimals >= 2:
        for ntsc in NTSC_RATES:
            if round(ntsc, decimals) == rate:
                return ntsc
    return rate


def fps_text(fps: Fraction) -> str:
    return str(fps.numerator) if fps.denominator == 1 else f"{fps} ({float(fps):.6g})"


def parse_int(value, name: str, low: int | None = None, high: int | None = None) -> int:
    """A whole number in [low, high] (either bound may be open-ended)."""
    if isinstance(value, str):
        try:
            value = int(value.strip())
        except ValueError:
            raise OptionError(name, f"{value!r} is not a whole number") from None
    if not _is_int(value):
        raise OptionError(name, f"{value!r} is not a whole number")
    value = int(value)
    if (low is not None and value < low) or (high is not None and value > high):
        raise OptionError(name, f"{value} is not in the range {_range(low, high)}")
    return value


def parse_float(value, name: str, low: float | None = None, high: float | None = None,
                low_open: bool = False) -> float:
    """A finite number in [low, high] (or (low, high] with ``low_open``)."""
    if isinstance(value, bool):
        raise OptionError(name, f"{value!r} is not a number")
    try:
        number = float(value.strip() if isinstance(value, str) else value)
    except (TypeError, ValueError):
        raise OptionError(name, f"{value!r} is not a number") from None
    if not math.isfinite(number):
        raise OptionError(name, f"{value!r} is not a finite number")
    if low is not None and (number < low or (low_open and number == low)):
        raise OptionError(name, f"{number:g} is not in the range "
                          f"{_range(low, high, low_open)}")
    if high is not None and number > high:
        raise OptionError(name, f"{number:g} is not in the range "
                          f"{_range(low, high, low_open)}")
    return number


def parse_choice(value, name: str, choices) -> object:
    """One of ``choices`` (compared as text, so ``ssaa="2"`` is 2)."""
    for choice in choices:
        if value == choice or (isinstance(value, str) and value == str(choice)):
            return choice
    listed = ", ".join(repr(str(c)) for c in choices)
    raise OptionError(name, f"{value!r} is not one of {listed}")


def parse_flag(value, name: str) -> bool:
    if not isinstance(value, bool):
        raise OptionError(name, f"{value!r} is not True or False")
    return value


def parse_view(value, name: str = "view") -> tuple[float, float]:
    """``(azimuth, elevation)`` or ``"AZIMUTH,ELEVATION"`` in degrees: any finite azimuth,
    an elevation strictly between -90 and 90 (straight above or below, the camera's up
    is undefined)."""
    if isinstance(value, str):
        words = value.split(",")
        try:
            azimuth, elevation = (float(w) for w in words)
        except ValueError:
            raise OptionError(name, f"{value!r} is not two angles in degrees like "
                              "45,20") from None
    else:
        try:
            azimuth, elevation = (float(v) for v in value)
        except (TypeError, ValueError):
            raise OptionError(name, f"{value!r} is not two angles in degrees like "
                              "(45, 20)") from None
    if not all(math.isfinite(a) for a in (azimuth, elevation)):
        raise OptionError(name, f"{_shown(value)}: the angles must be finite numbers")
    if not -90 < elevation < 90:
        raise OptionError(name, f"{_shown(value)}: the elevation must be between -90 and "
                          "90 degrees (exclusive)")
    return azimuth, elevation


def check_ssaa(size: tuple[int, int], ssaa: int) -> int:
    """The supersampling factor, refused where the supersampled frame is too large."""
    width, height = size
    if max(width, height) * ssaa > MAX_RENDER_SIZE:
        raise OptionError("ssaa", f"--size {width}x{height} at --ssaa {ssaa} would draw "
                          f"{width * ssaa}x{height * ssaa} pixels; at most "
                          f"{MAX_RENDER_SIZE} a side")
    return ssaa


def _is_int(value) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) or (
        hasattr(value, "__index__") and not isinstance(value, (bool, float)))


def _shown(value) -> str:
    return repr(value)


def _range(low, high, low_open: bool = False) -> str:
    if high is None:
        return f"x>{low:g}" if low_open else f"x>={low:g}"
    if low is None:
        return f"x<={high:g}"
    return f"{low:g}<x<={high:g}" if low_open else f"{low:g}<=x<={high:g}"


# -- a render's options ------------------------------------------------------------------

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
    views: int | None = None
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

    def _check_together(self) -> None:
        still = [name for name in ("pose", "t", "at") if getattr(self, name) is not None]
        if len(still) > 1 or (still and still[0] != "at" and self.clip is not None):
            names = tuple(still + (["clip"] if self.clip is not None and "at" not in still
                                   else []))
            raise OptionError(names, "give at most one of pose, t and clip (with at) for a "
                              "still")
        if self.is_still:
            animated = [name for name in ("frames", "views", "jobs")
                        if getattr(self, name) != getattr(RenderOptions, name)]
            if animated:
                raise OptionError(tuple(animated), "apply to animations, not to a still "
                                  f"({still[0] if still else 'clip'} = ...)")
        check_ssaa(self.size, self.ssaa)
        from .motion import check_motion_options

        check_motion_options(self.motion, self.motion_clip, self.map, self.clip)
        if self.motion is not None and (self.pose is not None or self.t is not None):
            raise OptionError(("pose" if self.pose is not None else "t", "motion"),
                              "a key pose or a point of the walk is the model's own; a "
                              "still of the motion is at = seconds")

    @property
    def is_still(self) -> bool:
        """One image (a key pose, a point of the walk, an instant of a clip, the rest)."""
        return self.pose is not None or self.t is not None or self.at is not None

    @property
    def computes_depth(self) -> bool:
        return self.depth or self.mask


def _weights(value):
    if value is True or value is False or value is None:
        return value or None
    if isinstance(value, str) or _is_int(value):
        return value
    raise OptionError("weights", f"{value!r} is not True (every joint), a joint's name or "
                      "an index")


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
    "views": lambda v: parse_int(v, "views", low=1, high=MAX_VIEWS),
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
}
