"""Options and argument checks that several commands share."""

from __future__ import annotations

import re

import click

from .outputs import looks_like_output

MAX_SIZE = 8192
# The largest frame drawn (--size times --ssaa): Mesa's llvmpipe renders up to 16384.
MAX_RENDER_SIZE = 16384
SSAA_FACTORS = ("1", "2", "3")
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
                        help="A bundled model (ogre, capsule, fish), a model folder, or a .glb "
                             "or .gltf file.")(f)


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


def material_option(f):
    return click.option("--material", type=click.Choice(["model", "grey"]), default="model",
                        show_default=True,
                        help="model: the model's own colours (a folder's colors.dmat, a "
                             "glTF file's materials); grey: the homework's grey.")(f)


def ssaa_option(f):
    return click.option("--ssaa", type=click.Choice(SSAA_FACTORS), default="1",
                        show_default=True,
                        help="Smooth edges: render at N times the size and average down "
                             "(1: off).")(f)


def look_options(f):
    """--material, --floor and --ssaa: how the picture looks (see the README's costs)."""
    f = ssaa_option(f)
    f = click.option("--floor", is_flag=True,
                     help="A floor under the lowest point of the animation, with the key "
                          "light's shadow.")(f)
    return material_option(f)


def check_ssaa(size: tuple[int, int], ssaa: str) -> int:
    """The supersampling factor, refused where the supersampled frame is too large."""
    factor = int(ssaa)
    width, height = size
    if max(width, height) * factor > MAX_RENDER_SIZE:
        raise click.BadParameter(f"--size {width}x{height} at --ssaa {factor} would draw "
                                 f"{width * factor}x{height * factor} pixels; at most "
                                 f"{MAX_RENDER_SIZE} a side", param_hint="'--ssaa'")
    return factor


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
              skeleton: bool = False, weights_joint: str | None = None, directions=(),
              material: str = "model", floor: bool = False, ssaa: str = "1"):
    """The View that the common options describe, checked against the model;
    ``directions``: those of :func:`view_directions`."""
    from ..looks import ALL_JOINTS as ALL, View

    weights = None
    if weights_joint is not None:
        weights = ALL if weights_joint == ALL_JOINTS else joint_index(model, weights_joint)
    return View(size=size, backend=backend, method=method, orbit=camera == "orbit",
                skeleton=skeleton, weights=weights, directions=tuple(directions),
                material=material, floor=floor, ssaa=check_ssaa(size, ssaa))


def weights_and_out(weights_joint: str | None, out: str | None) -> tuple[str | None, str]:
    """Undo click's reading of ``--weights OUT`` as a joint named OUT (OUT is optional
    to click only so that this works)."""
    if out is not None:
        return weights_joint, out
    if weights_joint not in (None, ALL_JOINTS) and looks_like_output(weights_joint):
        return ALL_JOINTS, weights_joint
    raise click.UsageError("Missing argument 'OUT'.")


# ctx.meta key: a model loader that replaces load_model for this command. ``skinrender
# batch`` passes its workers' model cache, and for its checks before anything runs one
# that stops the command here, where its checks of the options end and its work begins.
LOADER = "skinrender.loader"
# ctx.meta key: what the command writes (output.targets entries), set as it loads its
# model: the batch's checks compare the outputs of all its jobs.
WRITES = "skinrender.writes"


def load(model_name: str, writes: tuple = ()):
    """The model, its loader's notices told once on stderr (``skinrender: note: ...``);
    ``writes``: the command's outputs (:mod:`..output.targets`), refused (a usage error)
    where one would write over a file the model was read from."""
    ctx = click.get_current_context(silent=True)
    load_model = None
    if ctx is not None:
        ctx.meta[WRITES] = tuple(writes)
        load_model = ctx.meta.get(LOADER)
    if load_model is None:
        from ..loading import load_model

    model = load_model(model_name)
    from .outputs import refuse_inputs

    refuse_inputs(model, writes)
    for notice in model.notices:
        click.echo(f"skinrender: note: {model.source}: {notice}", err=True)
    return model


def frame_options(f):
    """What walk and play share after their timing options: the size and backend, the
    skinning method, the views, the cameras and dataset outputs, the look, --jobs,
    --quiet and OUT."""
    from .outputs import dataset_options

    f = click.argument("out", metavar="OUT", required=False)(f)
    f = click.option("--quiet", "-q", is_flag=True, help="No progress bar.")(f)
    f = click.option("--jobs", "-j", type=click.IntRange(min=1), default=1, show_default=True,
                     help="Render in this many worker processes (same frames).")(f)
    f = look_options(f)
    f = dataset_options(f)
    f = view_options(f)
    f = method_option(f)
    return render_options()(f)
