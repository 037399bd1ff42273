"""``skinrender walk``: the walk cycle to a GIF, a video or PNG frames."""

from __future__ import annotations

import click

from .main import main
from .options import (FiniteFloat, check_ssaa, frame_options, load, make_view, model_option,
                      weights_and_out)
from .outputs import (FrameRate, check_dataset, check_output_settings, crf_option,
                      view_directions, walk_target)
from .render import write_animation

# Phases 2π·cycles·k/N stay exact to about 1e-9 radians up to here (and finite far beyond).
MAX_CYCLES = 1e6


@main.command()
@model_option
@click.option("--frames", type=click.IntRange(min=1), default=60, show_default=True,
              help="Frames in the animation.")
@click.option("--fps", type=FrameRate(), default="30", show_default=True,
              help="Frames per second, a decimal or a fraction such as 30000/1001: 0.01 "
                   "to 50 for a GIF, to 240 for a video; 29.97, 23.976, 59.94 mean N/1.001.")
@crf_option
@click.option("--cycles", type=FiniteFloat(min=0, min_open=True, max=MAX_CYCLES), default=1.0,
              show_default=True, help="Walk cycles over all frames (whole numbers loop).")
@frame_options
def walk(model_name, frames, fps, crf, cycles, size, backend, method, skeleton,
         weights_joint, camera, view_angles, views, depth, mask, annotations, material,
         floor, ssaa, jobs, quiet, out):
    """Render the walk cycle to OUT: a looping .gif, an .mp4 or .webm video, a folder of
    PNGs, or walk_%03d.png."""
    weights_joint, out = weights_and_out(weights_joint, out)
    target = walk_target(out)
    check_output_settings(target, fps, size, crf)
    dataset = check_dataset(target, views, depth, mask, annotations)
    check_ssaa(size, ssaa)
    from ..output.targets import frame_writes
    from ..pipeline import walk_shot

    model = load(model_name, frame_writes(target, views, depth, mask, annotations))
    view = make_view(model, size, backend, method, camera, skeleton, weights_joint,
                     view_directions(view_angles, views), material=material, floor=floor,
                     ssaa=ssaa)
    write_animation(walk_shot(model, frames, cycles, view, float(fps)), target, fps, crf,
                    jobs, quiet, dataset)
