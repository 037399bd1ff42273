"""``skinrender export``: the model, its rig and its animation as one glTF 2.0 asset."""

from __future__ import annotations

from pathlib import Path

import click

from .main import main
from .options import FiniteFloat, load, method_option, model_option
from .outputs import MIN_FPS, check_output_folder

MAX_FRAMES = 100_000
MAX_FPS = 1000
MAX_CYCLES = 1e6
WALK_OPTIONS = ("frames", "fps", "cycles")


@main.command("export")
@model_option
@click.option("--frames", type=click.IntRange(min=1, max=MAX_FRAMES), default=60,
              show_default=True, help="Frames of the walk clip (it gets one key more, "
                                      "equal to the first, so that it loops).")
@click.option("--fps", type=FiniteFloat(min=MIN_FPS, max=MAX_FPS), default=30,
              show_default=True, help="Frames per second: frame k is keyed at k / fps seconds.")
@click.option("--cycles", type=FiniteFloat(min=0, min_open=True, max=MAX_CYCLES), default=1.0,
              show_default=True, help="Walk cycles over all frames (whole numbers loop).")
@method_option
@click.argument("out", metavar="OUT.glb|OUT.gltf")
def export_command(model_name, frames, fps, cycles, method, out):
    """Write the model with its skeleton, skin and animation to OUT.glb (one file) or
    OUT.gltf (with OUT.bin beside it): the walk as the clip 'walk' (frame k of
    'skinrender walk --frames N --cycles C' at k / fps seconds) and each key pose as a
    clip 'pose1', 'pose2', ...; a glTF file keeps its own clips.
    """
    if method == "dqs":
        raise click.BadParameter("glTF has no dual quaternion skinning (engines skin with "
                                 "linear blending): export writes lbs only",
                                 param_hint="'--method'")
    path = export_target(out)
    from ..export import export_gltf
    from ..output.targets import gltf_writes

    model = load(model_name, gltf_writes(path))
    if model.kind != "folder":
        given = [f"--{name}" for name in WALK_OPTIONS if _given(name)]
        if given:
            verb = "applies" if len(given) == 1 else "apply"
            click.echo(f"skinrender: note: {model.source}: {' and '.join(given)} {verb} to "
                       "model folders; a glTF file is exported with its own clips", err=True)
    export_gltf(model, path, frames=frames, fps=fps, cycles=cycles)


def export_target(out: str) -> Path:
    """OUT checked before any work: a .glb or .gltf in an existing folder, and for a .gltf
    no folder where its .bin goes."""
    path = check_output_folder(out)
    suffix = path.suffix.lower()
    if suffix not in (".glb", ".gltf"):
        raise click.BadParameter(f"{out!r}: unknown output type (use .glb, or .gltf for "
                                 "JSON with a .bin beside it)", param_hint="OUT")
    if suffix == ".gltf":
        buffer = path.with_suffix(".bin")
        if buffer.is_dir():
            raise click.BadParameter(f"{str(buffer)!r}, where the buffer of {out!r} goes, is "
                                     "a folder", param_hint="OUT")
    return path


def _given(name: str) -> bool:
    source = click.get_current_context().get_parameter_source(name)
    return source is not None and source.name not in ("DEFAULT", "DEFAULT_MAP")
