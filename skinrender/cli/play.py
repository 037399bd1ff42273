"""``skinrender play``: one of a model's animation clips, from its start to its end."""

from __future__ import annotations

import click

from .main import main
from .options import FrameRate, clip_option, model_option, motion_options
from .outputs import crf_option, frame_options
from .render import animate

FIRST_CLIP = 0      # play without --clip: the first clip (even where there is a walk)


@main.command()
@model_option
@clip_option()
@motion_options
@click.option("--fps", type=FrameRate(), default="30", show_default=True,
              help="Frames per second (frame k shows the clip at k/fps), as for walk: up to "
                   "50 for a GIF, 240 for a video.")
@crf_option
@click.option("--frames", type=click.IntRange(min=1), default=None,
              help="Sample this many frames evenly over the clip instead "
                   "(default: round(duration x fps)).")
@frame_options
def play(model_name, clip_key, motion, out, **values):
    """Render a clip to OUT: a looping .gif, an .mp4 or .webm video, a folder of PNGs, or
    clip_%03d.png."""
    clip = FIRST_CLIP if clip_key is None and motion is None else clip_key
    animate(model_name, out, clip=clip, motion=motion, **values)
