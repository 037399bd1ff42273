"""The options that say what a walk or play writes: the frame rate, the video quality,
and the views and dataset outputs of PNG frames (checked against OUT by the API's
:mod:`..api.targets`)."""

from __future__ import annotations

import click

from ..api.options import MAX_VIEWS
from .options import ViewAngles


def crf_option(f):
    return click.option("--crf", type=click.IntRange(min=0), default=None, metavar="N",
                        help="Video quality, lower is better: H.264 0-51 (default 20), VP9 "
                             "0-63 (default 32).")(f)


def dataset_options(f):
    """--view, --views and the dataset outputs of walk and play."""
    f = click.option("--annotations", metavar="OUT.json", default=None,
                     help="Write the camera and the joints (3D, 2D, visible) of every frame "
                          "to this JSON file (needs PNG frames).")(f)
    f = click.option("--mask", is_flag=True,
                     help="Write frame_0000_mask.png beside each frame: 255 where the model "
                          "is, else 0 (needs PNG frames).")(f)
    f = click.option("--depth", is_flag=True,
                     help="Write frame_0000_depth.npy beside each frame: float32 distances "
                          "from the camera plane in the model's units, 0 where no surface "
                          "is (needs PNG frames).")(f)
    f = click.option("--views", type=click.IntRange(1, MAX_VIEWS), default=None, metavar="K",
                     help="Render every frame from K cameras evenly around the model (from "
                          "--view on), into OUT's view0/ ... view<K-1>/ (needs PNG "
                          "frames).")(f)
    f = click.option("--view", "view_angles", type=ViewAngles(), default=None,
                     help="The camera's direction from the model's centre, in degrees: "
                          "azimuth about the vertical from the front (+z) towards +x, and "
                          "elevation [default: the (2, 1, 2) view, 45,19.47].")(f)
    return f
