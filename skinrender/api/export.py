"""``skinrender.export``: a model with its rig and animation as one glTF 2.0 asset."""

from __future__ import annotations

import os
from pathlib import Path

from .motion import check_motion_options, resolve_motion
from .options import OptionError, parse_float, parse_fps, parse_int
from .targets import check_output_folder, refuse_inputs

TYPE_CHECKING = False
if TYPE_CHECKING:     # the annotations' names, for type checkers
    from ..model import Model

MAX_FRAMES = 100_000
MAX_FPS = 1000
MAX_CYCLES = 1e6
SUFFIXES = (".glb", ".gltf", ".bvh")


def export_target(out) -> Path:
    """OUT checked before any work: a .glb or .gltf in an existing folder, and for a .gltf
    no folder where its .bin goes."""
    from .arguments import path_argument

    text = os.fspath(path_argument(out, "out"))
    path = check_output_folder(text)
    suffix = path.suffix.lower()
    if suffix not in SUFFIXES:
        raise OptionError("out", f"{text!r}: unknown output type (use .glb, or .gltf for "
                          "JSON with a .bin beside it, or .bvh for the motion)")
    if suffix == ".gltf":
        buffer = path.with_suffix(".bin")
        if buffer.is_dir():
            raise OptionError("out", f"{str(buffer)!r}, where the buffer of {text!r} goes, "
                              "is a folder")
    return path


def export_settings(frames=60, fps=None, cycles=1.0) -> tuple[int, float | None, float]:
    """The walk clip's frames, fps (None: not given) and cycles, checked."""
    return (parse_int(frames, "frames", low=1, high=MAX_FRAMES),
            None if fps is None else float(parse_fps(fps, "fps", high=MAX_FPS)),
            parse_float(cycles, "cycles", low=0, high=MAX_CYCLES, low_open=True))


def export(model, out, *, frames: int = 60, fps=None, cycles: float = 1.0,
           clip: str | int | None = None, motion: str | os.PathLike | Model = None,
           motion_clip: str | int | None = None,
           map: str | dict | None = None, foot_lock: bool = True,
           loader=None) -> list[Path]:
    """Write ``model`` with its skeleton, skin and animation to ``out``, atomically: a
    ``.glb`` (one file) or a ``.gltf`` with its buffer in a ``.bin`` beside it, or a
    ``.bvh`` of one clip's motion.

    glTF: a model folder's walk becomes the clip ``walk`` (``frames`` frames of
    ``cycles`` cycles, frame k keyed at k / ``fps`` seconds, 30 by default, as
    ``skinrender.render`` shows it) and each key pose a clip ``pose1``, ``pose2``, ...; a
    glTF file keeps its own clips (the walk options do not apply to it). BVH: ``clip``
    (the first by default; the rest pose for a model without clips) as BVH joints, at
    its own keys where they are evenly spaced (a BVH's rows), or at ``fps``.

    ``motion`` (with ``motion_clip``, ``map`` and ``foot_lock``, as for ``render``):
    another file's motion baked onto the model, keyed at the source's key times (a BVH's
    rows), as a
    clip named after the motion's file (before the model's own clips in a glTF file; the
    BVH's motion in a .bvh). ``loader`` loads the motion file (default: ``load``).
    Returns the paths written.

    Example:

        skinrender.export(skinrender.load("ogre"), "ogre.glb")
        skinrender.export(skinrender.load("Fox.glb"), "run.bvh", clip="Run", fps=30)
    """
    from ..output.targets import gltf_writes
    from .choices import pick_clip
    from .render import model_of, option_files

    path = export_target(out)
    frames, fps, cycles = export_settings(frames, fps, cycles)
    check_motion_options(motion, motion_clip, map, clip, foot_lock)
    model = model_of(model)
    writes = gltf_writes(path)
    refuse_inputs(writes, model)
    if motion is not None:
        from dataclasses import replace

        resolved = resolve_motion(model, motion, motion_clip, map, loader, foot_lock)
        refuse_inputs(writes, resolved.read_from(), *option_files(("the joint map", map)))
        model = resolved.model_for(model)
        model = replace(model, clips=(resolved.baked(model), *model.clips))
        clip = 0
    if path.suffix.lower() == ".bvh":
        from ..exporting.bvh import export_bvh

        export_bvh(model, path, None if clip is None else pick_clip(model, clip), fps)
        return [path]
    if clip is not None and motion is None:
        raise OptionError("clip", "chooses the clip of a .bvh export; glTF keeps every clip")
    from ..exporting import export_gltf

    written = export_gltf(model, path, frames=frames, fps=30.0 if fps is None else fps,
                          cycles=cycles)
    return [Path(p) for p in written]
