"""Options and argument checks that several commands share.

The values are parsed by the API's parsers (:mod:`..api.options`), so that a command line
and a script mean the same by every value; click only reads the words.
"""

from __future__ import annotations

import click

from ..api.options import (MATERIALS, OptionError, check_ssaa, parse_fps, parse_size,
                           parse_view)
from ..api.targets import looks_like_output

SSAA_FACTORS = ("1", "2", "3")
DEFAULT_MODEL = "ogre"


class ApiType(click.ParamType):
    """A click type that reads a value with one of the API's parsers."""

    def __init__(self, name: str, parse):
        self.name, self._parse = name, parse

    def convert(self, value, param, ctx):
        try:
            return self._parse(value)
        except OptionError as e:
            self.fail(e.problem, param, ctx)


def SizeType() -> ApiType:  # noqa: N802  (a type, as click's are)
    """``WxH`` in pixels, e.g. 800x600."""
    return ApiType("WxH", parse_size)


def ViewAngles() -> ApiType:  # noqa: N802
    """``AZIMUTH,ELEVATION`` in degrees."""
    return ApiType("AZIMUTH,ELEVATION", parse_view)


def FrameRate(high: float | None = None) -> ApiType:  # noqa: N802
    """Frames per second as an exact fraction (see :func:`..api.options.parse_fps`)."""
    return ApiType("FPS", parse_fps if high is None else lambda v: parse_fps(v, high=high))


class FiniteFloat(click.FloatRange):
    """A float range that also refuses nan and inf (click's FloatRange lets nan through)."""

    def convert(self, value, param, ctx):
        number = super().convert(value, param, ctx)
        if number != number or number in (float("inf"), float("-inf")):
            self.fail(f"{value!r} is not a finite number", param, ctx)
        return number

    def _describe_range(self) -> str:
        """No range at all shows none (click would show "x<=None")."""
        if self.min is None and self.max is None:
            return ""
        return super()._describe_range()


def model_option(f):
    from .human import human_options

    f = betas_option(f)
    return click.option("--model", "model_name", default=DEFAULT_MODEL, show_default=True,
                        metavar="NAME|DIR|FILE",
                        help="A bundled model (ogre, capsule, fish), human (a person: see "
                             "--body), a model folder, a .glb or .gltf file, a .bvh take "
                             "(drawn as bones), or a SMPL, SMPL-H or SMPL-X body model "
                             "(.npz, .pkl, or a folder of them).")(human_options(f))


# ctx.meta key: the --betas of the command's model (applied as it loads, see load).
BETAS = "skinrender.betas"


def _keep_betas(ctx, param, value):
    if value is not None:
        ctx.meta[BETAS] = value


def betas_option(f):
    """--betas: a SMPL-family model's shape, kept for :func:`load` (no parameter)."""
    from ..api.load import parse_betas

    return click.option("--betas", type=ApiType("B0,B1,...", parse_betas), default=None,
                        expose_value=False, callback=_keep_betas, metavar="B0,B1,...",
                        help="A SMPL, SMPL-H or SMPL-X model's shape coefficients (they "
                             "win over a motion file's betas).")(f)


def clip_option(help_text: str = "A clip by name or by index as 'info' lists it "
                                 "(default: the first)."):
    return click.option("--clip", "clip_key", default=None, metavar="NAME|INDEX",
                        help=help_text)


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
    return click.option("--material", type=click.Choice(list(MATERIALS)), default="model",
                        show_default=True,
                        help="model: the model's own colours (a folder's colors.dmat, a "
                             "glTF file's materials); grey: the homework's grey.")(f)


def ssaa_option(f):
    return click.option("--ssaa", type=click.Choice(SSAA_FACTORS), default="1",
                        show_default=True,
                        help="Smooth edges: render at N times the size and average down "
                             "(1: off).")(f)


def motion_options(f):
    """--motion, --motion-clip, --map and --no-foot-lock: another file's motion on the
    model."""
    f = click.option("--no-foot-lock", "no_foot_lock", is_flag=True,
                     help="Let retargeted feet follow the angles (they may slide) instead "
                          "of holding a foot still where --motion's is planted.")(f)
    f = click.option("--map", "map_path", default=None, metavar="MAP.json",
                     help="Joint pairs {\"source joint\": \"model joint\"} that override or "
                          "complete the matching of --motion's joints.")(f)
    f = click.option("--motion-clip", "motion_clip", default=None, metavar="NAME|INDEX",
                     help="The clip of --motion's file (default: the first).")(f)
    return click.option("--motion", default=None, metavar="FILE",
                        help="Another file's motion (a .bvh, or a clip of a .glb/.gltf, "
                             "also one with no mesh) played on the model, retargeted where "
                             "the rigs differ.")(f)


def up_option(f):
    return click.option("--up", type=click.Choice(["y", "z"]), default="y", show_default=True,
                        help="The model's up axis: y (glTF's), or z, turned upright (+z up, "
                             "its -y front towards the camera's side of +z).")(f)


def look_options(f):
    """--material, --floor and --ssaa: how the picture looks (see the docs' costs)."""
    f = ssaa_option(f)
    f = click.option("--floor", is_flag=True,
                     help="A floor under the lowest point of the animation, with the key "
                          "light's shadow.")(f)
    return material_option(f)


def weights_value(weights_joint: str | None):
    """--weights as the API takes it: True for every joint, else the joint given."""
    return True if weights_joint == ALL_JOINTS else weights_joint


def weights_and_out(weights_joint: str | None, out: str | None) -> tuple[str | None, str]:
    """Undo click's reading of ``--weights OUT`` as a joint named OUT (OUT is optional
    to click only so that this works)."""
    if out is not None:
        return weights_joint, out
    if weights_joint not in (None, ALL_JOINTS) and looks_like_output(weights_joint):
        return ALL_JOINTS, weights_joint
    raise click.UsageError("Missing argument 'OUT'.")


def ssaa_factor(size: tuple[int, int], ssaa: str) -> int:
    """--ssaa as a number, refused where the supersampled frame is too large."""
    return check_ssaa(size, int(ssaa))


# ctx.meta key: a model loader that replaces load_model for this command. ``skinrender
# batch`` passes its workers' model cache, and for its checks before anything runs one
# that stops the command here, where its checks of the options end and its work begins.
LOADER = "skinrender.loader"
# ctx.meta key: what the command writes (output.targets entries), set as it loads its
# model: the batch's checks compare the outputs of all its jobs.
WRITES = "skinrender.writes"


def load(model_name: str, writes: tuple = (), motion: bool = False):
    """The model, its loader's notices told once on stderr (``skinrender: note: ...``);
    ``writes``: the command's outputs (:mod:`..output.targets`), refused (a usage error)
    where one would write over a file the model was read from; ``motion``: a file whose
    motion only is used (what it would draw goes untold)."""
    ctx = click.get_current_context(silent=True)
    load_model = None
    if ctx is not None:
        if not motion:
            ctx.meta[WRITES] = tuple(writes)
        load_model = ctx.meta.get(LOADER)
    if load_model is None:
        from ..api import load as load_model

    model = load_model(model_name)
    if not motion and ctx is not None and ctx.meta.get(BETAS) is not None:
        from ..api.load import shaped

        model = shaped(model, ctx.meta[BETAS])
    from ..api.targets import refuse_inputs

    refuse_inputs(writes, (f"the motion {model.source}", model.inputs) if motion else model)
    from ..gltf.loader import BONES_NOTICE

    for notice in model.notices:
        if not (motion and notice == BONES_NOTICE):
            click.echo(f"skinrender: note: {model.source}: {notice}", err=True)
    return model


def motion_loader(writes: tuple = ()):
    """A loader of --motion files, as :func:`load` loads a model (``writes`` refused over
    its files too)."""
    return lambda name: load(name, writes, motion=True)
