"""What walk and play share: their options checked by the API, then the model loaded and
its frames rendered into OUT with a progress bar (:func:`..api.write`)."""

from __future__ import annotations

import sys

import click

from .options import load, motion_loader, weights_and_out, weights_value
from .outputs import ALL_PARTS


# The commands' parameter names that are not the API's.
API_NAMES = {"view_angles": "view", "map_path": "map"}


def animate(model_name: str, out: str | None, *, crf: int | None, annotations: str | None,
            quiet: bool, weights_joint: str | None, ssaa: str, walk: bool = False,
            coco: str | None = None, parts_map: str | None = None, storage_options=(),
            shard_size: int | None = None, **values) -> None:
    """Check the options and OUT (before the model loads: a batch checks its lines up to
    here), then render the model's frames into OUT. ``values``: the render's options by
    the commands' parameter names; ``walk``: the walk between key poses, whatever the
    model (an error naming a model that has none)."""
    from ..api.options import RenderOptions
    from ..api.render import Render
    from ..api.stored import is_shards
    from ..api.targets import frames_target, writes_of
    from ..api.write import write_target

    parts_map, out = parts_and_out(parts_map, out)
    weights_joint, out = weights_and_out(weights_joint, out)
    values["foot_lock"] = not values.pop("no_foot_lock", False)
    options = RenderOptions.checked(
        weights=weights_value(weights_joint), ssaa=ssaa,
        # shards hold each frame's annotation record
        annotations=annotations is not None or is_shards(out),
        coco=coco is not None, parts=parts_value(parts_map),
        **{API_NAMES.get(name, name): value for name, value in values.items()})
    target = frames_target(out, options, crf, annotations, coco=coco,
                           storage_options=storage_options, shard_size=shard_size)
    writes = writes_of(target)
    model = load(model_name, writes)
    if walk:
        from ..scene.single import walk_clip

        walk_clip(model)
    frames = Render(model, options, loader=motion_loader(writes))
    show = not quiet and sys.stderr.isatty()
    with click.progressbar(length=frames.frames, label="rendering", file=sys.stderr,
                           hidden=not show) as bar:
        write_target(frames, target, progress=bar.update)


def parts_value(parts_map: str | None):
    """--parts as the API takes it: True for a part per joint, else the map's path."""
    return True if parts_map == ALL_PARTS else parts_map


def parts_and_out(parts_map: str | None, out: str | None) -> tuple[str | None, str | None]:
    """Undo click's reading of ``--parts OUT`` as a map named OUT: a value that is no
    .json file and looks like an output is OUT."""
    from ..api.targets import looks_like_output

    if out is None and parts_map not in (None, ALL_PARTS) \
            and not parts_map.lower().endswith(".json") and looks_like_output(parts_map):
        return ALL_PARTS, parts_map
    return parts_map, out

