"""``skinrender.Scene``: several characters, a set and a camera, rendered by
``skinrender.render(scene, ...)`` through the same frame loop as one model (which is a
scene of one), and what a scene's Render needs of the options: its Shot and its part
labels.
"""

from __future__ import annotations

import os

from .errors import OptionError


class Scene:
    """A scene to render: ``characters``, a list of dicts with the scene file's fields
    (``model``: a name, a path or a ``skinrender.Model``; ``clip``, or ``motion`` and
    ``motion_clip``; ``position`` [x, z]; ``heading``; ``start``; ``speed``; ``scale``;
    see the docs' Scenes page); ``set``: a glTF or OBJ file's path (or None: the floor
    of ``floor=True``); ``camera``: a camera object as the scene file has it (None: one
    that frames every character); ``duration``, ``fps``: as the file's.

    ``Scene.read(path)`` reads a scene file. The models load when the scene is first
    rendered (each once, however many characters share it).

    Example:

        scene = skinrender.Scene([{"model": "ogre", "position": [-1, 0]},
                                  {"model": "ogre", "position": [1, 0], "heading": 90}])
        for frame in skinrender.render(scene, size=(320, 240), annotations=True):
            print(frame.index, [c.joints_visible.sum() for c in frame.characters])
    """

    def __init__(self, characters=(), set=None, camera: dict | None = None,
                 duration: float | None = None, fps: float | None = None,
                 crowd: dict | None = None):
        from ..scene.spec import check_scene

        self._models = {}
        document = {"characters": [self._named(k, c) for k, c in enumerate(characters)]}
        for name, value in (("set", set), ("camera", camera), ("duration", duration),
                            ("fps", fps), ("crowd", crowd)):
            if value is not None:
                document[name] = os.fspath(value) if name == "set" else value
        try:
            self.spec = check_scene(document, "Scene", known=tuple(self._models))
        except Exception as e:       # one line naming the field, as OptionError does
            from ..errors import FormatError

            if isinstance(e, FormatError):
                raise OptionError("scene", f"{e.field}: {e.problem}") from None
            raise
        self._resolved = None

    @classmethod
    def read(cls, path: str | os.PathLike) -> "Scene":
        """The scene file at ``path`` (a one-line ``FormatError`` naming the file and the
        JSON pointer of a bad value)."""
        from ..scene.spec import read_scene

        scene = cls.__new__(cls)
        scene._models, scene._resolved = {}, None
        scene.spec = read_scene(path)
        return scene

    def _named(self, k: int, character) -> dict:
        """A character's dict, a Model given in it replaced by a name the loader knows."""
        if not isinstance(character, dict):
            raise OptionError("scene", f"characters[{k}] is not a dict of the scene file's "
                              "fields")
        character = dict(character)
        model = character.get("model")
        if hasattr(model, "skeleton"):
            key = f"<model {k}>"
            self._models[key] = model
            character["model"] = key
        return character

    def resolved(self, fps=None, frames: int | None = None):
        """The scene with its models loaded and clips resolved (a
        :class:`..scene.build.ResolvedScene`), made once (a crowd placed over the frames
        that ``fps`` and ``frames`` make)."""
        if self._resolved is None:
            from ..scene.crowds import resolve
            from .load import load

            given = self._models

            def loading(name, **options):
                return given[name] if name in given else load(name, **options)

            loading.__signature__ = __import__("inspect").signature(load)
            self._resolved = resolve(self.spec, scene_loader(loading), fps, frames)
        return self._resolved

    def __len__(self) -> int:
        return len(self.resolved().characters)


def scene_loader(load=None):
    """The scene layer's Loader, with this layer's loading, motions and clips (``load``:
    in place of ``skinrender.load``, say a batch's model cache)."""
    from ..scene.build import Loader
    from .choices import pick_clip
    from .motion import resolve_motion

    if load is None:
        from .load import load
    return Loader(load, resolve_motion, pick_clip)


def scene_shot_for(scene, options):
    """The Shot of a resolved scene that checked RenderOptions describe (the size, the
    look, the frame rate and count; a scene has no key poses, walks or stills)."""
    from ..scene.build import scene_shot
    from .shots import view_for

    used = [name for name in ("pose", "t", "at", "clip", "motion", "cycles")
            if getattr(options, name) != getattr(type(options), name)]
    if used:
        raise OptionError(tuple(used), "apply to one model; a scene's characters give "
                          "their own clips and motions")
    view = view_for(scene.characters[0].model, options)
    if scene.camera is not None and (options.camera != "fixed" or view.directions):
        raise OptionError(("camera", "view"), "the scene file gives its own camera")
    return scene_shot(scene, view, options.fps, options.frames)


def scene_parts(scene, parts):
    """The PartLabels of every character drawn (``parts`` as the option takes it: a
    part per joint, or a map), one label per part name across the scene, the set's
    triangles none; None without parts."""
    if parts is None or parts is False:
        return None
    import numpy as np

    from ..groundtruth.parts import PartLabels
    from .shots import part_labels

    names: list[str] = []
    tables = []
    for c in scene.characters:
        labels = part_labels(c.model, parts)
        for name in labels.names:
            if name not in names:
                names.append(name)
        remap = np.array([names.index(n) for n in labels.names], dtype=np.int64)
        tables.append(remap[labels.triangle_part])
    if scene.set is not None:
        count = sum(len(p.faces) for p in scene.set.model.parts)
        tables.append(np.full(count, -1, dtype=np.int64))
    return PartLabels(tuple(names), np.concatenate(tables))
