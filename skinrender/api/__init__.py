"""The Python API: ``load``, ``render``, ``write``, ``mesh`` and
``export``, the layer the command line is a thin shell over (one code path, so that
they cannot drift). Its modules keep numpy and OpenGL out until a function runs."""

from .export import export
from .load import load
from .mesh import PosedMesh, mesh
from .options import OptionError, RenderOptions
from .render import Render, render
from .scene import Scene
from .write import write

__all__ = ["OptionError", "PosedMesh", "Render", "RenderOptions", "Scene", "export", "load",
           "mesh", "render", "write"]
