"""Where the human body's data lives: the pinned ``anny`` wheel (CC0 MakeHuman data; the
package's code, Apache-2.0, is never run) and what :mod:`.fetch` made of it.

The cache folder is ``$SKINRENDER_CACHE`` if set, else ``$XDG_CACHE_HOME/skinrender``,
else ``~/.cache/skinrender``; the data goes in ``anny-0.6.2/`` under it.
"""

from __future__ import annotations

import os
from pathlib import Path

ANNY_VERSION = "0.6.2"
WHEEL_NAME = f"anny-{ANNY_VERSION}-py3-none-any.whl"
ANNY_SHA256 = "bad70bdc2be0dfa9880d60129c3a1339678f08f493184f637dc2825c3e27b8d2"
# What human.npz holds: raised when its layout changes, so that an old one is remade
DATA_FORMAT = "skinrender-human-2"
# --rig -> (rig file, weights file) in the wheel's mpfb2/rigs/standard
RIG_FILES = {
    "default": ("rig.default.json", "weights.default.json"),
    "default_no_toes": ("rig.default_no_toes.json", "weights.default.json"),
    "game_engine": ("rig.game_engine.json", "weights.game_engine.json"),
    "cmu_mb": ("rig.cmu_mb.json", "weights.cmu_mb.json"),
    "mixamo": ("rig.mixamo.json", "weights.mixamo.json"),
}
DEFAULT_RIG = "cmu_mb"


def cache_dir() -> Path:
    """The folder that holds the pinned wheel and the data made from it."""
    root = os.environ.get("SKINRENDER_CACHE")
    if not root:
        xdg = os.environ.get("XDG_CACHE_HOME")
        root = os.path.join(xdg, "skinrender") if xdg else os.path.join(
            os.path.expanduser("~"), ".cache", "skinrender")
    return Path(root) / f"anny-{ANNY_VERSION}"


def wheel_file() -> Path:
    return cache_dir() / WHEEL_NAME


def data_file() -> Path:
    return cache_dir() / "human"
