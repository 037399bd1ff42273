"""Deterministic builders for the bundled models in ``assets/``.

``skinrender build-assets`` (or ``python -m skinrender.build``) rewrites them byte for
byte; the test suite checks that the committed files equal a fresh build.
"""

from __future__ import annotations

import os
from pathlib import Path

from .model_folder import write_model_folder  # noqa: F401  (the builders' writer)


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
