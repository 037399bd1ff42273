"""``skinrender play``: one of a model's animation clips, from its start to its end."""

from __future__ import annotations

import click

from .main import main
from .options import (check_ssaa, clip_option, frame_options, load, make_view, model_option,
                      pick_clip, weights_and_out)
from .outputs import (FrameRate, check_dataset, check_output_settings, crf_option,
                      view_directions, walk_target)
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
@frame_options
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
    from ..output.targets import frame_writes
    from ..pipeline import play_shot

    model = load(model_name, frame_writes(target, views, depth, mask, annotations))
    clip = pick_clip(model, clip_key)
    view = make_view(model, size, backend, method, camera, skeleton, weights_joint,
                     view_directions(view_angles, views), material=material, floor=floor,
                     ssaa=ssaa)
    write_animation(play_shot(model, clip, view, float(fps), frames), target, fps, crf,
                    jobs, quiet, dataset)
