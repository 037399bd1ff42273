"""The API's arguments that are not options: the model, the output's path, the frames.

Each check turns a value of the wrong type into an :class:`.errors.OptionError` naming
the argument, in the commands' words, before the value reaches code that would fail on
it with a TypeError or an AttributeError from deep inside.

Light on purpose (no numpy until a frame is checked).
"""

from __future__ import annotations

import os

from .errors import OptionError


def model_argument(value, name: str = "model"):
    """``value`` if it is a Model, a bundled model's name or a path (str or
    os.PathLike); else OptionError naming ``name``."""
    from ..model import Model

    if isinstance(value, Model):
        return value
    return path_argument(value, name, "a skinrender.Model, a bundled model's name or a path")


def path_argument(value, name: str, what: str = "a path (str or os.PathLike)"):
    """``value`` if it is a str or an os.PathLike naming a str path; else OptionError."""
    if isinstance(value, bytes):
        raise OptionError(name, f"{value!r} is bytes: give {what} as text "
                          f"({value.decode(errors='replace')!r})")
    if isinstance(value, (str, os.PathLike)):
        try:
            text = os.fspath(value)
        except TypeError as e:       # __fspath__ returning something else
            raise OptionError(name, f"{value!r} is not {what}: {e}") from None
        if isinstance(text, str):
            if "\0" in text:
                raise OptionError(name, f"{text!r} holds a NUL character, which no path can")
            return value
    raise OptionError(name, f"{_shown(value)} is not {what}")


def frame_item(item, k: int, size: tuple[int, int] | None):
    """Item ``k`` of the frames given to ``write``: a Frame, or an (H, W, 3) uint8 image
    (``size``: (W, H) of the first, which every later one must have)."""
    import numpy as np

    from ..scene.frames import Frame

    if isinstance(item, Frame):
        image = item.image
        if not _is_rgb(image):
            raise OptionError("frames", f"item {k} is a Frame whose image is "
                              f"{_described(image)}, not an (H, W, 3) uint8 image")
    elif isinstance(item, np.ndarray):
        image = item
        if not _is_rgb(image):
            raise OptionError("frames", f"item {k} is {_described(image)}, not an (H, W, 3) "
                              "uint8 image")
    else:
        raise OptionError("frames", f"item {k} is {_shown(item)}, not a skinrender.Frame "
                          "(what skinrender.render yields) nor an (H, W, 3) uint8 image")
    if size is not None and (image.shape[1], image.shape[0]) != tuple(size):
        raise OptionError("frames", f"item {k} is {image.shape[1]}x{image.shape[0]}, and "
                          f"the first was {size[0]}x{size[1]}: every frame has one size")
    return item


def _is_rgb(image) -> bool:
    import numpy as np

    return isinstance(image, np.ndarray) and image.dtype == np.uint8 and image.ndim == 3 \
        and image.shape[2] == 3


def _described(image) -> str:
    import numpy as np

    if isinstance(image, np.ndarray):
        return f"a {image.dtype} array of shape {image.shape}"
    return _shown(image)


def frames_argument(value):
    """An iterator over ``value`` (the frames given to ``write``), or OptionError."""
    if isinstance(value, (str, bytes, dict)) or value is None:
        raise OptionError("frames", f"{_shown(value)} is not frames: give what "
                          "skinrender.render returns, or Frames or (H, W, 3) uint8 images")
    try:
        return iter(value)
    except TypeError:
        raise OptionError("frames", f"{_shown(value)} is not frames: give what "
                          "skinrender.render returns, or Frames or (H, W, 3) uint8 "
                          "images") from None


def _shown(value) -> str:
    text = repr(value)
    if len(text) > 60:
        text = text[:57] + "..."
    return f"{text} ({type(value).__name__})" if not isinstance(value, str) else text
