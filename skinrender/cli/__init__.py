"""The ``skinrender`` command line, one module per command.

Heavy modules (numpy's users, pyrender) are imported inside the commands, so that
``skinrender --help`` answers at once.
"""

# Each module registers its command with the group.
from . import assets, batch, compare, export, info, play, pose, scene, walk  # noqa: F401
from .main import main

__all__ = ["main"]
