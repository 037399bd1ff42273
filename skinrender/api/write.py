"""``skinrender.write``: frames (a render, a list of frames, images) or a posed mesh into a
file, atomically: the output is complete or not there at all, and an earlier file under
its name stays as it was when anything fails or a stop comes (see ``..stopping``).
"""

from __future__ import annotations

import os
from dataclasses import replace
from pathlib import Path

from .. import stopping
from ..errors import SkinrenderError
from .options import RenderOptions, parse_fps
from .targets import FRAMES, GIF, IMAGE, VIDEO, Target, frames_target


def write(frames, out, *, fps=None, crf: int | None = None, annotations=None, coco=None,
          progress=None, storage_options=None, shard_size: int | None = None,
          depth_format: str | None = None, flow_format: str | None = None,
          normals_format: str | None = None) -> Path:
    """Write ``frames`` to ``out``; returns the output's path.

    frames: what ``skinrender.render`` returns (a ``Render``), or any iterable
    of its Frames or of (H, W, 3) uint8 images, or one Frame or image; or a
    ``PosedMesh`` (``skinrender.mesh``) for ``.obj`` or ``.json``.
    out: chosen by its name, as on the command line: ``.gif`` (a looping GIF), ``.mp4``
    or ``.webm`` (a video), a folder (PNG frames ``frame_0000.png`` ...; a name without a
    suffix that does not exist yet is a new folder), a pattern such as ``walk_%03d.png``,
    or a ``.png`` for one image. PNG frames get the dataset files the frames carry beside them: depth
    (``_depth.npy``) and mask (``_mask.png``), each view in ``view<i>/`` for a render of
    several ``views``.
    fps: the frame rate of a GIF or video (default: the render's, else 30); crf: a
    video's quality (lower is better; H.264 0-51, default 20; VP9 0-63, default 32);
    annotations: a ``.json`` path for the cameras and joints of every frame (a render
    with ``annotations=True``); coco: a ``.json`` path for the COCO keypoint file (a
    render with ``coco=True``); progress: called with 1 after each frame (all its views);
    depth_format, flow_format, normals_format: how the dataset files are written, as
    ``render`` takes them (default: the render's; ``"npy"`` for other frames).
    out, annotations and coco may be URLs (``s3://bucket/set/``, any protocol fsspec has;
    ``storage_options``: a dict of the store's options), and out a shard pattern
    (``shard-%06d.tar``: WebDataset shards of ``shard_size`` samples, default 1000); a
    URL's return is the URL (see the manual's "Outputs at URLs, shards").

    Example:

        fox = skinrender.load("Fox.glb")
        skinrender.write(skinrender.render(fox, clip="Run", size=(400, 300)), "run.gif")
    """
    from .arguments import path_argument
    from .mesh import PosedMesh

    if not isinstance(out, Target):
        path_argument(out, "out")
    if isinstance(frames, PosedMesh):
        return frames.write(out)
    from .render import Render

    items, options, still = _frames_and_options(frames, fps)
    formats = {name: value for name, value in (("depth_format", depth_format),
                                               ("flow_format", flow_format),
                                               ("normals_format", normals_format))
               if value is not None}
    if formats:
        options = options.with_values(**formats)
    if not isinstance(out, Target):
        from .targets import FRAME_NUMBER

        name = folder_name(out)
        if still and not isinstance(frames, Render) and Path(name).suffix.lower() == ".png" \
                and not FRAME_NUMBER.search(Path(name).name):
            # One frame to one picture: its image alone (a render that asked for dataset
            # files needs PNG frames for them, and is told so).
            options = replace(options, depth=False, mask=False, annotations=False, views=None,
                              flow=False, normals=False, parts=None, coco=False,
                              depth_format="npy", flow_format="npy",
                              normals_format="npy")
        scene = getattr(frames, "scene", None)
        out = frames_target(name, options, crf, annotations, still=still, coco=coco,
                            storage_options=tuple((storage_options or {}).items()),
                            shard_size=shard_size,
                            characters=0 if scene is None else len(scene.characters))
    target = out

    write_target(items, target, progress)
    stored = target.stored
    return stored.out if stored is not None and stored.out is not None else target.path


def folder_name(out) -> str:
    """``out`` as the command line would write it: a path with no suffix that is not
    there yet is a new folder (where a command needs the trailing slash, which a Path
    cannot hold)."""
    text = os.fspath(out)
    path = Path(text)
    if not path.suffix and not text.endswith(("/", "\\")) and not os.path.lexists(path):
        return text + os.sep
    return text


def _frames_and_options(frames, fps):
    """(an iterator of frames or images, the RenderOptions that describe them, whether
    they are one still)."""
    import numpy as np

    from ..scene.frames import Frame
    from .arguments import frame_item, frames_argument
    from .render import Render

    if isinstance(frames, Render):
        options = frames.options if fps is None else replace(frames.options, fps=parse_fps(fps))
        return frames, options, options.is_still
    if isinstance(frames, (Frame, np.ndarray)) and not (
            isinstance(frames, np.ndarray) and frames.ndim == 4):
        frames = [frames]
    if isinstance(frames, (list, tuple)):
        still = len(frames) == 1
        first = frames[0] if frames else None
        items = iter(frames)
    else:
        items = frames_argument(frames)
        first = next(items, None)
        still = False
        if first is not None:
            items = _chain(first, items)
    if first is None:
        raise SkinrenderError("no frames to write")
    frame_item(first, 0, None)
    return items, _options_like(first, fps), still


def _chain(first, rest):
    yield first
    yield from rest


def _options_like(frame, fps) -> RenderOptions:
    """The options that frames like ``frame`` were rendered with, as far as writing goes."""
    from ..scene.frames import Frame

    if not isinstance(frame, Frame):
        height, width = frame.shape[:2]
        return RenderOptions.checked(fps=fps, size=(width, height))
    info = frame.info
    rate = fps if fps is not None else (info.fps if info is not None else None)
    views = info.views if info is not None and info.by_view else None
    height, width = frame.image.shape[:2]
    return RenderOptions.checked(fps=rate, size=(width, height), views=views,
                                 depth=frame.depth is not None, mask=frame.mask is not None,
                                 annotations=frame.joints_world is not None,
                                 flow=frame.flow_forward is not None,
                                 normals=frame.normals is not None,
                                 parts=frame.parts is not None)


def write_target(frames, target: Target, progress=None) -> None:
    """Stream ``frames`` into the checked ``target`` (see ``write``); a render's output
    that would write over a file it reads (its model's, its motion's, an option's) is
    refused first."""
    from .render import Render
    from .targets import refuse_inputs, writes_of

    if isinstance(frames, Render):
        refuse_inputs(writes_of(target), *frames.read_from)
    if target.kind == IMAGE:
        _write_image(frames, target)
        return
    writer = None
    try:
        writer, frames_wanted = _open_writer(target, frames)
        # A stop signal ends the render after the frame in hand (a second one at once):
        # raising inside OpenGL work could leave the context unusable for the cleanup.
        with stopping.deferred():
            size = None
            for k, item in enumerate(frames):
                frame = _image_or_frame(item, frames_wanted, k, size)
                size = size or _size_of(item)
                writer.append(frame)
                if progress is not None and _last_view(item):
                    progress(1)
                stopping.check()
        # Finishing (the queued frames, the encoder's flush) is no publishing yet: a stop
        # then is recorded, and the writer's publishing refuses to put the output in place.
        with stopping.deferred():
            writer.close()
    except BaseException:
        if writer is not None:
            writer.abort()
        raise
    finally:
        close = getattr(frames, "close", None)
        if close is not None:
            close()              # the renderer or the workers end now, not when collected


def _open_writer(target: Target, frames):
    """(the writer for the target, whether it takes Frames rather than images)."""
    from ..output import GifWriter, PngWriter, VideoWriter

    if target.stored is not None:      # a URL or shards: written locally, then put there
        from .stored import open_stored_writer

        return open_stored_writer(target, lambda local: _open_writer(local, frames))
    if target.kind == GIF:
        return GifWriter(target.path, target.fps), False
    if target.kind == VIDEO:
        return VideoWriter(target.path, target.fps, target.crf), False
    assert target.kind == FRAMES
    if target.dataset is None:
        return PngWriter.for_target(target.path), False
    from ..output.dataset import DatasetWriter

    info = getattr(frames, "info", None)
    dataset = target.dataset
    return DatasetWriter(target.path, by_view=dataset.by_view, depth=dataset.depth,
                         mask=dataset.mask, annotations=dataset.annotations,
                         joint_names=None if info is None else info.joint_names,
                         flow=dataset.flow, normals=dataset.normals, parts=dataset.parts,
                         coco=dataset.coco, formats=dataset.formats,
                         shown=target.shown, instances=dataset.instances,
                         amodal=dataset.amodal), True


def _size_of(item) -> tuple[int, int]:
    image = getattr(item, "image", item)
    return image.shape[1], image.shape[0]


def _image_or_frame(item, frames_wanted: bool, k: int, size):
    """Item ``k`` checked (``size``: the first item's (W, H), or None for the first), as
    the writer takes it."""
    import numpy as np

    from .arguments import frame_item

    frame_item(item, k, size)
    if frames_wanted:
        if isinstance(item, np.ndarray):
            raise SkinrenderError("dataset files need Frames (from skinrender.render), not "
                                  "bare images")
        return item
    return item if isinstance(item, np.ndarray) else item.image


def _last_view(item) -> bool:
    info = getattr(item, "info", None)
    return info is None or item.view == info.views - 1


def _write_image(frames, target: Target) -> None:
    """One frame's image as one PNG."""
    import numpy as np

    from ..output import write_png

    from .arguments import frame_item

    try:
        images = [frame_item(item, k, None) for k, item in enumerate(frames)]
        images = [item if isinstance(item, np.ndarray) else item.image for item in images]
    finally:
        close = getattr(frames, "close", None)
        if close is not None:
            close()
    if len(images) != 1:
        raise SkinrenderError(f"{target.path}: a .png without a frame number is one image, "
                              f"and {len(images)} frames came (write them to a folder or a "
                              "pattern such as frame_%04d.png)")
    stopping.check()
    write_png(target.path, images[0])

