"""``skinrender.load``: a model by a bundled name or a path, or a person."""

from __future__ import annotations

import os


def load(name_or_path: str | os.PathLike, *, body=None, rig: str | None = None,
         seed: int | None = None):
    """Load a model: a bundled model's name (``"ogre"``, ``"capsule"``, ``"fish"``), a
    model folder, or a ``.glb`` / ``.gltf`` file. Returns a ``skinrender.Model``.

    ``"human"`` is a person built from Anny's MakeHuman data (see the manual's People
    page): ``body`` the six phenotypes as ``{"gender": 0.2, "age": 0.7, ...}`` or
    ``"gender=0.2,age=0.7"`` (each 0 to 1, 0.5 where not given), or ``"random"`` (drawn
    with ``seed``); ``rig`` one of MakeHuman's rigs (``"cmu_mb"``, the default,
    ``"default"``, ``"default_no_toes"``, ``"game_engine"``, ``"mixamo"``). The model's
    ``annotations["body"]`` gives the body's parameters and measures.

    Everything is read and checked here; a file that breaks its format raises
    ``skinrender.FormatError`` naming the file and the place (a line, a field, a
    JSON pointer). What the loader wants a user to hear once (weights renormalized, say)
    is in the model's ``notices``.

    Example:

        fox = skinrender.load("Fox.glb")
        print(fox.name, fox.vertex_count, [clip.name for clip in fox.clips])
        someone = skinrender.load("human", body="random", seed=3)
    """
    from ..loading import load_model
    from ..people import spec
    from .errors import OptionError

    if spec.is_human(name_or_path) and (body is not None or rig is not None
                                        or seed is not None):
        try:
            name_or_path = spec.human_spec(body, rig, seed)
        except spec.OptionError as e:
            raise OptionError(e.names, e.problem) from None
    elif body is not None or rig is not None:
        raise OptionError(("body", "rig"), "apply to the model 'human' only")
    return load_model(name_or_path)
