"""``skinrender pose``: one pose as a PNG, or the deformed mesh as OBJ."""

from __future__ import annotations


import click

from .main import main
from .options import (FiniteFloat, check_ssaa, clip_option, load, look_options, make_view,
                      method_option, model_option, pick_clip, render_options, view_options,
                      weights_and_out)
from .outputs import check_output_folder


@main.command()
@model_option
@click.option("--pose", "pose_number", type=click.IntRange(min=1), default=None,
              help="A key pose, counted from 1 (1 is the rest pose).")
@click.option("--t", "t", type=FiniteFloat(-1, 1), default=None,
              help="A point of the walk, -1 to 1 (as the walk's sin(phase)).")
@clip_option("A clip (name or index as 'info' lists it), at --at seconds.")
@click.option("--at", "at", type=FiniteFloat(), default=None, metavar="SECONDS",
              help="The instant of --clip, on the file's own timeline (default 0).")
@render_options()
@method_option
@view_options
@look_options
@click.argument("out", metavar="OUT", required=False)
def pose(model_name, pose_number, t, clip_key, at, size, backend, method, skeleton,
         weights_joint, camera, material, floor, ssaa, out):
    """Render one pose to OUT.png, or write the deformed mesh to OUT.obj.

    Without --pose, --t or --clip: the rest (bind) pose.
    """
    weights_joint, out = weights_and_out(weights_joint, out)
    given = [name for name, value in (("--pose", pose_number), ("--t", t), ("--clip", clip_key))
             if value is not None]
    if len(given) > 1:
        raise click.UsageError(f"give at most one of --pose K, --t T and --clip C (got "
                               f"{' and '.join(given)})")
    if at is not None and clip_key is None:
        raise click.UsageError("--at needs --clip")
    path = check_output_folder(out)
    kind = path.suffix.lower()
    if kind not in (".png", ".obj"):
        raise click.BadParameter(f"{out!r}: unknown output type (use .png or .obj)",
                                 param_hint="OUT")
    if kind == ".obj" and (skeleton or weights_joint is not None or camera != "fixed"
                           or material != "model" or floor or ssaa != "1"):
        raise click.UsageError("--skeleton, --weights, --camera, --material, --floor and "
                               "--ssaa apply to .png output only")
    check_ssaa(size, ssaa)
    from ..output.targets import file_writes
    from ..pipeline import bind_pose_shot, clip_instant_shot, key_pose_shot, walk_point_shot

    model = load(model_name, file_writes(path))
    view = make_view(model, size, backend, method, camera, skeleton, weights_joint,
                     material=material, floor=floor, ssaa=ssaa)
    if pose_number is not None:
        if pose_number > model.pose_count:
            have = f"poses 1..{model.pose_count}" if model.pose_count else "no key poses"
            raise click.BadParameter(f"{model.name} has {have}, not {pose_number}",
                                     param_hint="'--pose'")
        shot, what = key_pose_shot(model, pose_number, view), f"pose {pose_number}"
    elif t is not None:
        shot, what = walk_point_shot(model, t, view), f"t = {t:g}"
    elif clip_key is not None:
        clip = pick_clip(model, clip_key)
        shot = clip_instant_shot(model, clip, at or 0.0, view)
        what = f"clip {clip.name or model.clips.index(clip)!r} at {at or 0.0:g} s"
    else:
        shot, what = bind_pose_shot(model, view), "the rest pose"
    if kind == ".obj":
        from ..formats import write_obj
        from ..pipeline import posed_mesh

        vertices, faces, normals, normal_faces = posed_mesh(shot)
        write_obj(path, vertices, faces, normals, normal_faces=normal_faces,
                  header=f"{model.name} at {what}, skinned by skinrender ({method})")
    else:
        from ..output import write_png
        from ..pipeline import render_still

        write_png(path, render_still(shot))
