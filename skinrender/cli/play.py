"""``skinrender play``: one of a model's animation clips, from its start to its end."""

from __future__ import annotations

import click

from .main import main
from .options import (FrameRate, check_dataset, check_output_settings, check_ssaa, clip_option,
                      crf_option, dataset_options, load, look_options, make_view, method_option,
                      model_option, pick_clip, render_options, view_directions, view_options,
                      walk_target, weights_and_out)
from .render import write_animation


@main.command()
@model_option
@clip_option()
@click.option("--fps", type=FrameRate(), default="30", show_default=True,
              help="Frames per second (frame k shows the clip at k/fps), as for walk: up to "
                   "50 for a GIF, 240 for a video.")
@crf_option
@click.option("--frames", type=click.IntRange(min=1), default=None,
              help="Sample this many frames evenly over the clip instead "
                   "(default: round(duration x fps)).")
@render_options()
@method_option
@view_options
@dataset_options
@look_options
@click.option("--jobs", "-j", type=click.IntRange(min=1), default=1, show_default=True,
              help="Render in this many worker processes (same frames).")
@click.option("--quiet", "-q", is_flag=True, help="No progress bar.")
@click.argument("out", metavar="OUT", required=False)
def play(model_name, clip_key, fps, crf, frames, size, backend, method, skeleton,
         weights_joint, camera, view_angles, views, depth, mask, annotations, material,
         floor, ssaa, jobs, quiet, out):
    """Render a clip to OUT: a looping .gif, an .mp4 or .webm video, a folder of PNGs, or
    clip_%03d.png."""
    weights_joint, out = weights_and_out(weights_joint, out)
    target = walk_target(out)
    check_output_settings(target, fps, size, crf)
    dataset = check_dataset(target, views, depth, mask, annotations)
    check_ssaa(size, ssaa)
    from ..pipeline import play_shot

    model = load(model_name)
    clip = pick_clip(model, clip_key)
    view = make_view(model, size, backend, method, camera, skeleton, weights_joint,
                     view_directions(view_angles, views), material=material, floor=floor,
                     ssaa=ssaa)
    write_animation(play_shot(model, clip, view, float(fps), frames), target, fps, crf,
                    jobs, quiet, dataset)
