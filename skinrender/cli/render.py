"""Rendering a shot's frames into an output, with a progress bar and clean stopping:
what walk and play share."""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path

import click

from .. import stopping


@dataclass(frozen=True)
class DatasetOutputs:
    """What walk and play write besides PNG frames: by_view: each view in its own folder
    (``--views``); depth, mask: the files beside each frame; annotations: the JSON's
    path, or None."""

    by_view: bool = False
    depth: bool = False
    mask: bool = False
    annotations: Path | None = None


def write_animation(shot, target, fps, crf: int | None = None, jobs: int = 1,
                    quiet: bool = False, dataset: DatasetOutputs | None = None) -> None:
    """Render every frame of ``shot`` into the writer for ``target`` (a GIF, a video, a
    PNG folder or pattern) at ``fps`` (a Fraction), atomically: on any error or a stop,
    nothing is left behind. ``dataset``: PNG frames with depth, masks, annotations, per
    view (:mod:`..output.dataset`)."""
    from ..output import open_frame_writer
    from ..pipeline import render_animation

    show = not quiet and sys.stderr.isatty()
    writer = extras = None
    try:
        if dataset is None:
            writer = open_frame_writer(target, fps, crf)
        else:
            writer, extras = _dataset_writer(shot, target, dataset)
        # A stop signal ends the render after the frame in hand (a second one at once):
        # raising inside OpenGL work could leave the context unusable for the cleanup.
        with stopping.deferred(), click.progressbar(
                length=shot.timeline.frames, label="rendering", file=sys.stderr,
                hidden=not show) as bar:
            def progress(n: int) -> None:
                bar.update(n)
                stopping.check()

            render_animation(shot, writer, progress=progress, jobs=jobs, extras=extras)
        # Finishing (the queued frames, the encoder's flush) is no publishing yet: a stop
        # then is recorded, and the writer's publishing refuses to put the output in place.
        with stopping.deferred():
            writer.close()
    except BaseException:
        if writer is not None:
            writer.abort()
        raise


def _dataset_writer(shot, target, dataset: DatasetOutputs):
    """The DatasetWriter for ``target`` and the Extras its frames need."""
    from ..frames import Extras
    from ..output.dataset import DatasetWriter

    writer = DatasetWriter(target, by_view=dataset.by_view, depth=dataset.depth,
                           mask=dataset.mask, annotations=dataset.annotations,
                           size=shot.view.size, joint_names=shot.model.joint_names)
    return writer, Extras(depth=dataset.depth or dataset.mask,
                          annotations=dataset.annotations is not None)
