"""The options that say what a walk or play writes: the frame rate, the video quality,
and the views and dataset outputs of PNG frames (checked against OUT by the API's
:mod:`..api.targets`); and all the options the two share after their timing ones
(:func:`frame_options`)."""

from __future__ import annotations

import click

from ..api.options import DEPTH_FORMATS, FLOW_FORMATS, LIGHTS, NORMALS_FORMATS, parse_views
from .options import (ApiType, ViewAngles, look_options, method_option, render_options,
                      up_option, view_options)

ALL_PARTS = ""      # --parts given without a map: a part per joint


def crf_option(f):
    return click.option("--crf", type=click.IntRange(min=0), default=None, metavar="N",
                        help="Video quality, lower is better: H.264 0-51 (default 20), VP9 "
                             "0-63 (default 32).")(f)


def dataset_options(f):
    """--view, --views, the dataset outputs of walk and play, and the variation."""
    f = click.option("--light", type=click.Choice(list(LIGHTS)), default="default",
                     show_default=True,
                     help="random: the key light turned within 30 degrees, scaled within "
                          "20 % and warmed or cooled, once per view.")(f)
    f = click.option("--background", metavar="PATH", default=None,
                     help="An image behind the model, or a folder of images (one drawn for "
                          "each frame and view), scaled to cover the frame.")(f)
    f = click.option("--seed", type=click.IntRange(min=0), default=None, metavar="S",
                     help="Make every random choice reproducible (same seed, same "
                          "bytes).")(f)
    f = click.option("--coco", metavar="OUT.json", default=None,
                     help="Write the frames' joints and masks as a COCO keypoint file "
                          "(needs PNG frames).")(f)
    f = click.option("--parts", "parts_map", is_flag=False, flag_value=ALL_PARTS,
                     default=None, metavar="[MAP.json]",
                     help="Write frame_0000_parts.png beside each frame: 0 where no "
                          "surface, else 1 + the part (a part per joint, or the parts a "
                          "map {\"part\": [joints]} groups; needs PNG frames).")(f)
    f = click.option("--normals-format", type=click.Choice(NORMALS_FORMATS), default="npy",
                     show_default=True,
                     help="png16: frame_0000_normals.png, 16-bit RGB (n + 1) / 2 x "
                          "65535.")(f)
    f = click.option("--normals", is_flag=True,
                     help="Write frame_0000_normals.npy beside each frame: float32 unit "
                          "normals in the camera's axes (needs PNG frames).")(f)
    f = click.option("--flow-format", type=click.Choice(FLOW_FORMATS), default="npy",
                     show_default=True,
                     help="kitti: KITTI's 16-bit PNG (_flow_forward.png, B = 1 where "
                          "defined); flo: Middlebury/Sintel .flo (undefined 1e10).")(f)
    f = click.option("--flow", is_flag=True,
                     help="Write frame_0000_flow_forward.npy and _flow_backward.npy beside "
                          "each frame: float32 optical flow in pixels (needs PNG "
                          "frames).")(f)
    f = click.option("--annotations", metavar="OUT.json", default=None,
                     help="Write the camera and the joints (3D, 2D, visible) of every frame "
                          "to this JSON file (needs PNG frames).")(f)
    f = click.option("--mask", is_flag=True,
                     help="Write frame_0000_mask.png beside each frame: 255 where the model "
                          "is, else 0 (needs PNG frames).")(f)
    f = click.option("--depth-format", type=click.Choice(DEPTH_FORMATS), default="npy",
                     show_default=True,
                     help="png16: frame_0000_depth.png, 16-bit millimetres (units read as "
                          "metres, 0 no surface); exr: float32 OpenEXR, channel Z (pip "
                          "install skinrender[exr]).")(f)
    f = click.option("--depth", is_flag=True,
                     help="Write frame_0000_depth.npy beside each frame: float32 distances "
                          "from the camera plane in the model's units, 0 where no surface "
                          "is (needs PNG frames).")(f)
    f = click.option("--views", type=ApiType("K|random:K", parse_views), default=None,
                     metavar="K|random:K",
                     help="Render every frame from K cameras evenly around the model (from "
                          "--view on), or from K drawn at random, into OUT's view0/ ... "
                          "view<K-1>/ (needs PNG frames).")(f)
    f = click.option("--view", "view_angles", type=ViewAngles(), default=None,
                     help="The camera's direction from the model's centre, in degrees: "
                          "azimuth about the vertical from the front (+z) towards +x, and "
                          "elevation [default: the (2, 1, 2) view, 45,19.47].")(f)
    return f


class StorageOption(click.ParamType):
    """--storage-option key=value: the value as JSON where it reads as JSON."""

    name = "KEY=VALUE"

    def convert(self, value, param, ctx):
        from ..output.stores import parse_storage_option

        if isinstance(value, tuple):
            return value
        try:
            return parse_storage_option(value)
        except ValueError as e:
            self.fail(str(e), param, ctx)


def storage_options(f):
    """Where a URL output or shards go: --storage-option and --shard-size."""
    f = click.option("--shard-size", type=click.IntRange(min=1), default=None, metavar="N",
                     help="With OUT shards (shard-%06d.tar): samples (frames x views) per "
                          "shard [default: 1000].")(f)
    f = click.option("--storage-option", "storage_options", type=StorageOption(),
                     multiple=True, metavar="KEY=VALUE",
                     help="An fsspec option for URL outputs (s3://...), such as "
                          "endpoint_url=http://127.0.0.1:9000; may be given again.")(f)
    return f


def frame_options(f):
    """What walk and play share after their timing options: the size and backend, the
    skinning method, the views, the cameras and dataset outputs, the look, --jobs,
    --quiet and OUT."""
    f = click.argument("out", metavar="OUT", required=False)(f)
    f = click.option("--quiet", "-q", is_flag=True, help="No progress bar.")(f)
    f = click.option("--jobs", "-j", type=click.IntRange(min=1), default=1, show_default=True,
                     help="Render in this many worker processes (same frames).")(f)
    f = storage_options(f)
    f = look_options(f)
    f = up_option(f)
    f = dataset_options(f)
    f = view_options(f)
    f = method_option(f)
    return render_options()(f)
