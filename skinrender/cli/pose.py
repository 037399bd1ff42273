"""``skinrender pose``: one pose as a PNG, the deformed mesh as OBJ, or the joints as
JSON."""

from __future__ import annotations

import click

from .main import main
from .options import (FiniteFloat, clip_option, load, look_options, method_option, motion_loader,
                      model_option, motion_options, render_options, up_option, view_options,
                      weights_and_out, weights_value)


@main.command()
@model_option
@click.option("--pose", "pose_number", type=click.IntRange(min=1), default=None,
              help="A key pose, counted from 1 (1 is the rest pose).")
@click.option("--t", "t", type=FiniteFloat(-1, 1), default=None,
              help="A point of the walk, -1 to 1 (as the walk's sin(phase)).")
@clip_option("A clip (name or index as 'info' lists it), at --at seconds.")
@motion_options
@click.option("--at", "at", type=FiniteFloat(), default=None, metavar="SECONDS",
              help="The instant of --clip or --motion (or, with neither, of the first clip), "
                   "on the file's own timeline (default 0).")
@render_options()
@method_option
@view_options
@look_options
@up_option
@click.argument("out", metavar="OUT", required=False)
def pose(model_name, pose_number, t, clip_key, motion, motion_clip, map_path, no_foot_lock, at,
         size, backend, method, skeleton, weights_joint, camera, material, floor, ssaa, up,
         out):
    """Render one pose to OUT.png, write the deformed mesh to OUT.obj, or the joints'
    world positions and rotations to OUT.json.

    Without --pose, --t or --clip: the rest (bind) pose.
    """
    from ..api.mesh import MESH_SUFFIXES, posed_mesh, still_options
    from ..api.options import RenderOptions
    from ..api.render import Render
    from ..api.targets import check_output_folder, frames_target, writes_of
    from ..api.write import write_target

    weights_joint, out = weights_and_out(weights_joint, out)
    given = [name for name, value in (("--pose", pose_number), ("--t", t), ("--clip", clip_key))
             if value is not None]
    if len(given) > 1:
        raise click.UsageError(f"give at most one of --pose K, --t T and --clip C (got "
                               f"{' and '.join(given)})")
    path = check_output_folder(out)
    kind = path.suffix.lower()
    if kind not in (".png", *MESH_SUFFIXES):
        raise click.BadParameter(f"{out!r}: unknown output type (use .png, .obj or .json)",
                                 param_hint="OUT")
    still = still_options(pose_number, t, clip_key, at, method, up, motion, motion_clip,
                          map_path, not no_foot_lock)
    if kind != ".png":
        if (skeleton or weights_joint is not None or camera != "fixed" or material != "model"
                or floor or ssaa != "1"):
            raise click.UsageError("--skeleton, --weights, --camera, --material, --floor and "
                                   "--ssaa apply to .png output only")
        from ..output.targets import file_writes

        writes = file_writes(path)
        posed_mesh(load(model_name, writes), still, loader=motion_loader(writes)).write(path)
        return
    options = RenderOptions.checked(
        pose=still.pose, t=still.t, clip=still.clip, at=still.at, motion=motion,
        motion_clip=motion_clip, map=map_path, foot_lock=not no_foot_lock, method=method,
        size=size,
        backend=backend, skeleton=skeleton, weights=weights_value(weights_joint),
        camera=camera, material=material, floor=floor, ssaa=ssaa, up=up)
    target = frames_target(out, options)
    writes = writes_of(target)
    write_target(Render(load(model_name, writes), options, loader=motion_loader(writes)),
                 target)
