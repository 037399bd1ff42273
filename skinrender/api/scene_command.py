"""What ``skinrender scene`` does once its words are read: the scene (a file, or a crowd
drawn from the options) checked, its options and OUT checked before anything loads,
then the scene resolved once and its frames written (:func:`.write.write_target`)."""

from __future__ import annotations

import os
from dataclasses import dataclass


def crowd_spec(count: int, models: str, motions: str | None, seed: int | None):
    """The SceneSpec of ``--crowd N --models ... --motions DIR --seed S``."""
    from ..scene.spec import CrowdSpec, SceneSpec

    from ..loading import bundled_model_names

    bundled = (*bundled_model_names(), "human")
    names = tuple(m.strip() for m in models.split(",") if m.strip())
    if not names:
        from .errors import OptionError

        raise OptionError("models", f"{models!r} names no models")
    # Paths made absolute, so that --write-scene's file names the same files wherever
    # it is written (it writes them relative to its own folder).
    names = tuple(n if n in bundled else os.path.abspath(n) for n in names)
    motions = None if motions is None else os.path.abspath(motions)
    return SceneSpec(crowd=CrowdSpec(count, names, motions, 0 if seed is None else seed))


@dataclass(frozen=True)
class SceneJob:
    """A ``skinrender scene`` checked before anything loads: ``spec`` (a SceneSpec),
    ``options`` (RenderOptions), ``target`` (the output), ``writes`` (what it writes, as
    :mod:`..output.targets` entries) and ``write_scene`` (where to save the scene as
    drawn, or None)."""

    spec: object
    options: object
    target: object
    writes: tuple
    write_scene: str | None = None

    def render(self, load=None):
        """(the Render of the scene, resolved with ``load`` in place of
        ``skinrender.load``, and a function that saves the scene as drawn to
        ``write_scene``, to call once the frames are written; None without it)."""
        from ..scene.crowds import resolve
        from .render import Render
        from .scene import scene_loader

        scene = resolve(self.spec, scene_loader(load), self.options.fps, self.options.frames)
        save = None
        if self.write_scene is not None:
            from ..scene.write import write_scene_file

            save = lambda: write_scene_file(scene, self.write_scene)  # noqa: E731
        return Render(scene, self.options), save


def scene_job(scene_file, out, *, crowd=None, models=None, motions=None,
              write_scene=None, crf=None, annotations=None, coco=None, fps=None,
              storage_options=(), shard_size: int | None = None, **values) -> SceneJob:
    """The scene (``scene_file``'s, or the crowd the options draw) and its output,
    checked (nothing loaded, nothing written). ``values``: the render's options by the
    API's names; storage_options, shard_size: a URL's or a shard pattern's (see
    :func:`.targets.frames_target`)."""
    from ..scene.spec import read_scene
    from .options import RenderOptions
    from .targets import frames_target, refuse_inputs, writes_of
    from .values import parse_fps

    spec = read_scene(scene_file) if scene_file is not None else \
        crowd_spec(crowd, models, motions, values.get("seed"))
    count = len(spec.characters) or (spec.crowd.count if spec.crowd else 0)
    rate = fps if fps is not None else (None if spec.fps is None else parse_fps(spec.fps))
    from .stored import is_shards

    # shards hold each frame's annotation record
    options = RenderOptions.checked(annotations=annotations is not None or is_shards(out),
                                    coco=coco is not None, fps=rate, **values)
    target = frames_target(out, options, crf, annotations, still=False, coco=coco,
                           storage_options=storage_options, shard_size=shard_size,
                           characters=count)
    writes = writes_of(target)
    if scene_file is not None:
        refuse_inputs(writes, ("the scene file", [os.fspath(scene_file)]))
    if write_scene is not None:
        check_scene_file(write_scene, writes)
    return SceneJob(spec, options, target, writes, write_scene)


def check_scene_file(path, writes) -> None:
    """Refuse a --write-scene that is no .json name, or that the render writes too."""
    from pathlib import Path

    from ..output.targets import input_clash
    from .errors import OptionError

    if Path(path).suffix.lower() != ".json":
        raise OptionError("write_scene", f"{os.fspath(path)!r} is not a .json file name")
    if input_clash(writes, [os.fspath(path)]) is not None:
        raise OptionError("write_scene", f"{os.fspath(path)!r} is also an output of the "
                          "render; choose another name")
