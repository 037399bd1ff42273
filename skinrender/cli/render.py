"""Rendering a shot's frames into an output, with a progress bar and clean stopping:
what walk and play share."""

from __future__ import annotations

import sys

import click

from .. import stopping


def write_animation(shot, target, fps, crf: int | None = None, jobs: int = 1,
                    quiet: bool = False) -> None:
    """Render every frame of ``shot`` into the writer for ``target`` (a GIF, a video, a
    PNG folder or pattern) at ``fps`` (a Fraction), atomically: on any error or a stop,
    nothing is left behind."""
    from ..output import open_frame_writer
    from ..pipeline import render_animation

    show = not quiet and sys.stderr.isatty()
    writer = None
    try:
        writer = open_frame_writer(target, fps, crf)
        # A stop signal ends the render after the frame in hand (a second one at once):
        # raising inside OpenGL work could leave the context unusable for the cleanup.
        with stopping.deferred(), click.progressbar(
                length=shot.timeline.frames, label="rendering", file=sys.stderr,
                hidden=not show) as bar:
            def progress(n: int) -> None:
                bar.update(n)
                stopping.check()

            render_animation(shot, writer, progress=progress, jobs=jobs)
        with stopping.publishing():     # PNG frames are one output: all in place or none
            writer.close()
    except BaseException:
        if writer is not None:
            writer.abort()
        raise
