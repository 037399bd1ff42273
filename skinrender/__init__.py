"""skinrender: offline rendering of skeletal animation.

The Python API::

    import skinrender

    fox = skinrender.load("Fox.glb")                      # a bundled name, folder or file
    frames = skinrender.render(fox, clip="Run", size=(400, 300), depth=True)
    skinrender.write(frames, "run/")                     # PNG frames with their depth
    skinrender.write(skinrender.render(fox, clip="Run"), "run.gif")
    skinrender.export(fox, "fox.glb")

:func:`load` gives a :class:`Model`; :func:`render` an iterator of :class:`Frame` s (with
their :class:`Camera`); :func:`write` puts frames into a GIF, a video, PNG frames or one
PNG; :func:`mesh` poses a model once as geometry and joints (:class:`PosedMesh`);
:func:`export` writes glTF. The ``skinrender`` command is a thin layer over these.

The pipeline under them, one module per stage: :mod:`.formats` and :mod:`.gltf` (files)
-> :mod:`.model` -> :mod:`.animation` -> :mod:`.rig` (forward kinematics) ->
:mod:`.posing` and :mod:`.skinning` -> :mod:`.scene` (the frame loop: a scene, or a
model as a scene of one) -> :mod:`.rendering` -> :mod:`.output`.
"""

import os

# One BLAS thread: the software rasterizer (llvmpipe) needs every core, and OpenBLAS's
# threads keep spinning after each product, which halves the rendering speed on 2 cores.
# Only takes effect if numpy is not imported yet; a value the user set is kept.
for _name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_name, "1")
del _name

__version__ = "0.1.0"

# Everything public loads on first use (PEP 562), so that `import skinrender` does no work:
# `python -m skinrender` imports this package before it can arm its handling of Ctrl-C
# (see __main__), and `skinrender --help` stays quick.
_LAZY = {"load": "api", "render": "api", "write": "api", "mesh": "api", "export": "api",
         "Render": "api", "RenderOptions": "api", "Scene": "api", "PosedMesh": "api", "OptionError": "api",
         "SkinrenderError": "errors", "FormatError": "errors", "Frame": "frame",
         "Camera": "frame", "RenderInfo": "frame", "Model": "model"}

__all__ = ["load", "render", "write", "mesh", "export", "Model", "Frame", "Camera",
           "RenderInfo", "Render", "RenderOptions", "Scene", "PosedMesh", "SkinrenderError",
           "FormatError", "OptionError", "__version__"]

# For type checkers and editors, which do not run __getattr__ (and take any name
# TYPE_CHECKING as true); not typing's, whose import costs 20 ms.
TYPE_CHECKING = False
if TYPE_CHECKING:
    from .api import (OptionError, PosedMesh, Render, RenderOptions, Scene, export, load,
                      mesh, render, write)
    from .errors import FormatError, SkinrenderError
    from .frame import Camera, Frame, RenderInfo
    from .model import Model


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'skinrender' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_LAZY))
