"""What a command writes to: OUT checked before anything renders (its type, folder and
name), the frame rate and video quality, and the dataset options that need PNG frames."""

from __future__ import annotations

import os
import re
from fractions import Fraction
from pathlib import Path

import click

# GIF delays are whole centiseconds up to 65535, and browsers slow delays under 2 cs to 10.
MIN_FPS = 0.01
MAX_GIF_FPS = 50
MAX_VIDEO_FPS = 240
FILE_SUFFIXES = (".gif", ".mp4", ".webm")   # one file for the whole animation
# The NTSC family N/1.001, which 29.97, 23.976 (or 23.98), 59.94 ... mean.
NTSC_RATES = [Fraction(n * 1000, 1001) for n in (24, 30, 48, 60, 120, 240)]
MAX_VIEWS = 360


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


def crf_option(f):
    return click.option("--crf", type=click.IntRange(min=0), default=None, metavar="N",
                        help="Video quality, lower is better: H.264 0-51 (default 20), VP9 "
                             "0-63 (default 32).")(f)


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
    """Check OUT for walk: a ``.gif``, ``.mp4`` or ``.webm`` file, a folder (a new one
    when OUT ends with a slash and its parent exists), or a ``%d`` pattern ending
    ``.png``."""
    path = Path(out)
    if path.suffix.lower() in FILE_SUFFIXES:
        return check_output_folder(out)         # a folder named x.gif is refused now
    if is_folder(path):
        return path
    if out.endswith(("/", "\\")):
        return new_folder(out)
    check_output_folder(out)
    if path.suffix.lower() == ".png":
        from ..output import FRAME_PATTERN

        name = path.name
        if len(FRAME_PATTERN.findall(name)) == 1 and "%" not in FRAME_PATTERN.sub("", name):
            return path
        raise click.BadParameter(f"{out!r}: PNG frames need a folder or a pattern with one "
                                 "frame number such as walk_%03d.png", param_hint="OUT")
    raise click.BadParameter(f"{out!r}: unknown output type (use a .gif, .mp4 or .webm file, "
                             "a folder, or a pattern such as walk_%03d.png)", param_hint="OUT")


def new_folder(out: str) -> Path:
    """OUT, ending with a slash, as a folder to make: its parent exists, nothing is in its
    place, and its name is no frame pattern (which the PNG writers would take it for)."""
    from ..output import FRAME_PATTERN

    path = Path(out)
    check_output_folder(out.rstrip("/\\"))
    if os.path.lexists(path):
        raise click.BadParameter(f"{out!r} is not a folder", param_hint="OUT")
    if FRAME_PATTERN.search(path.name):
        raise click.BadParameter(f"{out!r}: a new folder's name has no frame number "
                                 "(for a pattern, leave out the slash)", param_hint="OUT")
    return path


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


def refuse_inputs(model, writes) -> None:
    """A usage error (exit 2: the command line names one file as the model's and as an
    output) when an output would write over a file that the model was read from: the same
    file (links followed), or one at the same place."""
    from ..output.targets import Sequence, input_clash

    found = input_clash(writes, model.inputs)
    if found is None:
        return
    entry, path, read = found
    how = ""
    if isinstance(entry, Sequence):
        how = f" (named by {entry.pattern!r})"
    elif os.path.abspath(path) != os.path.abspath(read.path):
        how = f" (the same file as {read.path})"
    raise click.BadParameter(f"{path!r}{how} is an input of the model {model.source}; "
                             "choose another name", param_hint=entry.option)
