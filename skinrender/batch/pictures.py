"""What the HTML report shows of each job's output.

A GIF or PNG (a pose, a compare sheet) is shown itself, and a PNG sequence by its first
frame, each linked from the page where it lies. The report makes the others, small, as
PNG bytes that the page embeds: a video's first frame (it may also play the video
itself); a sequence with --views by view 0's first frame; an export, or a pose's OBJ
mesh, by a render of it at THUMBNAIL_SIZE in its rest pose. A pose's joints as JSON have
no picture.

Those renders are made by the worker that ran the job, right after it
(:meth:`.worker.Worker.run`, when the job asks: only a batch with an HTML report does),
in the OpenGL context
the worker keeps, so that a batch of exports renders them in parallel and a batch
without an HTML report or without exports renders none; a job skipped because its output
was there is rendered by the batch itself at the end.
"""

from __future__ import annotations

import io
import os
from dataclasses import dataclass
from pathlib import Path

from .jobs import DONE, FAILED, INTERRUPTED, NOT_RUN, SKIPPED, Job, Result, error_line

THUMBNAIL_SIZE = (320, 240)     # a card's picture, at its size on a laptop
EMBEDDED_SIZE = (320, 240)     # generated pictures are scaled down to fit (the card's size)
VIDEO_SUFFIXES = (".mp4", ".webm")
RENDERED_SUFFIXES = (".glb", ".gltf", ".obj")
STOPPED = "not rendered: the batch was stopped"
NO_OUTPUT = {FAILED: "no output: the job failed", INTERRUPTED: "no output: the job was "
             "interrupted", NOT_RUN: "no output: the job did not run"}


@dataclass(frozen=True)
class Picture:
    """file: an output file the page shows as it is (absolute); png: PNG bytes the page
    embeds; video: a video file the page may play; note: why there is no picture."""

    file: str | None = None
    png: bytes | None = None
    video: str | None = None
    note: str | None = None


def rendered(job: Job) -> bool:
    """Is the picture of this job's output a render of it (an export, a pose's mesh)?"""
    return Path(job.out).suffix.lower() in RENDERED_SUFFIXES


def job_picture(job: Job, result: Result, render=None) -> Picture:
    """The picture of a finished (done or skipped) job's output; ``render``: made the
    PNG of a rendered output (:func:`render_png`) where the worker did not."""
    if result.status not in (DONE, SKIPPED):
        return Picture(note=NO_OUTPUT[result.status])
    from .remote import stored_first

    if stored_first(job) is not None:
        return stored_picture(job)
    path = Path(job.out)
    suffix = path.suffix.lower()
    try:
        if suffix in RENDERED_SUFFIXES:
            if isinstance(result.picture, bytes):
                return Picture(png=result.picture)
            if isinstance(result.picture, str):
                return Picture(note=result.picture)
            png = None if render is None else render(path)
            return Picture(note=STOPPED) if png is None else Picture(png=png)
        if suffix in VIDEO_SUFFIXES:
            return Picture(png=video_first_frame(path), video=str(path))
        if suffix in (".gif", ".png") and (suffix == ".gif" or job.command not in
                                            ("walk", "play", "scene")):
            return _existing(path)         # a GIF, a pose's or a compare sheet's PNG
        if job.command not in ("walk", "play", "scene"):
            return Picture(note=f"no picture: {path.name} is not an image")  # a pose's JSON
        first = first_frame(job)
        return Picture(png=scaled_png(first)) if job.by_view else _existing(first)
    except Exception as e:          # a picture missing or unreadable: the card says so
        return Picture(note=f"no picture: {error_line(e)}")


def stored_picture(job: Job) -> Picture:
    """A URL output's picture, from its store: a GIF or the first frame, scaled (no
    picture of shards or a video there)."""
    from ..api.stored import is_shards
    from .remote import stored_bytes

    if is_shards(job.out):
        return Picture(note="no picture: the output is shards")
    if Path(job.out).suffix.lower() in VIDEO_SUFFIXES:
        return Picture(note="no picture: a video at a URL")
    try:
        return Picture(png=scaled_png(io.BytesIO(stored_bytes(job))))
    except Exception as e:          # an object missing or unreadable: the card says so
        return Picture(note=f"no picture: {error_line(e)}")


def _existing(path: Path) -> Picture:
    if not path.is_file():
        return Picture(note=f"no picture: {path.name} is not there")
    return Picture(file=str(path))


def first_frame(job: Job) -> Path:
    """A PNG sequence's first frame (view 0's with --views)."""
    from ..output.sequence import sequence_pattern

    pattern = sequence_pattern(job.out)
    folder = pattern.parent / "view0" if job.by_view else pattern.parent
    return folder / (pattern.name % 0)


def video_first_frame(path: Path) -> bytes:
    """The first frame of a video, as PNG bytes scaled to fit EMBEDDED_SIZE."""
    import av

    with av.open(os.fspath(path)) as container:
        frame = next(container.decode(video=0))
        image = frame.to_image()
    return _png(image)


def scaled_png(path: Path) -> bytes:
    """A picture file as PNG bytes scaled to fit EMBEDDED_SIZE."""
    from PIL import Image

    with Image.open(path) as image:
        image.load()
        return _png(image.convert("RGBA" if "A" in image.getbands() else "RGB"))


def _png(image) -> bytes:
    image.thumbnail(EMBEDDED_SIZE)        # only ever smaller, keeping the aspect
    out = io.BytesIO()
    image.save(out, format="PNG")
    return out.getvalue()


def render_png(path: str | os.PathLike) -> bytes:
    """An exported model (.glb, .gltf) or a mesh (.obj) rendered at THUMBNAIL_SIZE in its
    rest pose (2x2 supersampled), as PNG bytes."""
    from PIL import Image

    from ..scene.frames import render_still
    from ..looks import View
    from ..scene.single import bind_pose_shot

    path = Path(path)
    model = mesh_model(path) if path.suffix.lower() == ".obj" else _load(path)
    image = render_still(bind_pose_shot(model, View(THUMBNAIL_SIZE, ssaa=2)))
    out = io.BytesIO()
    Image.fromarray(image).save(out, format="PNG")
    return out.getvalue()


def _load(path: Path):
    from ..loading import load_model

    return load_model(path)


def mesh_model(path: Path):
    """An OBJ as a Model of one unskinned part on one node, smooth-shaded in grey."""
    import numpy as np

    from ..formats.obj import read_obj
    from ..model import MeshPart, Model, Skeleton

    vertices, faces = read_obj(path)
    skeleton = Skeleton(names=("mesh",), parents=np.array([-1]), translations=np.zeros((1, 3)),
                        rotations=np.array([[1.0, 0.0, 0.0, 0.0]]), scales=np.ones((1, 3)),
                        rest_local=np.eye(4)[None])
    part = MeshPart(vertices=vertices, faces=faces, smooth_normals=True, name=path.stem,
                    source=str(path))
    return Model(skeleton=skeleton, skins=(), parts=(part,), name=path.stem, source=str(path),
                 kind="folder")     # drawn as a folder's mesh: the homework's grey


def worker_picture(job: Job) -> bytes | str:
    """Right after a job that asks for one: the render of its output, or why not (a stop
    asked for meanwhile leaves it out; the output stays published)."""
    from .. import stopping

    if stopping.requested():
        return STOPPED
    try:
        return render_png(job.out)
    except KeyboardInterrupt:
        return STOPPED
    except Exception as e:
        return f"no picture: {error_line(e)}"


def batch_renderer(backend: str):
    """A ``render`` for :func:`job_picture` in the batch's own process: OpenGL set up for
    the batch's backend on the first call, one context kept for every render; None once
    a stop is asked for (the page is written all the same, sooner)."""
    def render(path: Path) -> bytes | None:
        from .. import stopping
        from ..rendering import choose_backend, contexts

        if stopping.requested():
            return None
        try:
            choose_backend(backend)
            contexts.keep()
            return render_png(path)
        except KeyboardInterrupt:
            return None

    return render
