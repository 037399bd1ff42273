"""What ``skinrender scene`` does once its words are read: the scene (a file, or a crowd
drawn from the options) checked, its options and OUT checked before anything loads,
then the scene resolved once and its frames written (:func:`.write.write_target`)."""

from __future__ import annotations

import os


def crowd_spec(count: int, models: str, motions: str | None, seed: int | None):
    """The SceneSpec of ``--crowd N --models ... --motions DIR --seed S``."""
    from ..scene.spec import CrowdSpec, SceneSpec

    names = tuple(m.strip() for m in models.split(",") if m.strip())
    if not names:
        from .errors import OptionError

        raise OptionError("models", f"{models!r} names no models")
    return SceneSpec(crowd=CrowdSpec(count, names, motions, 0 if seed is None else seed))


def scene_command(scene_file, out, *, crowd=None, models=None, motions=None,
                  write_scene=None, crf=None, annotations=None, coco=None, fps=None,
                  **values):
    """The scene (``scene_file``'s, or the crowd the options draw) ready to render into
    ``out``: (its Render, the checked Target, and a function that saves the scene as
    drawn to ``write_scene``, to call once the frames are written; None without it).
    ``values``: the render's options by the API's names."""
    from ..scene.spec import read_scene
    from .options import RenderOptions
    from .render import Render
    from .targets import frames_target, refuse_inputs, writes_of
    from .values import parse_fps

    spec = read_scene(scene_file) if scene_file is not None else \
        crowd_spec(crowd, models, motions, values.get("seed"))
    count = len(spec.characters) or (spec.crowd.count if spec.crowd else 0)
    rate = fps if fps is not None else (None if spec.fps is None else parse_fps(spec.fps))
    options = RenderOptions.checked(annotations=annotations is not None,
                                    coco=coco is not None, fps=rate, **values)
    target = frames_target(out, options, crf, annotations, still=False, coco=coco,
                           characters=count)
    writes = writes_of(target)
    if scene_file is not None:
        refuse_inputs(writes, ("the scene file", [os.fspath(scene_file)]))
    from ..scene.build import resolve

    save = None
    if write_scene is not None:
        from ..scene.write import check_scene_file, write_scene_file

        check_scene_file(write_scene, writes)
    scene = resolve(spec)
    if write_scene is not None:
        save = lambda: write_scene_file(scene, write_scene)  # noqa: E731
    return Render(scene, options), target, save
