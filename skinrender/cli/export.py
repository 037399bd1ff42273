"""``skinrender export``: the model, its rig and its animation as one glTF 2.0 asset."""

from __future__ import annotations

import click

from ..api.export import MAX_CYCLES, MAX_FPS, MAX_FRAMES
from ..api.options import MIN_FPS
from .main import main
from .options import (FiniteFloat, clip_option, load, method_option, model_option,
                      motion_loader, motion_options)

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
@clip_option("For OUT.bvh: the clip to write (default: the first).")
@motion_options
@method_option
@click.argument("out", metavar="OUT.glb|OUT.gltf|OUT.bvh")
def export_command(model_name, frames, fps, cycles, clip_key, motion, motion_clip, map_path,
                   no_foot_lock, method, out):
    """Write the model with its skeleton, skin and animation to OUT.glb (one file) or
    OUT.gltf (with OUT.bin beside it): the walk as the clip 'walk' (frame k of
    'skinrender walk --frames N --cycles C' at k / fps seconds) and each key pose as a
    clip 'pose1', 'pose2', ...; a glTF file keeps its own clips. OUT.bvh: a clip's
    motion as BVH (its own keys, or frames at --fps).
    """
    from ..api.export import export, export_target

    if method == "dqs":
        raise click.BadParameter("glTF has no dual quaternion skinning (engines skin with "
                                 "linear blending): export writes lbs only",
                                 param_hint="'--method'")
    path = export_target(out)
    from ..api.motion import check_motion_options
    from ..output.targets import gltf_writes

    check_motion_options(motion, motion_clip, map_path, clip_key, not no_foot_lock)
    writes = gltf_writes(path)
    model = load(model_name, writes)
    bvh = out.lower().endswith(".bvh")
    if model.kind != "folder" or bvh:
        # A BVH takes a clip's keys (or frames at --fps); a glTF source keeps its clips.
        given = [f"--{name}" for name in WALK_OPTIONS if _given(name) and
                 not (bvh and name == "fps")]
        if given:
            verb = "applies" if len(given) == 1 else "apply"
            why = "a .bvh is one clip, at its keys or at --fps" if bvh else \
                "a glTF file is exported with its own clips"
            click.echo(f"skinrender: note: {model.source}: {' and '.join(given)} {verb} to "
                       f"model folders; {why}", err=True)
    export(model, out, frames=frames, fps=fps if _given("fps") else None, cycles=cycles,
           clip=clip_key, motion=motion, motion_clip=motion_clip, map=map_path,
           foot_lock=not no_foot_lock, loader=motion_loader(writes))


def _given(name: str) -> bool:
    source = click.get_current_context().get_parameter_source(name)
    return source is not None and source.name not in ("DEFAULT", "DEFAULT_MAP")
