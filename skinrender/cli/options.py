"""Options and argument checks that several commands share."""

from __future__ import annotations

import re
from pathlib import Path

import click


MAX_SIZE = 8192
# GIF delays are whole centiseconds up to 65535, and browsers slow delays under 2 cs to 10.
MIN_FPS = 0.01
MAX_GIF_FPS = 50
DEFAULT_MODEL = "ogre"


class SizeType(click.ParamType):
    """``WxH`` in pixels, e.g. 800x600."""

    name = "WxH"

    def convert(self, value, param, ctx):
        if isinstance(value, tuple):
            return value
        match = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", str(value))
        if not match:
            self.fail(f"{value!r} is not a size like 800x600", param, ctx)
        width, height = int(match[1]), int(match[2])
        if not (1 <= width <= MAX_SIZE and 1 <= height <= MAX_SIZE):
            self.fail(f"{value!r}: width and height must be 1 to {MAX_SIZE} pixels", param, ctx)
        return width, height


class FiniteFloat(click.FloatRange):
    """A float range that also refuses nan and inf (click's FloatRange lets nan through)."""

    def convert(self, value, param, ctx):
        number = super().convert(value, param, ctx)
        if number != number or number in (float("inf"), float("-inf")):
            self.fail(f"{value!r} is not a finite number", param, ctx)
        return number


def model_option(f):
    return click.option("--model", "model_name", default=DEFAULT_MODEL, show_default=True,
                        metavar="NAME|DIR|FILE",
                        help="A bundled model (capsule, ogre), a model folder, or a .glb or "
                             ".gltf file.")(f)


def clip_option(help_text: str = "A clip by name or by index as 'info' lists it "
                                 "(default: the first)."):
    return click.option("--clip", "clip_key", default=None, metavar="NAME|INDEX",
                        help=help_text)


def pick_clip(model, key: str | None, param_hint: str = "'--clip'"):
    """The clip ``key`` names (the first without one), else a usage error listing them."""
    if not model.clips:
        raise click.BadParameter(f"{model.name} has no animation clips", param_hint=param_hint)
    if key is None:
        return model.clips[0]
    try:
        return model.clip(key)
    except KeyError:
        listed = ", ".join(f"{i}: {c.name or '(unnamed)'}" for i, c in enumerate(model.clips))
        raise click.BadParameter(f"{key!r} is not a clip of {model.name}; its clips are "
                                 f"{listed}", param_hint=param_hint) from None


def render_options(size: str = "800x600", size_help: str = "Image size in pixels."):
    def decorate(f):
        f = click.option("--backend", type=click.Choice(["auto", "egl", "osmesa"]),
                         default="auto", show_default=True,
                         help="OpenGL backend; auto tries EGL, then OSMesa.")(f)
        return click.option("--size", type=SizeType(), default=size, show_default=True,
                            help=size_help)(f)
    return decorate


def method_option(f):
    return click.option("--method", type=click.Choice(["lbs", "dqs"]), default="lbs",
                        show_default=True,
                        help="Skinning: linear blend (lbs) or dual quaternion (dqs).")(f)


ALL_JOINTS = ""   # --weights given without a joint


def view_options(f):
    f = click.option("--camera", type=click.Choice(["fixed", "orbit"]), default="fixed",
                     show_default=True,
                     help="fixed: the (2, 1, 2) view; orbit: circle the model once a walk "
                          "cycle (a still uses the orbit's first view).")(f)
    f = click.option("--weights", "weights_joint", is_flag=False, flag_value=ALL_JOINTS,
                     default=None, metavar="[JOINT]",
                     help="Colour the mesh by its skinning weights, or by one joint's "
                          "weights (a name or an index) as a heat map.")(f)
    f = click.option("--skeleton", is_flag=True,
                     help="Draw the joints and bones over the mesh.")(f)
    return f


def joint_index(model, text: str) -> int:
    """A joint by name or index, else a usage error that lists the choices."""
    names = model.joint_names
    if text in names:
        return names.index(text)
    if text.isdigit() and int(text) < model.joint_count:
        return int(text)
    raise click.BadParameter(f"{text!r} is not a joint of {model.name}; give a name or an "
                             f"index 0..{model.joint_count - 1}: {', '.join(names)}",
                             param_hint="'--weights'")


def make_view(model, size, backend: str = "auto", method: str = "lbs", camera: str = "fixed",
              skeleton: bool = False, weights_joint: str | None = None):
    """The View that the common options describe, checked against the model."""
    from ..frames import ALL_JOINTS as ALL, View

    weights = None
    if weights_joint is not None:
        weights = ALL if weights_joint == ALL_JOINTS else joint_index(model, weights_joint)
    return View(size=size, backend=backend, method=method, orbit=camera == "orbit",
                skeleton=skeleton, weights=weights)


def weights_and_out(weights_joint: str | None, out: str | None) -> tuple[str | None, str]:
    """Undo click's reading of ``--weights OUT`` as a joint named OUT (OUT is optional
    to click only so that this works)."""
    if out is not None:
        return weights_joint, out
    if weights_joint not in (None, ALL_JOINTS) and looks_like_output(weights_joint):
        return ALL_JOINTS, weights_joint
    raise click.UsageError("Missing argument 'OUT'.")


def looks_like_output(text: str) -> bool:
    return Path(text).suffix.lower() in (".png", ".gif", ".obj") or Path(text).is_dir() \
        or text.endswith(("/", "\\"))


def check_output_folder(out: str, param_hint: str = "OUT") -> Path:
    """OUT as a file to write: its folder exists and it is not a folder itself."""
    path = Path(out)
    parent = path.parent
    if not parent.is_dir():
        raise click.BadParameter(f"folder {str(parent)!r} does not exist", param_hint=param_hint)
    if path.is_dir():
        raise click.BadParameter(f"{out!r} is a folder, not a file", param_hint=param_hint)
    return path


def walk_target(out: str) -> Path:
    """Check OUT for walk: ``*.gif``, an existing folder, or a ``%d`` pattern ending ``.png``."""
    path = Path(out)
    if path.is_dir():
        return path
    if out.endswith(("/", "\\")):
        raise click.BadParameter(f"folder {out!r} does not exist", param_hint="OUT")
    check_output_folder(out)
    if path.suffix.lower() == ".gif":
        return path
    if path.suffix.lower() == ".png":
        from ..output import FRAME_PATTERN

        if len(FRAME_PATTERN.findall(path.name)) == 1 and "%" not in FRAME_PATTERN.sub("", path.name):
            return path
        raise click.BadParameter(f"{out!r}: PNG frames need a folder or a pattern with one "
                                 "frame number such as walk_%03d.png", param_hint="OUT")
    raise click.BadParameter(f"{out!r}: unknown output type (use a .gif file, a folder, or a "
                             "pattern such as walk_%03d.png)", param_hint="OUT")


def load(model_name: str):
    """The model, its loader's notices told once on stderr (``skinrender: note: ...``)."""
    from ..loading import load_model

    model = load_model(model_name)
    for notice in model.notices:
        click.echo(f"skinrender: note: {model.source}: {notice}", err=True)
    return model
