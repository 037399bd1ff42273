"""Options and argument checks that several commands share."""

from __future__ import annotations

import re
from fractions import Fraction
from pathlib import Path

import click


MAX_SIZE = 8192
# The largest frame drawn (--size times --ssaa): Mesa's llvmpipe renders up to 16384.
MAX_RENDER_SIZE = 16384
SSAA_FACTORS = ("1", "2", "3")
# GIF delays are whole centiseconds up to 65535, and browsers slow delays under 2 cs to 10.
MIN_FPS = 0.01
MAX_GIF_FPS = 50
MAX_VIDEO_FPS = 240
DEFAULT_MODEL = "ogre"
FILE_SUFFIXES = (".gif", ".mp4", ".webm")   # one file for the whole animation
# The NTSC family N/1.001, which 29.97, 23.976 (or 23.98), 59.94 ... mean.
NTSC_RATES = [Fraction(n * 1000, 1001) for n in (24, 30, 48, 60, 120, 240)]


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


class FrameRate(click.ParamType):
    """Frames per second as an exact fraction: ``30``, ``12.5`` (25/2), ``30000/1001``;
    29.97, 23.976 (or 23.98), 59.94, 47.952, 119.88 and 239.76 mean N/1.001 exactly."""

    name = "FPS"

    def __init__(self, min: float = MIN_FPS, max: float = MAX_VIDEO_FPS):
        self.bounds = f"{min:g} to {max:g}"
        self.min, self.max = Fraction(str(min)), Fraction(str(max))

    def convert(self, value, param, ctx):
        if isinstance(value, Fraction):
            return value
        text = str(value).strip()
        try:
            rate = Fraction(text)            # the decimal as written, not a binary float
        except (ValueError, ZeroDivisionError):
            self.fail(f"{value!r} is not a frame rate like 30, 12.5 or 30000/1001", param, ctx)
        if not self.min <= rate <= self.max:
            self.fail(f"{text} is not {self.bounds} frames per second", param, ctx)
        return ntsc_rate(text, rate)


def ntsc_rate(text: str, rate: Fraction) -> Fraction:
    """N/1.001 where ``text`` is that rate rounded to 2 or more decimals, else ``rate``."""
    decimals = len(text.partition(".")[2]) if re.fullmatch(r"\d+\.\d+", text) else 0
    if decimals >= 2:
        for ntsc in NTSC_RATES:
            if round(ntsc, decimals) == rate:
                return ntsc
    return rate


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


def crf_option(f):
    return click.option("--crf", type=click.IntRange(min=0), default=None, metavar="N",
                        help="Video quality, lower is better: H.264 0-51 (default 20), VP9 "
                             "0-63 (default 32).")(f)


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


class ViewAngles(click.ParamType):
    """``AZIMUTH,ELEVATION`` in degrees: any finite azimuth, an elevation strictly between
    -90 and 90 (straight above or below, the camera's up is undefined)."""

    name = "AZIMUTH,ELEVATION"

    def convert(self, value, param, ctx):
        if isinstance(value, tuple):
            return value
        words = str(value).split(",")
        try:
            azimuth, elevation = (float(w) for w in words)
        except ValueError:
            self.fail(f"{value!r} is not two angles in degrees like 45,20", param, ctx)
        if not all(abs(a) < float("inf") for a in (azimuth, elevation)):
            self.fail(f"{value!r}: the angles must be finite numbers", param, ctx)
        if not -90 < elevation < 90:
            self.fail(f"{value!r}: the elevation must be between -90 and 90 degrees "
                      "(exclusive)", param, ctx)
        return azimuth, elevation


MAX_VIEWS = 360


def dataset_options(f):
    """--view, --views and the dataset outputs of walk and play."""
    f = click.option("--annotations", metavar="OUT.json", default=None,
                     help="Write the camera and the joints (3D, 2D, visible) of every frame "
                          "to this JSON file (needs PNG frames).")(f)
    f = click.option("--mask", is_flag=True,
                     help="Write frame_0000_mask.png beside each frame: 255 where the model "
                          "is, else 0 (needs PNG frames).")(f)
    f = click.option("--depth", is_flag=True,
                     help="Write frame_0000_depth.npy beside each frame: float32 distances "
                          "from the camera plane in the model's units, 0 where no surface "
                          "is (needs PNG frames).")(f)
    f = click.option("--views", type=click.IntRange(1, MAX_VIEWS), default=None, metavar="K",
                     help="Render every frame from K cameras evenly around the model (from "
                          "--view on), into OUT's view0/ ... view<K-1>/ (needs PNG "
                          "frames).")(f)
    f = click.option("--view", "view_angles", type=ViewAngles(), default=None,
                     help="The camera's direction from the model's centre, in degrees: "
                          "azimuth about the vertical from the front (+z) towards +x, and "
                          "elevation [default: the (2, 1, 2) view, 45,19.47].")(f)
    return f


def check_dataset(target: Path, views: int | None, depth: bool, mask: bool,
                  annotations: str | None):
    """The dataset outputs asked for, checked against OUT (they need PNG frames): a
    :class:`.render.DatasetOutputs`, or None when none is."""
    from .render import DatasetOutputs

    asked = [name for name, given in (("--views", views is not None), ("--depth", depth),
                                      ("--mask", mask), ("--annotations", annotations))
             if given]
    if not asked:
        return None
    suffix = target.suffix.lower()
    if suffix in FILE_SUFFIXES:
        kind = "a GIF" if suffix == ".gif" else "a video"
        raise click.BadParameter(f"needs PNG frames (OUT a folder or a pattern such as "
                                 f"frame_%04d.png), and {str(target)!r} is {kind}",
                                 param_hint=" and ".join(f"'{name}'" for name in asked))
    path = None
    if annotations is not None:
        if Path(annotations).suffix.lower() != ".json":
            raise click.BadParameter(f"{annotations!r} is not a .json file name",
                                     param_hint="'--annotations'")
        path = check_output_folder(annotations, "'--annotations'")
    return DatasetOutputs(by_view=views is not None, depth=depth, mask=mask, annotations=path)


def view_directions(view_angles, views: int | None) -> tuple:
    """The unit directions of --view and --views: () for the homework's one view."""
    if view_angles is None and views is None:
        return ()
    from ..rendering.camera import VIEW_DIRECTION, view_direction, views_around

    base = VIEW_DIRECTION if view_angles is None else view_direction(*view_angles)
    return tuple(tuple(float(c) for c in d) for d in views_around(base, views or 1))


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


def looks_like_output(text: str) -> bool:
    return Path(text).suffix.lower() in (".png", ".obj", *FILE_SUFFIXES) \
        or is_folder(Path(text)) or text.endswith(("/", "\\"))


def check_output_folder(out: str, param_hint: str = "OUT") -> Path:
    """OUT as a file to write: its folder exists and it is not a folder itself."""
    path = Path(out)
    parent = path.parent
    if not is_folder(parent, param_hint):
        raise click.BadParameter(f"folder {str(parent)!r} does not exist", param_hint=param_hint)
    if is_folder(path, param_hint):
        raise click.BadParameter(f"{out!r} is a folder, not a file", param_hint=param_hint)
    return path


def is_folder(path: Path, param_hint: str = "OUT") -> bool:
    """Path.is_dir, with a name the system refuses (over 255 bytes, say) a usage error."""
    try:
        return path.is_dir()
    except OSError as e:
        raise click.BadParameter(f"{str(path)!r}: {e.strerror or e}", param_hint=param_hint)


def walk_target(out: str) -> Path:
    """Check OUT for walk: a ``.gif``, ``.mp4`` or ``.webm`` file, an existing folder, or
    a ``%d`` pattern ending ``.png``."""
    path = Path(out)
    if path.suffix.lower() in FILE_SUFFIXES:
        return check_output_folder(out)         # a folder named x.gif is refused now
    if is_folder(path):
        return path
    if out.endswith(("/", "\\")):
        raise click.BadParameter(f"folder {out!r} does not exist", param_hint="OUT")
    check_output_folder(out)
    if path.suffix.lower() == ".png":
        from ..output import FRAME_PATTERN

        if len(FRAME_PATTERN.findall(path.name)) == 1 and "%" not in FRAME_PATTERN.sub("", path.name):
            return path
        raise click.BadParameter(f"{out!r}: PNG frames need a folder or a pattern with one "
                                 "frame number such as walk_%03d.png", param_hint="OUT")
    raise click.BadParameter(f"{out!r}: unknown output type (use a .gif, .mp4 or .webm file, "
                             "a folder, or a pattern such as walk_%03d.png)", param_hint="OUT")


def check_output_settings(target: Path, fps: Fraction, size: tuple[int, int],
                          crf: int | None) -> None:
    """What the output type allows: GIF's rates, a video's CRF scale and H.264's even
    sizes; --crf only for a video."""
    suffix = target.suffix.lower()
    if suffix == ".gif" and fps > MAX_GIF_FPS:
        raise click.BadParameter(f"{fps_text(fps)} is too fast for a GIF (at most "
                                 f"{MAX_GIF_FPS}: its delays are whole centiseconds; .mp4 and "
                                 f".webm take up to {MAX_VIDEO_FPS})", param_hint="'--fps'")
    if suffix not in (".mp4", ".webm"):
        if crf is not None:
            raise click.BadParameter("only a .mp4 or .webm OUT has a CRF",
                                     param_hint="'--crf'")
        return
    from ..errors import SkinrenderError
    from ..output.video import VIDEO_FORMATS, check_video_size

    spec = VIDEO_FORMATS[suffix]
    if crf is not None and crf > spec.max_crf:
        raise click.BadParameter(f"{crf} is past {spec.label}'s scale, 0 (best) to "
                                 f"{spec.max_crf}", param_hint="'--crf'")
    try:
        check_video_size(target, *size)
    except SkinrenderError as e:
        raise click.BadParameter(str(e), param_hint="'--size'") from None


def fps_text(fps: Fraction) -> str:
    return str(fps.numerator) if fps.denominator == 1 else f"{fps} ({float(fps):.6g})"


# ctx.meta key: a model loader that replaces load_model for this command. ``skinrender
# batch`` passes its workers' model cache, and for its checks before anything runs one
# that stops the command here, where its checks of the options end and its work begins.
LOADER = "skinrender.loader"


def load(model_name: str):
    """The model, its loader's notices told once on stderr (``skinrender: note: ...``)."""
    ctx = click.get_current_context(silent=True)
    load_model = ctx.meta.get(LOADER) if ctx is not None else None
    if load_model is None:
        from ..loading import load_model

    model = load_model(model_name)
    for notice in model.notices:
        click.echo(f"skinrender: note: {model.source}: {notice}", err=True)
    return model
