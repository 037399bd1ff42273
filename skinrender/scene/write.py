"""A scene saved as a scene file (``--write-scene``): the scene as drawn, a crowd's
characters placed, each field as :mod:`.spec` reads it, paths relative to the file's
folder, so that the file renders the same bytes."""

from __future__ import annotations

import dataclasses
import json
import os
from pathlib import Path

from .spec import CharacterSpec, SetSpec


def scene_document(spec, folder: Path) -> dict:
    """The scene file's document of a SceneSpec, paths relative to ``folder``."""
    def place(value: str) -> str:
        if not os.path.isabs(value):
            return value
        try:
            return Path(os.path.relpath(value, folder)).as_posix()
        except ValueError:          # another drive
            return value

    def fields_of(item, defaults, paths):
        entry = {}
        for f in dataclasses.fields(item):
            value = getattr(item, f.name)
            if value == getattr(defaults, f.name):
                continue
            entry[f.name] = place(value) if f.name in paths and isinstance(value, str) \
                else list(value) if isinstance(value, tuple) else value
        return entry

    document = {"characters": [fields_of(c, CharacterSpec(model=c.model),
                                         ("model", "motion", "map"))
                               for c in spec.characters]}
    document["characters"] = [{"model": place(c.model), **e} for c, e in
                              zip(spec.characters, document["characters"])]
    if spec.set is not None:
        document["set"] = {"file": place(spec.set.file),
                           **fields_of(spec.set, SetSpec(file=spec.set.file), ())}
        document["set"]["file"] = place(spec.set.file)
    for name in ("camera", "duration", "fps"):
        if getattr(spec, name) is not None:
            document[name] = getattr(spec, name)
    return document


def write_scene_file(scene, path) -> None:
    """Save a resolved scene's (drawn) spec at ``path``, atomically."""
    from ..output.atomic import atomic_path

    path = Path(path)
    document = scene_document(scene.spec, path.resolve().parent)
    with atomic_path(path) as tmp:
        Path(tmp).write_text(json.dumps(document, indent=2) + "\n", encoding="utf-8")
