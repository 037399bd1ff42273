"""The per-run renderer: one pyrender offscreen context and scene; each frame only uploads
new vertex data and reads back colour."""

from __future__ import annotations

import contextlib
import sys

import numpy as np

from .. import stopping
from ..errors import SkinrenderError
from . import contexts
from .backends import ALL_PACKAGES, PACKAGES, choose_backend, import_pyrender
from .camera import YFOV, DrawFrame
from .floor import FLOOR, Floor, floor_mesh
from .lights import (HEADLIGHT, Lighting, check_relightable, direction_to, light_pose,
                     pyrender_light, relight)
from .parts import (DrawPart, PartBuffer, Textures, draw_groups, pyrender_material,
                    texture_limit)
from .passes import ModelPasses
from .pyrender_fixes import OneContextProgramCache, in_order_added
from .shadows import KeyShadow
from .supersample import Downsampler, single_sampled

BACKGROUND = (1.0, 1.0, 1.0)
# GL_OUT_OF_MEMORY, and GL_INVALID_FRAMEBUFFER_OPERATION: at the sizes we allow, the
# framebuffer is incomplete only when its storage could not be allocated.
GL_MEMORY_ERRORS = (0x0505, 0x0506)


class Renderer(ModelPasses):
    """One offscreen context and scene per run; each frame only uploads new vertex data.

    parts: the DrawParts, in draw order; size: (width, height) of the frames returned.
    Each frame is drawn in a :class:`DrawFrame` fitted to its drawn vertices (and the
    floor) and the camera: near and far planes that hold them, at any scale and any
    distance from the origin.

    ssaa: draw at ``ssaa`` times the size and average each block down in linear light
    (:mod:`.supersample`); ``draw(supersample=False)`` draws at the output size instead.
    lighting: the lights (:mod:`.lights`), placed each frame from the camera. floor: a
    :class:`.Floor`, a node of its own that receives the key light's shadow (see
    ``floor_visible``), or None.

    A stop signal (:mod:`..stopping`) never interrupts pyrender's imports or OpenGL work
    (trimesh's imports swallow KeyboardInterrupt; a half-done GL call could break the
    cleanup): it is honoured when the next frame starts. OpenGL running out of memory is
    a MemoryError.

    Per frame, without rebuilding anything: ``set_lighting`` (the same lights, turned,
    scaled or tinted), ``set_background`` (an image instead of white, :mod:`.backdrop`);
    besides the colour, ``depth`` and ``triangles`` (:mod:`.triangles`) read the model's
    surface back.
    """

    _background = None          # (H, W, 3) uint8 at render_size, or None: white

    def __init__(self, parts: list[DrawPart], size: tuple[int, int], backend: str = "auto",
                 ssaa: int = 1, lighting: Lighting = HEADLIGHT, floor: Floor | None = None,
                 shadows: bool = False):
        self.backend = choose_backend(backend)
        self.width, self.height = size
        self.parts = list(parts)
        self.ssaa = int(ssaa)
        self._downsample = Downsampler(self.ssaa)
        self.lighting = lighting
        self.floor = floor
        self.shadows = bool(shadows)
        self._yfov = YFOV
        with stopping.deferred():
            self._setup()

    @property
    def render_size(self) -> tuple[int, int]:
        """(width, height) that a supersampled frame is drawn at."""
        return self.width * self.ssaa, self.height * self.ssaa

    def _setup(self) -> None:
        try:
            pyrender = import_pyrender()
        except Exception as e:  # a broken GL stack fails inside PyOpenGL's import
            raise SkinrenderError(f"cannot load OpenGL through {self.backend} ({e}); install "
                                  f"'sudo apt-get install {ALL_PACKAGES}'") from None
        self._pyrender = pyrender
        # Unused vertices do not move the clip planes.
        self._drawn = [np.unique(p.faces) for p in self.parts]
        self._groups = self._buffers = None     # made at the first upload
        self._pose = np.eye(4)
        self._frame = None
        self._depth_pass = None
        self.scene = pyrender.Scene(bg_color=[*BACKGROUND, 1.0],
                                    ambient_light=[self.lighting.ambient] * 3)
        in_order_added(self.scene)
        self._camera = self.scene.add(pyrender.PerspectiveCamera(
            yfov=YFOV, aspectRatio=self.width / self.height))
        self._lights = [(light, self.scene.add(pyrender_light(pyrender, light)))
                        for light in self.lighting.lights]
        self._floor_node = None if self.floor is None else self.scene.add(
            floor_mesh(pyrender, pyrender_material(pyrender, FLOOR, cull=True)))
        self._shadows = self._key_shadow(pyrender)
        try:
            with self._memory_errors():
                # At the supersampled size: OSMesa draws into this buffer itself.
                self._renderer = contexts.offscreen(*self.render_size)
        except MemoryError:
            raise
        except Exception as e:
            raise SkinrenderError(f"cannot create an offscreen {self.backend} context ({e}); "
                                  f"install 'sudo apt-get install {PACKAGES[self.backend]}'") \
                from None
        inner = self._renderer._renderer
        if not isinstance(inner._program_cache, OneContextProgramCache):   # a kept context's is
            inner._program_cache = OneContextProgramCache(inner._program_cache, pyrender)
        if self._renderer._platform.supports_framebuffers():
            inner._read_main_framebuffer = self._read_resolved_color
            if self.ssaa > 1:
                single_sampled(inner)
        if self._shadows is not None:
            self._shadows.install(inner)

    def _key_shadow(self, pyrender) -> KeyShadow | None:
        """With a floor, the key light casts shadows on it (see :mod:`.shadows`); with
        ``shadows`` (a scene's set), on everything drawn."""
        key = self.lighting.key
        if (self.floor is None and not self.shadows) or key is None:
            return None
        node = next(node for light, node in self._lights if light is key)
        return KeyShadow(pyrender, key, node,
                         hidden=[] if self._floor_node is None else [self._floor_node.mesh],
                         far_sides=self.culls_back_faces)

    @property
    def floor_visible(self) -> bool:
        """Whether the floor is drawn (False: a pass that shows the model alone)."""
        return self._floor_node is not None and self._floor_node.mesh.is_visible

    @floor_visible.setter
    def floor_visible(self, visible: bool) -> None:
        if self._floor_node is not None:
            self._floor_node.mesh.is_visible = bool(visible)

    @property
    def flags(self) -> int:
        """pyrender's render flags for a colour frame (offscreen framebuffer or not)."""
        flags = self._pyrender.RenderFlags
        value = flags.OFFSCREEN if self._renderer._platform.supports_framebuffers() \
            else flags.NONE
        if self._shadows is not None:
            value |= flags.SHADOWS_DIRECTIONAL
        return value

    @property
    def culls_back_faces(self) -> bool:
        """Whether every part is drawn with back faces culled."""
        return all(p.cull for p in self.parts)

    def set_camera(self, pose: np.ndarray, yfov: float | None = None) -> None:
        """Move the camera, and the lights with it, to a (4, 4) camera-to-world pose;
        ``yfov``: its vertical field of view in radians (default: as it was, at first
        YFOV)."""
        self._pose = np.array(pose, dtype=np.float64)
        if yfov is not None:
            self._yfov = float(yfov)
            self._camera.camera.yfov = self._yfov

    def set_lighting(self, lighting: Lighting) -> None:
        """Light the next frames with ``lighting``: the renderer's own lights, by name and
        kind (:func:`..variation.lights.varied` makes one), each with its own direction,
        intensity and colour, and its ambient light."""
        check_relightable(self.lighting, lighting)
        given = {light.name: light for light in lighting.lights}
        self._lights = [(given[light.name], node) for light, node in self._lights]
        for light, node in self._lights:
            relight(node.light, light)
        self.scene.ambient_light = np.full(3, lighting.ambient)
        if self._shadows is not None:
            self._shadows.light = lighting.key
        self.lighting = lighting

    def set_background(self, image: np.ndarray | None) -> None:
        """Draw the next frames in front of ``image``, (H, W, 3) uint8 sRGB of render_size
        (:func:`.backdrop.cover` scales one), instead of white; None: white again."""
        if image is not None:
            width, height = self.render_size
            if np.shape(image) != (height, width, 3) or np.asarray(image).dtype != np.uint8:
                raise ValueError(f"a background must be ({height}, {width}, 3) uint8, not "
                                 f"{np.shape(image)} {np.asarray(image).dtype}")
            image = np.ascontiguousarray(image)
        self._background = image

    def render(self, posed: list, before_draw=None) -> np.ndarray:
        """Draw the parts posed as given (one PosedPart per DrawPart: vertices, faces,
        normals or face_normals); returns (H, W, 3) uint8 RGB. ``before_draw``, if given,
        is called between the upload and the draw (to start a pass of the same upload
        that is read after it, :meth:`surface_start`); at the first draw, after it
        (pyrender makes a part's GPU buffers as it first draws it)."""
        stopping.check()
        self.upload(posed)
        if before_draw is None:
            return self.draw()
        if all(buffer.uploaded for buffer in self._buffers):
            before_draw()
            return self.draw()
        image = self.draw()
        before_draw()
        return image

    def upload(self, posed: list) -> None:
        """Fit the draw frame to the posed parts and send their vertex data to the GPU."""
        with stopping.deferred(), self._memory_errors():
            self._upload(posed)

    def _upload(self, posed: list) -> None:
        if self._buffers is None:
            # One texture per image for all parts, no larger than this render can show.
            textures = Textures(self._pyrender, texture_limit(self.render_size),
                                self.render_size)
            # One draw per group of parts alike (a material shared by a scene's characters).
            self._groups = draw_groups(self.parts, [len(p.vertices) for p in posed])
            self._buffers = [PartBuffer(self._pyrender, [self.parts[i] for i in group],
                                        [len(posed[i].vertices) for i in group], textures)
                             for group in self._groups]
            for buffer in self._buffers:
                self.scene.add(self._pyrender.Mesh([buffer.primitive]))
        points = np.concatenate([p.vertices if len(d) == len(p.vertices) else p.vertices[d]
                                 for p, d in zip(posed, self._drawn)])
        rim = np.empty((0, 3)) if self.floor is None else self.floor.rim()
        frame = self._frame = DrawFrame.fitted(np.vstack([points, rim]), self._pose)
        self.scene.set_pose(self._camera, frame.pose)
        for light, node in self._lights:
            self.scene.set_pose(node, light_pose(light, self._pose))
        if self._floor_node is not None:
            self.scene.set_pose(self._floor_node, self.floor.pose(frame.origin, frame.unit))
        if self._shadows is not None:
            self._shadows.fit(direction_to(self._shadows.light, self._pose),
                              frame.local(points), frame.local(rim))
        camera = self._camera.camera
        camera.znear, camera.zfar = frame.near, frame.far
        from OpenGL import GL

        self._renderer._platform.make_current()
        for buffer, group in zip(self._buffers, self._groups):
            buffer.fill([posed[i] for i in group], frame.local)
            buffer.upload(GL)

    def draw(self, supersample: bool = True) -> np.ndarray:
        """Render what was uploaded last: (H, W, 3) uint8 RGB, supersampled as the
        renderer was made to, or (supersample=False) drawn at the output size."""
        size = self.render_size if supersample else (self.width, self.height)
        if self._background is not None and size != self.render_size:
            raise ValueError("a background is drawn at render_size only")
        with stopping.deferred(), self._memory_errors(size):
            color = self._draw(*size)
        for buffer in self._buffers:
            buffer.uploaded = True
        if self._background is not None:
            from .backdrop import composite

            color = composite(color, self._background)
        return self._downsample(color) if supersample else color

    @contextlib.contextmanager
    def _memory_errors(self, size: tuple[int, int] | None = None):
        """OpenGL's out-of-memory errors as a MemoryError that says what did not fit."""
        from OpenGL.error import GLError

        width, height = size or self.render_size
        what = f"OpenGL ({self.backend}) could not allocate the {width}x{height} frame"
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

    def _draw(self, width: int, height: int) -> np.ndarray:
        """OffscreenRenderer.render without the depth readback (and its linearization) that
        pyrender always does: only the colour comes back, as a fresh (height, width, 3)
        array. Any size up to render_size (OSMesa draws into its buffer's lower left)."""
        offscreen = self._renderer
        offscreen._platform.make_current()
        inner = offscreen._renderer
        inner.viewport_width, inner.viewport_height = width, height
        if self._background is not None:
            return self._draw_transmittance(inner)
        color = inner.render(self.scene, self.flags)
        if offscreen._platform.supports_framebuffers():   # EGL: a multisampled framebuffer
            return color
        return np.ascontiguousarray(inner.read_color_buf())   # OSMesa: the front buffer

    def _draw_transmittance(self, inner) -> np.ndarray:
        """The frame with its transmittance in alpha (:mod:`.backdrop`): (height, width,
        4) uint8, read as RGBA."""
        from OpenGL import GL

        from .backdrop import read_front_rgba, transmittance_blending

        with transmittance_blending(sys.modules[type(inner).__module__]):
            color = inner.render(self.scene, self.flags)
        if self._renderer._platform.supports_framebuffers():
            return color             # _read_resolved_color read RGBA
        return read_front_rgba(GL, inner.viewport_width, inner.viewport_height)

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
        channels = 3 if self._background is None else 4    # alpha: the transmittance
        data = GL.glReadPixels(0, 0, width, height, GL.GL_RGB if channels == 3 else GL.GL_RGBA,
                               GL.GL_UNSIGNED_BYTE)
        return np.frombuffer(data, dtype=np.uint8).reshape(height, width, channels)[::-1].copy()

    def close(self) -> None:
        if sys.is_finalizing():     # a frame loop left suspended: the process is ending
            return
        if getattr(self, "_renderer", None) is not None:
            with stopping.deferred():
                self._delete_passes()
                contexts.release(self._renderer)
            self._renderer = None

    def __enter__(self) -> "Renderer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
