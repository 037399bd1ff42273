"""``skinrender.load``: a model by a bundled name or a path, or a person."""

from __future__ import annotations

import os


def load(name_or_path: str | os.PathLike, betas=None, *, body=None, rig: str | None = None,
         seed: int | None = None):
    """Load a model: a bundled model's name (``"ogre"``, ``"capsule"``, ``"fish"``), a
    model folder, a ``.glb`` / ``.gltf`` file, a ``.bvh`` take, a SMPL, SMPL-H or SMPL-X
    body model (``.npz`` or ``.pkl``, or a folder of them, one per gender) or an AMASS
    motion (``.npz``). Returns a ``skinrender.Model``.

    betas: a SMPL-family body's shape coefficients (a sequence of numbers, or the text
    ``"b0,b1,..."``); they win over a motion file's own betas.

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
        body = skinrender.load("models/smplx", betas=[0.5, -1.0])
        someone = skinrender.load("human", body="random", seed=3)
    """
    from ..loading import load_model
    from ..people import spec
    from .arguments import path_argument
    from .errors import OptionError

    if not isinstance(name_or_path, spec.HumanSpec):      # the CLI's --model human
        name_or_path = path_argument(name_or_path, "name_or_path",
                                     "a bundled model's name or a path")
    if spec.is_human(name_or_path) and (body is not None or rig is not None
                                        or seed is not None):
        try:
            name_or_path = spec.human_spec(body, rig, seed)
        except spec.OptionError as e:
            raise OptionError(e.names, e.problem) from None
    elif body is not None or rig is not None:
        raise OptionError(("body", "rig"), "apply to the model 'human' only")
    model = load_model(name_or_path)
    return model if betas is None else shaped(model, parse_betas(betas))


def parse_betas(value) -> tuple[float, ...]:
    """``"b0,b1,..."`` or a sequence of numbers -> the betas, each finite; OptionError."""
    import math

    from .errors import OptionError

    if isinstance(value, str):
        words = [w.strip() for w in value.split(",")]
        try:
            numbers = [float(w) for w in words]
        except ValueError:
            raise OptionError("betas", f"{value!r} is not numbers separated by commas "
                              "(b0,b1,...)") from None
    else:
        try:
            numbers = [float(v) for v in value]
        except (TypeError, ValueError):
            raise OptionError("betas", f"{value!r} is not a sequence of numbers") from None
    if not numbers or not all(math.isfinite(n) for n in numbers):
        raise OptionError("betas", f"{value!r}: give one or more finite numbers")
    return tuple(numbers)


def shaped(model, betas):
    """A SMPL-family Model rebuilt with the user's ``betas``; OptionError for any other
    model, or for more betas than its shape space has."""
    import dataclasses

    from ..errors import SkinrenderError
    from ..people.body_model import body_model
    from .errors import OptionError

    if getattr(model, "body", None) is None:
        raise OptionError("betas", "shape a SMPL, SMPL-H or SMPL-X body model; "
                          f"{model.source or model.name} is none")
    try:
        body = model.body.with_shape(betas, given=True)
    except SkinrenderError as e:
        raise OptionError("betas", str(e).split(": ", 1)[1]) from None
    return dataclasses.replace(body_model(body, model.notices), inputs=model.inputs)
