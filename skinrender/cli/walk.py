"""``skinrender walk``: the walk cycle to a GIF, a video or PNG frames."""

from __future__ import annotations

import click

from ..api.options import MAX_CYCLES
from .main import main
from .options import FiniteFloat, FrameRate, model_option
from .outputs import crf_option, frame_options
from .render import animate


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
def walk(model_name, out, **values):
    """Render the walk cycle to OUT: a looping .gif, an .mp4 or .webm video, a folder of
    PNGs, or walk_%03d.png."""
    animate(model_name, out, walk=True, **values)
