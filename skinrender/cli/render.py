"""What walk and play share: their options checked by the API, then the model loaded and
its frames rendered into OUT with a progress bar (:func:`..api.write`)."""

from __future__ import annotations

import sys

import click

from .options import load, motion_loader, weights_and_out, weights_value


def animate(model_name: str, out: str | None, *, crf: int | None, annotations: str | None,
            quiet: bool, weights_joint: str | None, view_angles, ssaa: str, walk: bool = False,
            **values) -> None:
    """Check the options and OUT (before the model loads: a batch checks its lines up to
    here), then render the model's frames into OUT. ``values``: the render's options by
    the API's names; ``walk``: the walk between key poses, whatever the model (an error
    naming a model that has none)."""
    from ..api.options import RenderOptions
    from ..api.render import Render
    from ..api.targets import frames_target, writes_of
    from ..api.write import write_target

    weights_joint, out = weights_and_out(weights_joint, out)
    options = RenderOptions.checked(weights=weights_value(weights_joint), view=view_angles,
                                    ssaa=ssaa, annotations=annotations is not None, **values)
    target = frames_target(out, options, crf, annotations)
    writes = writes_of(target)
    model = load(model_name, writes)
    if walk:
        from ..pipeline import walk_clip

        walk_clip(model)
    frames = Render(model, options, loader=motion_loader(writes))
    show = not quiet and sys.stderr.isatty()
    with click.progressbar(length=frames.frames, label="rendering", file=sys.stderr,
                           hidden=not show) as bar:
        write_target(frames, target, progress=bar.update)
