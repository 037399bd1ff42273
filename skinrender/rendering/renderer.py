"""The per-run renderer: one pyrender offscreen context and scene; each frame only uploads
new vertex data and reads back colour."""

from __future__ import annotations

import contextlib

import numpy as np

from .. import stopping
from ..errors import SkinrenderError
from . import contexts
from .backends import ALL_PACKAGES, PACKAGES, choose_backend
from .camera import YFOV, DrawFrame
from .parts import DrawPart, PartBuffer

BACKGROUND = (1.0, 1.0, 1.0)
# GL_OUT_OF_MEMORY, and GL_INVALID_FRAMEBUFFER_OPERATION: at the sizes we allow, the
# framebuffer is incomplete only when its storage could not be allocated.
GL_MEMORY_ERRORS = (0x0505, 0x0506)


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
    """One offscreen context and scene per run; each frame only uploads new vertex data.

    parts: the DrawParts, in draw order; size: (width, height). Each frame is drawn in a
    :class:`DrawFrame` fitted to its drawn vertices and the camera: near and far planes
    that hold the model, at any scale and any distance from the origin.

    A stop signal (:mod:`..stopping`) never interrupts pyrender's imports or OpenGL work
    (trimesh's imports swallow KeyboardInterrupt; a half-done GL call could break the
    cleanup): it is honoured when the next frame starts. OpenGL running out of memory is
    a MemoryError.
    """

    def __init__(self, parts: list[DrawPart], size: tuple[int, int], backend: str = "auto"):
        self.backend = choose_backend(backend)
        self.width, self.height = size
        self.parts = list(parts)
        with stopping.deferred():
            self._setup()

    def _setup(self) -> None:
        try:
            import pyrender
        except Exception as e:  # a broken GL stack fails inside PyOpenGL's import
            raise SkinrenderError(f"cannot load OpenGL through {self.backend} ({e}); install "
                                  f"'sudo apt-get install {ALL_PACKAGES}'") from None
        self._pyrender = pyrender
        # Unused vertices do not move the clip planes.
        self._drawn = [np.unique(p.faces) for p in self.parts]
        self._buffers = None
        self._pose = np.eye(4)
        self.scene = pyrender.Scene(bg_color=[*BACKGROUND, 1.0], ambient_light=[0.3] * 3)
        self._camera = self.scene.add(pyrender.PerspectiveCamera(
            yfov=YFOV, aspectRatio=self.width / self.height))
        self._light = self.scene.add(pyrender.DirectionalLight(color=np.ones(3), intensity=2.0))
        try:
            with self._memory_errors():
                self._renderer = contexts.offscreen(self.width, self.height)
        except MemoryError:
            raise
        except Exception as e:
            raise SkinrenderError(f"cannot create an offscreen {self.backend} context ({e}); "
                                  f"install 'sudo apt-get install {PACKAGES[self.backend]}'") from None
        inner = self._renderer._renderer
        if not isinstance(inner._program_cache, OneContextProgramCache):   # a kept context's is
            inner._program_cache = OneContextProgramCache(inner._program_cache)
        if self._renderer._platform.supports_framebuffers():
            inner._read_main_framebuffer = self._read_resolved_color

    @property
    def culls_back_faces(self) -> bool:
        """Whether every part is drawn with back faces culled."""
        return all(p.cull for p in self.parts)

    def set_camera(self, pose: np.ndarray) -> None:
        """Move the camera, and the light with it, to a (4, 4) camera-to-world pose."""
        self._pose = np.array(pose, dtype=np.float64)

    def render(self, posed: list) -> np.ndarray:
        """Draw the parts posed as given (one PosedPart per DrawPart: vertices, faces,
        normals or face_normals); returns (H, W, 3) uint8 RGB."""
        stopping.check()
        self.upload(posed)
        return self.draw()

    def upload(self, posed: list) -> None:
        """Fit the draw frame to the posed parts and send their vertex data to the GPU."""
        with stopping.deferred(), self._memory_errors():
            self._upload(posed)

    def _upload(self, posed: list) -> None:
        if self._buffers is None:
            self._buffers = [PartBuffer(self._pyrender, part, len(p.vertices))
                             for part, p in zip(self.parts, posed)]
            for buffer in self._buffers:
                self.scene.add(self._pyrender.Mesh([buffer.primitive]))
        points = np.concatenate([p.vertices if len(d) == len(p.vertices) else p.vertices[d]
                                 for p, d in zip(posed, self._drawn)])
        frame = DrawFrame.fitted(points, self._pose)
        self.scene.set_pose(self._camera, frame.pose)
        self.scene.set_pose(self._light, frame.pose)
        camera = self._camera.camera
        camera.znear, camera.zfar = frame.near, frame.far
        from OpenGL import GL

        self._renderer._platform.make_current()
        for buffer, p in zip(self._buffers, posed):
            buffer.fill(p, frame.local)
            buffer.upload(GL)

    def draw(self) -> np.ndarray:
        """Render what was uploaded last: (H, W, 3) uint8 RGB."""
        with stopping.deferred(), self._memory_errors():
            color = self._draw()
        for buffer in self._buffers:
            buffer.uploaded = True
        return color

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

    def close(self) -> None:
        if getattr(self, "_renderer", None) is not None:
            with stopping.deferred():
                contexts.release(self._renderer)
            self._renderer = None

    def __enter__(self) -> "Renderer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
