"""``skinrender walk``: the walk cycle to a GIF or PNG frames."""

from __future__ import annotations

import sys

import click

from .. import stopping
from .main import main
from .options import (MAX_GIF_FPS, MIN_FPS, FiniteFloat, method_option, model_option,
                      render_options, require_step_pose, view_options, walk_target,
                      weights_and_out, weights_view)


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
    from ..loading import load_model
    from ..output import open_frame_writer
    from ..pipeline import render_walk

    model = load_model(model_name)
    require_step_pose(model, model_name)
    colors = weights_view(model, weights_joint)
    show = not quiet and sys.stderr.isatty()
    writer = None
    try:
        writer = open_frame_writer(target, fps)
        # A stop signal ends the walk after the frame in hand (a second one at once):
        # raising inside OpenGL work could leave the context unusable for the cleanup.
        with stopping.deferred(), click.progressbar(
                length=frames, label="rendering", file=sys.stderr, hidden=not show) as bar:
            def progress(n: int) -> None:
                bar.update(n)
                stopping.check()

            render_walk(model, writer, frames=frames, cycles=cycles, size=size,
                        backend=backend, orbit=camera == "orbit", progress=progress,
                        method=method, skeleton=skeleton, colors=colors, jobs=jobs)
        with stopping.publishing():     # PNG frames are one output: all in place or none
            writer.close()
    except BaseException:
        if writer is not None:
            writer.abort()
        raise
