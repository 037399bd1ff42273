"""``skinrender.load``: a model by a bundled name or a path."""

from __future__ import annotations

import os


def load(name_or_path: str | os.PathLike):
    """Load a model: a bundled model's name (``"ogre"``, ``"capsule"``, ``"fish"``), a
    model folder, or a ``.glb`` / ``.gltf`` file. Returns a ``skinrender.Model``.

    Everything is read and checked here; a file that breaks its format raises
    ``skinrender.FormatError`` naming the file and the place (a line, a field, a
    JSON pointer). What the loader wants a user to hear once (weights renormalized, say)
    is in the model's ``notices``.

    Example:

        fox = skinrender.load("Fox.glb")
        print(fox.name, fox.vertex_count, [clip.name for clip in fox.clips])
    """
    from ..loading import load_model
    from .arguments import path_argument

    return load_model(path_argument(name_or_path, "name_or_path",
                                    "a bundled model's name or a path"))
