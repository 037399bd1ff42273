"""The per-run renderer: one pyrender offscreen context and scene; each frame only uploads
new vertex data and reads back colour."""

from __future__ import annotations

import contextlib

import numpy as np

from .. import stopping
from ..errors import SkinrenderError
from .backends import ALL_PACKAGES, PACKAGES, choose_backend
from .camera import YFOV, DrawFrame

BACKGROUND = (1.0, 1.0, 1.0)
MATERIAL_GREY = 0.8
# GL_OUT_OF_MEMORY, and GL_INVALID_FRAMEBUFFER_OPERATION: at the sizes we allow, the
# framebuffer is incomplete only when its storage could not be allocated.
GL_MEMORY_ERRORS = (0x0505, 0x0506)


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


class OneContextProgramCache:
    """pyrender's shader program cache, keyed without the OpenGL context.

    pyrender keys each program by PyOpenGL's current-context object, which under OSMesa
    is a new ctypes pointer on every call, and ctypes pointers compare by identity: every
    frame missed the cache and compiled and kept one more program (3 MB of llvmpipe code
    a frame). A renderer owns a single context, so the shaders and defines are key enough.
    """

    def __init__(self, cache):
        self._cache = cache
        self._programs = {}

    def get_program(self, vertex_shader, fragment_shader, geometry_shader=None,
                    defines=None):
        key = (vertex_shader, fragment_shader, geometry_shader,
               tuple(sorted((defines or {}).items())))
        if key not in self._programs:
            self._programs[key] = self._cache.get_program(vertex_shader, fragment_shader,
                                                          geometry_shader, defines)
        return self._programs[key]

    def clear(self) -> None:
        self._cache.clear()
        self._programs = {}


class Renderer:
    """One offscreen context and scene per run; each frame only uploads new geometry.

    faces: (F, 3) triangles; vertices, normals: (V, 3) for the first frame;
    colors: optional (V, 3) sRGB in [0, 1] (the weights view); size: (width, height).
    Each frame is drawn in a :class:`DrawFrame` fitted to its drawn vertices and camera:
    near and far planes that hold the mesh, at any scale and any distance from the origin.

    A stop signal (:mod:`..stopping`) never interrupts pyrender's imports or OpenGL work
    (trimesh's imports swallow KeyboardInterrupt; a half-done GL call could break the
    cleanup): it is honoured when the next frame starts. OpenGL running out of memory is
    a MemoryError.
    """

    def __init__(self, faces: np.ndarray, vertices: np.ndarray, normals: np.ndarray,
                 size: tuple[int, int], backend: str = "auto", colors: np.ndarray | None = None):
        self.backend = choose_backend(backend)
        self.width, self.height = size
        with stopping.deferred():
            self._setup(faces, vertices, normals, colors)

    def _setup(self, faces, vertices, normals, colors) -> None:
        try:
            import pyrender
        except Exception as e:  # a broken GL stack fails inside PyOpenGL's import
            raise SkinrenderError(f"cannot load OpenGL through {self.backend} ({e}); install "
                                  f"'sudo apt-get install {ALL_PACKAGES}'") from None
        self._pyrender = pyrender
        used = np.unique(faces)            # unused vertices do not move the clip planes
        self._drawn = None if len(used) == len(vertices) else used
        self._vertices = np.asarray(vertices, dtype=np.float64)
        self._normals = normals
        self._pose = np.eye(4)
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
            with self._memory_errors():
                self._renderer = pyrender.OffscreenRenderer(self.width, self.height)
        except MemoryError:
            raise
        except Exception as e:
            raise SkinrenderError(f"cannot create an offscreen {self.backend} context ({e}); "
                                  f"install 'sudo apt-get install {PACKAGES[self.backend]}'") from None
        inner = self._renderer._renderer
        inner._program_cache = OneContextProgramCache(inner._program_cache)
        if self._renderer._platform.supports_framebuffers():
            inner._read_main_framebuffer = self._read_resolved_color
        self._interleaved = None     # the float32 vertex buffer, made at the second frame

    def set_camera(self, pose: np.ndarray) -> None:
        """Move the camera, and the light with it, to a (4, 4) camera-to-world pose."""
        self._pose = np.array(pose, dtype=np.float64)

    def render(self, vertices: np.ndarray | None = None,
               normals: np.ndarray | None = None) -> np.ndarray:
        """Draw the mesh at new (V, 3) vertices and normals; returns (H, W, 3) uint8 RGB."""
        stopping.check()
        self._upload(vertices, normals)
        with stopping.deferred(), self._memory_errors():
            return self._draw()

    def _upload(self, vertices: np.ndarray | None = None,
                normals: np.ndarray | None = None) -> None:
        """Fit the draw frame to the camera and the vertices (new ones if given), and put
        them in the vertex buffer, in that frame."""
        if vertices is not None:
            self._vertices = np.asarray(vertices, dtype=np.float64)
            self._normals = normals
        drawn = self._vertices if self._drawn is None else self._vertices[self._drawn]
        frame = DrawFrame.fitted(drawn, self._pose)
        self.scene.set_pose(self._camera, frame.pose)
        self.scene.set_pose(self._light, frame.pose)
        camera = self._camera.camera
        camera.znear, camera.zfar = frame.near, frame.far
        with stopping.deferred(), self._memory_errors():
            self._write_buffer(frame)

    @contextlib.contextmanager
    def _memory_errors(self):
        """OpenGL's out-of-memory errors as a MemoryError that says what did not fit."""
        from OpenGL.error import GLError

        what = f"OpenGL ({self.backend}) could not allocate the {self.width}x{self.height} frame"
        try:
            yield
        except GLError as e:
            if e.err not in GL_MEMORY_ERRORS:
                raise
            raise MemoryError(what) from None
        except MemoryError as e:
            if str(e):
                raise
            raise MemoryError(what) from None     # PyOpenGL's readback says nothing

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

    def _write_buffer(self, frame: DrawFrame) -> None:
        """The vertices in ``frame`` and the normals into the vertex buffer (float32,
        interleaved as pyrender lays it out: position, normal, then colour)."""
        if not self._primitive._buffers:   # not in the context yet: the first draw uploads
            self._primitive.positions = frame.local(self._vertices)
            self._primitive.normals = self._normals
            return
        if self._interleaved is None:
            columns = 6 if self._colors is None else 10
            self._interleaved = np.empty((len(self._vertices), columns), dtype=np.float32)
            if self._colors is not None:
                self._interleaved[:, 6:] = self._colors
        data = self._interleaved
        frame.local(self._vertices, out=data[:, :3])
        data[:, 3:6] = self._normals
        from OpenGL import GL

        self._renderer._platform.make_current()
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, self._primitive._buffers[0])
        GL.glBufferSubData(GL.GL_ARRAY_BUFFER, 0, data.nbytes, data)
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, 0)

    def close(self) -> None:
        if getattr(self, "_renderer", None) is not None:
            with stopping.deferred():
                self._renderer.delete()
            self._renderer = None

    def __enter__(self) -> "Renderer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
