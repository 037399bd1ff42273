"""The values of the options, parsed and checked: each parser takes what a script passes
(``size=(640, 480)``, ``fps=24``) or the text a command line gives (``"640x480"``,
``"30000/1001"``), and raises an :class:`.options.OptionError` naming the option.

Light on purpose: ``skinrender --help`` imports it (no numpy).
"""

from __future__ import annotations

import math
import re
from fractions import Fraction

from .errors import OptionError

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
LIGHTS = ("default", "random")   # --light: the rig as it is, or its key light varied
# The files the ground truth is written as (output/truthfiles.py): float32 .npy, or what
# the field's loaders read.
DEPTH_FORMATS = ("npy", "png16", "exr")
FLOW_FORMATS = ("npy", "kitti", "flo")
NORMALS_FORMATS = ("npy", "png16")
# The NTSC family N/1.001, which 29.97, 23.976 (or 23.98), 59.94 ... mean.
NTSC_RATES = [Fraction(n * 1000, 1001) for n in (24, 30, 48, 60, 120, 240)]


def parse_size(value, name: str = "size") -> tuple[int, int]:
    """``(W, H)`` or ``"WxH"`` -> (width, height) in pixels, each 1 to MAX_SIZE."""
    if isinstance(value, str):
        match = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", value)
        if not match:
            raise OptionError(name, f"{_shown(value)} is not a size like 800x600")
        # Past 9 digits any number is out of range (and int() refuses thousands of them).
        width, height = (int(d) if len(d.lstrip("0")) <= 9 else MAX_SIZE + 1
                         for d in (match[1], match[2]))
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


def parse_views(value, name: str = "views") -> int | str:
    """``views``: K cameras evenly around the model (1 to MAX_VIEWS), or ``"random:K"``
    (K cameras drawn at random, as ``"random:4"``); returned as the int or the string."""
    if isinstance(value, str) and value.strip().startswith("random"):
        text = value.strip()
        count = text[len("random:"):] if text.startswith("random:") else ""
        if not count.isdigit() or not 1 <= int(count) <= MAX_VIEWS:
            raise OptionError(name, f"{value!r}: random:K needs a whole number K from 1 to "
                              f"{MAX_VIEWS}")
        return f"random:{int(count)}"
    return parse_int(value, name, low=1, high=MAX_VIEWS)
