"""Deterministic builders for the bundled models in ``assets/``.

``skinrender build-assets`` (or ``python -m skinrender.build``) rewrites them byte for
byte; the test suite checks that the committed files equal a fresh build.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..formats import write_bf, write_dmat, write_names, write_obj


def write_model_folder(folder: str | os.PathLike, *, vertices, faces, parents, offsets,
                       weights, poses, joint_names, header: str, colors=None) -> None:
    """Write a model folder in the homework's format.

    vertices (V, 3), faces (F, 3), parents (J,), offsets (J, 3), weights (V, J),
    poses (P, J, 4) quaternions w x y z, joint_names J strings; colors: (V, 3) sRGB in
    [0, 1] for colors.dmat, or None for none.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    poses = np.asarray(poses, dtype=np.float64)
    write_obj(folder / "mesh.obj", vertices, faces, header=header)
    write_bf(folder / "skeleton.bf", parents, offsets)
    write_dmat(folder / "weights.dmat", weights)
    write_dmat(folder / "pose.dmat", poses.reshape(len(poses), -1).T)
    write_names(folder / "joints.txt", list(joint_names))
    if colors is not None:
        write_dmat(folder / "colors.dmat", colors)


def builders() -> dict:
    """Bundled model name -> function(path) that writes it."""
    from .capsule import build_capsule
    from .fish import build_fish
    from .ogre import build_ogre

    return {"capsule": build_capsule, "fish": build_fish, "ogre": build_ogre}


# What each bundled model is under the assets folder: a model folder, or one glTF file.
ASSET_FILES = {"capsule": "capsule", "fish": "fish.glb", "ogre": "ogre"}
# The builders that need the 'build' extra (scikit-image's marching cubes, scipy).
NEEDS_BUILD_EXTRA = {"ogre"}


def build_assets(root: str | os.PathLike, names: list[str] | None = None) -> list[Path]:
    """Write the bundled models under ``root``; returns the folders and files written."""
    chosen = [name for name in builders() if not names or name in names]
    _require_build_extra(NEEDS_BUILD_EXTRA.intersection(chosen))
    written = []
    for name in chosen:
        path = Path(root) / ASSET_FILES[name]
        builders()[name](path)
        written.append(path)
    return written


def _require_build_extra(needing: set[str]) -> None:
    """Fail before writing anything when the chosen builders' extra packages are missing."""
    import importlib.util

    if not needing:
        return
    missing = [name for name in ("skimage", "scipy") if importlib.util.find_spec(name) is None]
    if missing:
        from ..errors import SkinrenderError

        raise SkinrenderError("building the models needs the 'build' extra (missing: "
                              f"{', '.join(missing)}): pip install 'skinrender[build]'")
