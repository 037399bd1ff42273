"""The ``skinrender`` command line: walk, pose, compare, info and build-assets.

Heavy modules (numpy's users, pyrender) are imported inside the commands, so that
``skinrender --help`` answers at once.
"""

from __future__ import annotations

import re
import signal
import sys
from pathlib import Path

import click

from .errors import SkinrenderError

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
                        metavar="NAME|DIR",
                        help="A bundled model (capsule, ogre) or a model folder.")(f)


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
    if text in model.joint_names:
        return model.joint_names.index(text)
    if text.isdigit() and int(text) < model.joint_count:
        return int(text)
    raise click.BadParameter(f"{text!r} is not a joint of {model.name}; give a name or an "
                             f"index 0..{model.joint_count - 1}: {', '.join(model.joint_names)}",
                             param_hint="'--weights'")


def require_step_pose(model, model_name: str) -> None:
    """The walk and --t blend towards pose 2: name the file when it is missing."""
    if model.pose_count < 2:
        from .model import resolve_model

        raise SkinrenderError(f"{resolve_model(model_name) / 'pose.dmat'}: only the rest "
                              "pose; the walk needs pose 2 (and pose 3 for the back swing)")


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


def weights_view(model, weights_joint: str | None):
    """(V, 3) vertex colours for --weights [JOINT], or None without it."""
    if weights_joint is None:
        return None
    from .overlays import weights_view_colours

    joint = None if weights_joint == ALL_JOINTS else joint_index(model, weights_joint)
    return weights_view_colours(model.weights, joint)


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
        from .output import FRAME_PATTERN

        if len(FRAME_PATTERN.findall(path.name)) == 1 and "%" not in FRAME_PATTERN.sub("", path.name):
            return path
        raise click.BadParameter(f"{out!r}: PNG frames need a folder or a pattern with one "
                                 "frame number such as walk_%03d.png", param_hint="OUT")
    raise click.BadParameter(f"{out!r}: unknown output type (use a .gif file, a folder, or a "
                             "pattern such as walk_%03d.png)", param_hint="OUT")


class Main(click.Group):
    """Turns SkinrenderError, usage errors and interruptions into one-line messages."""

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True,
             **extra):
        if not standalone_mode:
            return super().main(args, prog_name, complete_var, False, **extra)
        try:
            code = super().main(args, prog_name, complete_var, False, **extra)
        except click.UsageError as e:
            hint = f" (try '{e.ctx.command_path} --help')" if e.ctx is not None else ""
            click.echo(f"skinrender: error: {e.format_message().rstrip('.')}{hint}", err=True)
            sys.exit(e.exit_code)
        except click.ClickException as e:
            click.echo(f"skinrender: error: {e.format_message()}", err=True)
            sys.exit(e.exit_code)
        except click.Abort:
            click.echo("skinrender: interrupted, no output written", err=True)
            sys.exit(130)
        sys.exit(code if isinstance(code, int) else 0)

    def invoke(self, ctx):
        previous = signal.signal(signal.SIGTERM, _raise_interrupt)
        try:
            return super().invoke(ctx)
        except SkinrenderError as e:
            click.echo(f"skinrender: error: {e}", err=True)
            ctx.exit(1)
        except KeyboardInterrupt:
            click.echo("skinrender: interrupted, no output written", err=True)
            ctx.exit(130)
        finally:
            signal.signal(signal.SIGTERM, previous)


def _raise_interrupt(signum, frame):
    raise KeyboardInterrupt


class StopRequest:
    """Ctrl-C or SIGTERM during a walk: finish the frame in hand, then stop cleanly.

    Raising at once could land inside an OpenGL call and leave the context unusable for
    the cleanup; a second signal still stops at once.
    """

    SIGNALS = (signal.SIGINT, signal.SIGTERM)

    def __init__(self):
        self.requested = False

    def __enter__(self) -> "StopRequest":
        self._previous = {s: signal.signal(s, self._handle) for s in self.SIGNALS}
        return self

    def __exit__(self, *exc) -> None:
        for s, handler in self._previous.items():
            signal.signal(s, handler)

    def _handle(self, signum, frame) -> None:
        if self.requested:
            raise KeyboardInterrupt
        self.requested = True

    def check(self) -> None:
        """Raise KeyboardInterrupt if a stop was asked for."""
        if self.requested:
            raise KeyboardInterrupt


@click.group(cls=Main, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="skinrender", prog_name="skinrender")
def main():
    """Render skeletal animation offscreen: skinned models to GIFs and PNGs."""


@main.command()
@model_option
@click.option("--frames", type=click.IntRange(min=1), default=60, show_default=True,
              help="Frames in the animation.")
@click.option("--fps", type=FiniteFloat(min=MIN_FPS, max=MAX_GIF_FPS), default=30,
              show_default=True, help="Frames per second (GIF timing).")
@click.option("--cycles", type=FiniteFloat(min=0, min_open=True), default=1.0,
              show_default=True, help="Walk cycles over all frames (whole numbers loop).")
@render_options()
@method_option
@view_options
@click.option("--jobs", "-j", type=click.IntRange(min=1), default=1, show_default=True,
              help="Render in this many worker processes (same frames).")
@click.option("--quiet", "-q", is_flag=True, help="No progress bar.")
@click.argument("out", metavar="OUT", required=False)
def walk(model_name, frames, fps, cycles, size, backend, method, skeleton, weights_joint,
         camera, jobs, quiet, out):
    """Render the walk cycle to OUT: a looping .gif, a folder of PNGs, or walk_%03d.png."""
    weights_joint, out = weights_and_out(weights_joint, out)
    target = walk_target(out)
    from .model import load_model
    from .output import open_frame_writer
    from .pipeline import render_walk

    model = load_model(model_name)
    require_step_pose(model, model_name)
    colors = weights_view(model, weights_joint)
    show = not quiet and sys.stderr.isatty()
    writer = None
    try:
        writer = open_frame_writer(target, fps)
        with StopRequest() as stop, click.progressbar(
                length=frames, label="rendering", file=sys.stderr, hidden=not show) as bar:
            def progress(n: int) -> None:
                bar.update(n)
                stop.check()

            render_walk(model, writer, frames=frames, cycles=cycles, size=size,
                        backend=backend, orbit=camera == "orbit", progress=progress,
                        method=method, skeleton=skeleton, colors=colors, jobs=jobs)
        writer.close()
    except BaseException:
        if writer is not None:
            writer.abort()
        raise


@main.command()
@model_option
@click.option("--pose", "pose_number", type=click.IntRange(min=1), default=None,
              help="A key pose, counted from 1 (1 is the rest pose).")
@click.option("--t", "t", type=FiniteFloat(-1, 1), default=None,
              help="A point of the walk, -1 to 1 (as the walk's sin(phase)).")
@render_options()
@method_option
@view_options
@click.argument("out", metavar="OUT", required=False)
def pose(model_name, pose_number, t, size, backend, method, skeleton, weights_joint, camera,
         out):
    """Render one pose to OUT.png, or write the deformed mesh to OUT.obj."""
    weights_joint, out = weights_and_out(weights_joint, out)
    if (pose_number is None) == (t is None):
        raise click.UsageError("give exactly one of --pose K and --t T")
    path = check_output_folder(out)
    kind = path.suffix.lower()
    if kind not in (".png", ".obj"):
        raise click.BadParameter(f"{out!r}: unknown output type (use .png or .obj)",
                                 param_hint="OUT")
    if kind == ".obj" and (skeleton or weights_joint is not None or camera != "fixed"):
        raise click.UsageError("--skeleton, --weights and --camera apply to .png output only")
    from .animation import blend_pose, pose_rotations
    from .model import load_model

    model = load_model(model_name)
    if t is not None:
        require_step_pose(model, model_name)
    if pose_number is not None and pose_number > model.pose_count:
        raise click.BadParameter(f"{model.name} has poses 1..{model.pose_count}, not "
                                 f"{pose_number}", param_hint="'--pose'")
    rotations = pose_rotations(model.poses, pose_number) if pose_number is not None \
        else blend_pose(model.poses, t)
    if kind == ".obj":
        from .formats import write_obj
        from .pipeline import Skinner

        vertices, normals = Skinner(model, method).skin(rotations)
        what = f"pose {pose_number}" if pose_number is not None else f"t = {t:g}"
        write_obj(path, vertices, model.faces, normals,
                  header=f"{model.name} at {what}, skinned by skinrender ({method})")
    else:
        from .output import write_png
        from .pipeline import render_still

        colors = weights_view(model, weights_joint)
        write_png(path, render_still(model, rotations, size, backend, method=method,
                                     orbit=camera == "orbit", skeleton=skeleton,
                                     colors=colors))


@main.command()
@model_option
@render_options("320x240", "Size of each cell in pixels (at least 64x48).")
@click.argument("out", metavar="OUT.png")
def compare(model_name, size, backend, out):
    """Write a contact sheet to OUT.png: every key pose with LBS, with DQS, and the weights."""
    if size[0] < 64 or size[1] < 48:
        raise click.BadParameter(f"cells of {size[0]}x{size[1]} are too small for the labels "
                                 "(at least 64x48)", param_hint="'--size'")
    path = check_output_folder(out)
    if path.suffix.lower() != ".png":
        raise click.BadParameter(f"{out!r}: the sheet is a .png", param_hint="OUT.png")
    from .compare import compare_sheet
    from .model import load_model
    from .output import write_png

    write_png(path, compare_sheet(load_model(model_name), size, backend))


@main.command()
@model_option
def info(model_name):
    """Describe a model: vertices, faces, joints, poses, bounds."""
    import numpy as np

    from .model import load_model, resolve_model

    model = load_model(model_name)
    used = np.unique(model.faces)
    lo, hi = model.vertices.min(axis=0), model.vertices.max(axis=0)
    influences = int((model.weights > 0).sum(axis=1).max())
    click.echo(f"model     {model.name} ({resolve_model(model_name)})")
    click.echo(f"vertices  {len(model.vertices)} ({len(used)} used by faces)")
    click.echo(f"faces     {len(model.faces)} triangles")
    click.echo(f"joints    {model.joint_count} ({int((model.parents < 0).sum())} roots), "
               f"up to {influences} influences per vertex")
    click.echo(f"poses     {model.pose_count} (1 is the rest pose)")
    click.echo("bounds    min ({:.4g}, {:.4g}, {:.4g})  max ({:.4g}, {:.4g}, {:.4g})".format(*lo, *hi))
    click.echo(f"size      {hi[0] - lo[0]:.4g} x {hi[1] - lo[1]:.4g} x {hi[2] - lo[2]:.4g}")
    click.echo("skeleton")
    for j, (name, parent) in enumerate(zip(model.joint_names, model.parents)):
        parent_name = "-" if parent < 0 else model.joint_names[parent]
        click.echo(f"  {j:3d} {name:<16} parent {parent_name}")


@main.command("build-assets")
@click.argument("root", default="assets", metavar="[ROOT]")
@click.option("--only", multiple=True, help="Build only this model (repeatable).")
def build_assets_command(root, only):
    """Regenerate the bundled models under ROOT (default: assets)."""
    from .build import build_assets, builders

    unknown = sorted(set(only) - set(builders()))
    if unknown:
        raise click.BadParameter(f"no builder for {', '.join(unknown)} (there are: "
                                 f"{', '.join(builders())})", param_hint="'--only'")
    for folder in build_assets(root, list(only) or None):
        click.echo(f"wrote {folder}")
