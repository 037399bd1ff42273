"""Finding and loading models: a bundled model by name, or a model folder."""

from __future__ import annotations

import os
from pathlib import Path

from .errors import SkinrenderError
from .formats.folder import read_folder
from .model import Model


def bundled_models_dir() -> Path:
    """The folder of bundled models: inside the installed package, else the checkout's."""
    here = Path(__file__).resolve().parent
    for candidate in (here / "assets", here.parent / "assets"):
        if candidate.is_dir():
            return candidate
    raise SkinrenderError("the bundled models are missing (no skinrender/assets folder)")


def bundled_model_names() -> list[str]:
    try:
        root = bundled_models_dir()
    except SkinrenderError:
        return []
    return sorted(p.name for p in root.iterdir() if (p / "mesh.obj").is_file())


def resolve_model(name_or_path: str | os.PathLike) -> Path:
    """A model folder from a bundled model's name or a folder path.

    A bare bundled name (``ogre``) means the bundled model even when the current folder
    holds a folder of that name; write ``./ogre`` for that one.
    """
    text = os.fspath(name_or_path)
    path = Path(text)
    if os.sep not in text and "/" not in text and text in bundled_model_names():
        return bundled_models_dir() / text
    try:
        if path.is_dir():
            return path
        if path.exists():
            raise SkinrenderError(f"{text}: not a model folder (expected a directory)")
    except OSError as e:                    # a name over 255 bytes, say
        raise SkinrenderError(f"{text}: no such model folder: {e.strerror or e}") from None
    names = ", ".join(bundled_model_names()) or "none"
    raise SkinrenderError(f"{text}: no such model folder or bundled model (bundled: {names})")


def load_model(name_or_path: str | os.PathLike) -> Model:
    """Load and cross-check a model folder (or a bundled model by name)."""
    data = read_folder(resolve_model(name_or_path))
    return Model(vertices=data.vertices, faces=data.faces, parents=data.parents,
                 offsets=data.offsets, weights=data.weights, poses=data.poses,
                 joint_names=data.joint_names, name=data.name)
