"""``skinrender pose``: one pose as a PNG, or the deformed mesh as OBJ."""

from __future__ import annotations


import click

from .main import main
from .options import (FiniteFloat, check_output_folder, method_option, model_option,
                      render_options, require_step_pose, view_options, weights_and_out,
                      weights_view)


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
    from ..animation import blend_pose, pose_rotations
    from ..loading import load_model

    model = load_model(model_name)
    if t is not None:
        require_step_pose(model, model_name)
    if pose_number is not None and pose_number > model.pose_count:
        raise click.BadParameter(f"{model.name} has poses 1..{model.pose_count}, not "
                                 f"{pose_number}", param_hint="'--pose'")
    rotations = pose_rotations(model.poses, pose_number) if pose_number is not None \
        else blend_pose(model.poses, t)
    if kind == ".obj":
        from ..formats import write_obj
        from ..pipeline import Skinner

        vertices, normals = Skinner(model, method).skin(rotations)
        what = f"pose {pose_number}" if pose_number is not None else f"t = {t:g}"
        write_obj(path, vertices, model.faces, normals,
                  header=f"{model.name} at {what}, skinned by skinrender ({method})")
    else:
        from ..output import write_png
        from ..pipeline import render_still

        colors = weights_view(model, weights_joint)
        write_png(path, render_still(model, rotations, size, backend, method=method,
                                     orbit=camera == "orbit", skeleton=skeleton,
                                     colors=colors))
