"""``skinrender compare``: the LBS / DQS / weights contact sheet."""

from __future__ import annotations

import click

from .main import main
from .options import (clip_option, load, material_option, model_option, render_options,
                      ssaa_factor, ssaa_option)


@main.command()
@model_option
@clip_option("Rows from this clip (name or index) instead of the key poses.")
@render_options("320x240", "Size of each cell in pixels (at least 64x48).")
@material_option
@ssaa_option
@click.argument("out", metavar="OUT.png")
def compare(model_name, clip_key, size, backend, material, ssaa, out):
    """Write a contact sheet to OUT.png: every key pose (or instants of a clip) with LBS,
    with DQS, and the weights."""
    if size[0] < 64 or size[1] < 48:
        raise click.BadParameter(f"cells of {size[0]}x{size[1]} are too small for the labels "
                                 "(at least 64x48)", param_hint="'--size'")
    from ..api.choices import pick_clip
    from ..api.targets import check_output_folder

    factor = ssaa_factor(size, ssaa)
    path = check_output_folder(out)
    if path.suffix.lower() != ".png":
        raise click.BadParameter(f"{out!r}: the sheet is a .png", param_hint="OUT.png")
    from ..compare import compare_sheet
    from ..output import write_png
    from ..output.targets import file_writes

    model = load(model_name, file_writes(path))
    clip = None if clip_key is None else pick_clip(model, clip_key)
    write_png(path, compare_sheet(model, size, backend, clip, material, factor))
