"""``skinrender info``: what a model holds."""

from __future__ import annotations


import click

from .main import main
from .options import model_option


@main.command()
@model_option
def info(model_name):
    """Describe a model: vertices, faces, joints, poses, bounds."""
    import numpy as np

    from .. import stopping
    from ..loading import load_model, resolve_model

    model = load_model(model_name)
    stopping.check()        # nothing printed after a stop (the loading may have held it)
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
