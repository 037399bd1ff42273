"""The ``skinrender`` command line, one module per command.

Heavy modules (numpy's users, pyrender) are imported inside the commands, so that
``skinrender --help`` answers at once.
"""

from . import assets, batch, compare, export, info, play, pose, walk  # noqa: F401  (each registers its command)
from .main import main

__all__ = ["main"]
