"""Offscreen OpenGL backends: EGL and OSMesa, probed with ctypes, chosen before PyOpenGL loads.

PYOPENGL_PLATFORM must be set before OpenGL is first imported, so the choice happens
here, and pyrender is imported only when a renderer is made.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import sys

from ..errors import SkinrenderError

BACKENDS = ("auto", "egl", "osmesa")
PACKAGES = {"osmesa": "libosmesa6", "egl": "libegl1 libegl-mesa0 libgl1-mesa-dri"}
ALL_PACKAGES = " ".join(PACKAGES.values())


def egl_available() -> bool:
    """Can EGL give an offscreen display here? Probed with ctypes, without PyOpenGL."""
    try:
        egl = ctypes.CDLL("libEGL.so.1")
    except OSError:
        return False
    get_proc = egl.eglGetProcAddress
    get_proc.restype, get_proc.argtypes = ctypes.c_void_p, [ctypes.c_char_p]
    query_address = get_proc(b"eglQueryDevicesEXT")
    display_address = get_proc(b"eglGetPlatformDisplayEXT")
    if not query_address or not display_address:
        return False
    query = ctypes.CFUNCTYPE(ctypes.c_uint, ctypes.c_int, ctypes.c_void_p,
                             ctypes.POINTER(ctypes.c_int))(query_address)
    get_display = ctypes.CFUNCTYPE(ctypes.c_void_p, ctypes.c_uint, ctypes.c_void_p,
                                   ctypes.c_void_p)(display_address)
    count = ctypes.c_int(0)
    if not query(0, None, ctypes.byref(count)) or count.value < 1:
        return False
    devices = (ctypes.c_void_p * count.value)()
    if not query(count.value, devices, ctypes.byref(count)) or count.value < 1:
        return False
    display = get_display(0x313F, devices[0], None)  # EGL_PLATFORM_DEVICE_EXT, as pyrender
    if not display:
        return False
    egl.eglInitialize.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p]
    egl.eglTerminate.argtypes = [ctypes.c_void_p]
    major, minor = ctypes.c_int(), ctypes.c_int()
    if not egl.eglInitialize(display, ctypes.byref(major), ctypes.byref(minor)):
        return False
    egl.eglTerminate(display)
    return True


def osmesa_available() -> bool:
    name = ctypes.util.find_library("OSMesa") or "libOSMesa.so.8"
    try:
        ctypes.CDLL(name)
    except OSError:
        return False
    return True


def choose_backend(requested: str = "auto") -> str:
    """Pick 'egl' or 'osmesa' and set PYOPENGL_PLATFORM before OpenGL is imported."""
    if requested not in BACKENDS:
        raise SkinrenderError(f"unknown backend {requested!r} (choose from {', '.join(BACKENDS)})")
    current = _imported_platform()
    if current is not None:
        if current not in ("egl", "osmesa"):
            raise SkinrenderError(
                f"OpenGL was imported in this process before skinrender chose its platform "
                f"(PYOPENGL_PLATFORM is {os.environ.get('PYOPENGL_PLATFORM') or 'unset'}): "
                "import skinrender before pyrender or OpenGL, or set PYOPENGL_PLATFORM to "
                "egl or osmesa")
        if requested in ("auto", current):
            return current
        raise SkinrenderError(f"OpenGL is already set up for {current} in this process; "
                              f"cannot switch to {requested}")
    if requested == "auto":
        preset = os.environ.get("PYOPENGL_PLATFORM")
        candidates = [preset] if preset in ("egl", "osmesa") else ["egl", "osmesa"]
        for name in candidates:
            if (egl_available if name == "egl" else osmesa_available)():
                os.environ["PYOPENGL_PLATFORM"] = name
                return name
        raise SkinrenderError("no OpenGL for offscreen rendering (neither EGL nor OSMesa "
                              f"works): install Mesa with 'sudo apt-get install {ALL_PACKAGES}'")
    available = egl_available if requested == "egl" else osmesa_available
    if not available():
        raise SkinrenderError(f"the {requested} backend is not available: install it with "
                              f"'sudo apt-get install {PACKAGES[requested]}'")
    os.environ["PYOPENGL_PLATFORM"] = requested
    return requested


def _imported_platform() -> str | None:
    """The platform PyOpenGL was set up with in this process, if it was imported."""
    if "OpenGL.platform" not in sys.modules:       # a bare `import OpenGL` chooses none yet
        return None
    return os.environ.get("PYOPENGL_PLATFORM") or "unknown"


def import_pyrender():
    """pyrender, without its interactive Viewer: that needs pyglet and the X11 libraries,
    which an offscreen renderer never uses (and importing them costs about 0.1 s)."""
    if "pyrender" not in sys.modules and "pyrender.viewer" not in sys.modules:
        import types

        viewer = types.ModuleType("pyrender.viewer")
        viewer.Viewer = None      # pyrender's __init__ imports the name, nothing calls it
        sys.modules["pyrender.viewer"] = viewer
    import pyrender

    return pyrender
