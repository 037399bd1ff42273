"""Offscreen rendering with pyrender: backend choice, the camera, and a per-run renderer.

pyrender (and PyOpenGL under it) is imported only when a renderer is made, after
PYOPENGL_PLATFORM is set, so that commands which do not render stay fast.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import sys

import numpy as np

from .errors import SkinrenderError

BACKENDS = ("auto", "egl", "osmesa")
PACKAGES = {"osmesa": "libosmesa6", "egl": "libegl1 libegl-mesa0 libgl1-mesa-dri"}
ALL_PACKAGES = " ".join(PACKAGES.values())

YFOV = np.radians(45.0)
VIEW_DIRECTION = np.array([2.0, 1.0, 2.0])   # from the model's centre towards the camera
BACKGROUND = (1.0, 1.0, 1.0)
MATERIAL_GREY = 0.8
FRAME_FILL = 0.9                              # the model spans at most this share of the frame
ORBIT_START = 0.2                             # the homework's orbit: eye angle 0.1·time + 0.2
ORBIT_RATE = 0.1


# --- backends -------------------------------------------------------------------------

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
    if "OpenGL" not in sys.modules:
        return None
    return os.environ.get("PYOPENGL_PLATFORM") or "unknown"


# --- camera ---------------------------------------------------------------------------

def look_at(eye: np.ndarray, target: np.ndarray, up=(0.0, 1.0, 0.0)) -> np.ndarray:
    """(4, 4) camera-to-world pose looking from eye at target (the camera looks down -z)."""
    eye, target, up = (np.asarray(a, dtype=np.float64) for a in (eye, target, up))
    back = eye - target
    back /= np.linalg.norm(back)
    right = np.cross(up, back)
    right /= np.linalg.norm(right)
    true_up = np.cross(back, right)
    pose = np.eye(4)
    pose[:3, 0], pose[:3, 1], pose[:3, 2], pose[:3, 3] = right, true_up, back, eye
    return pose


def fit_distance(points: np.ndarray, centre: np.ndarray, direction: np.ndarray,
                 aspect: float, yfov: float = YFOV, fill: float = FRAME_FILL) -> float:
    """The smallest camera distance from ``centre`` along ``direction`` that frames all points.

    points: (N, 3). Every point projects within ``fill`` of the half-width and half-height
    of a perspective view with vertical field of view ``yfov`` and width/height ``aspect``.
    """
    pose = look_at(centre + direction, centre)
    local = (points - centre) @ pose[:3, :3]         # camera axes: right, up, back
    tan_y = np.tan(yfov / 2) * fill
    tan_x = tan_y * aspect
    needed = np.maximum(np.abs(local[:, 0]) / tan_x, np.abs(local[:, 1]) / tan_y) + local[:, 2]
    return float(max(needed.max(), 1e-6))


class CameraPath:
    """The camera for every frame: the fixed (2, 1, 2) view, or an orbit around y.

    centre: (3,) what it looks at; distance: how far away it stays.
    """

    def __init__(self, centre: np.ndarray, distance: float, orbit: bool = False):
        self.centre = np.asarray(centre, dtype=np.float64)
        self.distance = float(distance)
        self.orbit = orbit

    @classmethod
    def framing(cls, points: np.ndarray, centre: np.ndarray, aspect: float,
                orbit: bool = False) -> "CameraPath":
        """Fit the distance so that points (N, 3) show whole from every view used."""
        if orbit:
            directions = [orbit_direction(orbit_angle(p))
                          for p in np.linspace(0, 2 * np.pi, 24, endpoint=False)]
        else:
            directions = [VIEW_DIRECTION]
        distance = max(fit_distance(points, centre, d / np.linalg.norm(d), aspect)
                       for d in directions)
        return cls(centre, distance, orbit)

    def pose(self, phase: float = 0.0) -> np.ndarray:
        """(4, 4) camera pose at walk phase ``phase`` (radians; one cycle is 2π)."""
        direction = orbit_direction(orbit_angle(phase)) if self.orbit else VIEW_DIRECTION
        direction = direction / np.linalg.norm(direction)
        return look_at(self.centre + self.distance * direction, self.centre)


def orbit_angle(phase: float) -> float:
    """The orbit's eye angle at walk phase ``phase``: the homework's 0.1·time + 0.2.

    Time runs 1/ORBIT_RATE = 10 units per radian of phase, so one walk cycle (2π) is one
    revolution and a whole number of cycles loops seamlessly.
    """
    time = phase / ORBIT_RATE
    return ORBIT_RATE * time + ORBIT_START


def orbit_direction(angle: float) -> np.ndarray:
    """Horizontal circle around y, slightly above the centre; angle 0 matches (2, 1, 2)."""
    start = np.arctan2(VIEW_DIRECTION[0], VIEW_DIRECTION[2])
    return np.array([np.sin(start + angle), 0.35, np.cos(start + angle)])


# --- the renderer ---------------------------------------------------------------------

def srgb_to_linear(colors: np.ndarray) -> np.ndarray:
    """(..., 3) sRGB in [0, 1] -> linear RGB, which pyrender's shader takes for COLOR_0
    (it encodes its output as sRGB, so a colour comes out as given where fully lit)."""
    colors = np.clip(np.asarray(colors, dtype=np.float64), 0.0, 1.0)
    return np.where(colors <= 0.04045, colors / 12.92, ((colors + 0.055) / 1.055) ** 2.4)


def is_closed_oriented(faces: np.ndarray) -> bool:
    """Is (F, 3) a closed surface whose faces all turn the same way?

    True when every directed edge (a, b) occurs exactly once and its reverse (b, a) too.
    """
    faces = np.asarray(faces, dtype=np.int64)
    if not len(faces):
        return False
    edges = faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    if np.any(edges[:, 0] == edges[:, 1]):
        return False
    base = int(faces.max()) + 1
    keys = np.sort(edges[:, 0] * base + edges[:, 1])
    if np.any(keys[1:] == keys[:-1]):
        return False
    reverse = np.sort(edges[:, 1] * base + edges[:, 0])
    return bool(np.array_equal(keys, reverse))


def encloses_volume(vertices: np.ndarray, faces: np.ndarray) -> bool:
    """Do (F, 3) faces over (V, 3) vertices wind outward (positive signed volume)?"""
    corners = vertices[faces]
    return float(np.einsum("ij,ij->i", corners[:, 0],
                           np.cross(corners[:, 1], corners[:, 2])).sum()) > 0


class Renderer:
    """One offscreen context and scene per run; each frame only uploads new geometry.

    faces: (F, 3) triangles; vertices, normals: (V, 3) for the first frame;
    colors: optional (V, 3) sRGB in [0, 1] (the weights view); size: (width, height).
    """

    def __init__(self, faces: np.ndarray, vertices: np.ndarray, normals: np.ndarray,
                 size: tuple[int, int], backend: str = "auto", colors: np.ndarray | None = None):
        self.backend = choose_backend(backend)
        try:
            import pyrender
        except Exception as e:  # a broken GL stack fails inside PyOpenGL's import
            raise SkinrenderError(f"cannot load OpenGL through {self.backend} ({e}); install "
                                  f"'sudo apt-get install {ALL_PACKAGES}'") from None
        self._pyrender = pyrender
        self.width, self.height = size
        base = [MATERIAL_GREY] * 3 + [1.0] if colors is None else [1.0, 1.0, 1.0, 1.0]
        # Back faces of a closed, consistently oriented surface never show: culling them
        # halves llvmpipe's work. An open or inconsistent mesh is drawn double-sided.
        self.culls_back_faces = is_closed_oriented(faces) and encloses_volume(vertices, faces)
        material = pyrender.MetallicRoughnessMaterial(
            baseColorFactor=base, metallicFactor=0.0, roughnessFactor=0.7,
            doubleSided=not self.culls_back_faces)
        color_0 = None if colors is None else \
            np.hstack([srgb_to_linear(colors), np.ones((len(colors), 1))])
        self._primitive = pyrender.Primitive(positions=vertices, normals=normals,
                                             indices=faces, color_0=color_0, material=material)
        self._colors = None if color_0 is None else color_0.astype(np.float32)
        self.scene = pyrender.Scene(bg_color=[*BACKGROUND, 1.0], ambient_light=[0.3] * 3)
        self.scene.add(pyrender.Mesh([self._primitive]))
        self._camera = self.scene.add(pyrender.PerspectiveCamera(
            yfov=YFOV, aspectRatio=self.width / self.height))
        self._light = self.scene.add(pyrender.DirectionalLight(color=np.ones(3), intensity=2.0))
        try:
            self._renderer = pyrender.OffscreenRenderer(self.width, self.height)
        except Exception as e:
            raise SkinrenderError(f"cannot create an offscreen {self.backend} context ({e}); "
                                  f"install 'sudo apt-get install {PACKAGES[self.backend]}'") from None
        if self._renderer._platform.supports_framebuffers():
            self._renderer._renderer._read_main_framebuffer = self._read_resolved_color
        self._uploaded = False

    def set_camera(self, pose: np.ndarray) -> None:
        """Move the camera, and the light with it, to a (4, 4) pose."""
        self.scene.set_pose(self._camera, pose)
        self.scene.set_pose(self._light, pose)

    def render(self, vertices: np.ndarray | None = None,
               normals: np.ndarray | None = None) -> np.ndarray:
        """Draw the mesh at new (V, 3) vertices and normals; returns (H, W, 3) uint8 RGB."""
        if vertices is not None:
            self._upload(vertices, normals)
        color = self._draw()
        self._uploaded = True
        return color

    def _draw(self) -> np.ndarray:
        """OffscreenRenderer.render without the depth readback (and its linearization) that
        pyrender always does: only the colour comes back, as a fresh (H, W, 3) array."""
        offscreen = self._renderer
        offscreen._platform.make_current()
        inner = offscreen._renderer
        inner.viewport_width, inner.viewport_height = self.width, self.height
        if offscreen._platform.supports_framebuffers():   # EGL: a multisampled framebuffer
            return inner.render(self.scene, self._pyrender.RenderFlags.OFFSCREEN)
        inner.render(self.scene, self._pyrender.RenderFlags.NONE)   # OSMesa: the front buffer
        return np.ascontiguousarray(inner.read_color_buf())

    def _read_resolved_color(self, scene, flags) -> np.ndarray:
        """Resolve the multisampled colour buffer and read it, top row first."""
        from OpenGL import GL

        inner = self._renderer._renderer
        width, height = inner._main_fb_dims
        GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, inner._main_fb_ms)
        GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, inner._main_fb)
        GL.glBlitFramebuffer(0, 0, width, height, 0, 0, width, height,
                             GL.GL_COLOR_BUFFER_BIT, GL.GL_LINEAR)
        GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, inner._main_fb)
        GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 1)
        data = GL.glReadPixels(0, 0, width, height, GL.GL_RGB, GL.GL_UNSIGNED_BYTE)
        return np.frombuffer(data, dtype=np.uint8).reshape(height, width, 3)[::-1].copy()

    def _upload(self, vertices: np.ndarray, normals: np.ndarray) -> None:
        if not self._uploaded:  # before the first render pyrender uploads it itself
            self._primitive.positions = vertices
            self._primitive.normals = normals
            return
        columns = [vertices, normals] if self._colors is None else [vertices, normals, self._colors]
        data = np.ascontiguousarray(np.hstack(columns), dtype=np.float32)
        from OpenGL import GL

        self._renderer._platform.make_current()
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, self._primitive._buffers[0])
        GL.glBufferSubData(GL.GL_ARRAY_BUFFER, 0, data.nbytes, data)
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, 0)

    def close(self) -> None:
        if getattr(self, "_renderer", None) is not None:
            self._renderer.delete()
            self._renderer = None

    def __enter__(self) -> "Renderer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
