"""The depth readback: the model's parts alone drawn once more into a depth buffer of the
output's size, without multisampling, so that each pixel holds the surface at its centre.

It draws the renderer's own vertex buffers with a program of its own (positions only, no
shading) into a framebuffer of its own: whatever else the scene holds (a floor, say) and
whatever size the colour pass renders at stay out of it. The front pass culls back faces
where the colour pass does, so that it sees what the image shows; the back pass culls
front faces, which leaves the nearest back-facing surface along each ray: for a closed
surface, where the ray leaves the body it first entered (see
:func:`..annotations.joints_visible`).
"""

from __future__ import annotations

import ctypes

import numpy as np

VERTEX_SHADER = """#version 330 core
layout(location = 0) in vec3 position;
uniform mat4 clip_from_draw;
void main() { gl_Position = clip_from_draw * vec4(position, 1.0); }
"""
FRAGMENT_SHADER = """#version 330 core
void main() {}
"""


def linear_depth(buffer: np.ndarray, near: float, far: float, unit: float) -> np.ndarray:
    """(H, W) depth buffer values in [0, 1] -> (H, W) float32 camera-plane distances.

    near, far: the clip planes the buffer was drawn with, in draw units; unit: scene units
    per draw unit (:class:`.camera.DrawFrame`). 1 (nothing drawn) becomes 0. Inverts the
    perspective projection's z_ndc = (f + n) / (f - n) - 2 f n / ((f - n) z), in float64,
    only where a surface is.
    """
    buffer = np.asarray(buffer)
    surface = buffer < 1.0
    ndc = 2.0 * buffer[surface].astype(np.float64) - 1.0
    z = np.zeros(buffer.shape, dtype=np.float32)
    z[surface] = 2.0 * near * far / (far + near - ndc * (far - near)) * unit
    return z


def begin_model_pass(gl, framebuffer: int, size: tuple[int, int]) -> None:
    """Bind ``framebuffer`` and set what every model-only pass draws with, whatever the
    colour pass left: the whole (width, height) viewport, no multisampling (each pixel is
    the surface at its centre), no blending, the nearest surface kept (depth test LESS
    into [0, 1], depth writes on), filled polygons, and the depth cleared."""
    gl.glBindFramebuffer(gl.GL_FRAMEBUFFER, framebuffer)
    gl.glViewport(0, 0, *size)
    gl.glDisable(gl.GL_MULTISAMPLE)
    gl.glDisable(gl.GL_BLEND)        # blending is undefined on integer attachments
    gl.glEnable(gl.GL_DEPTH_TEST)
    gl.glDepthMask(gl.GL_TRUE)
    gl.glDepthFunc(gl.GL_LESS)
    gl.glDepthRange(0.0, 1.0)
    gl.glPolygonMode(gl.GL_FRONT_AND_BACK, gl.GL_FILL)
    gl.glClearDepth(1.0)
    gl.glClear(gl.GL_DEPTH_BUFFER_BIT)


def draw_spans(gl, primitive, spans=None) -> None:
    """Draw the bound ``primitive``'s triangles: all, or the (first triangle, triangles)
    ``spans`` of its index buffer."""
    if spans is None:
        gl.glDrawElements(gl.GL_TRIANGLES, primitive.indices.size, gl.GL_UNSIGNED_INT,
                          ctypes.c_void_p(0))
        return
    for first, count in spans:
        gl.glDrawElements(gl.GL_TRIANGLES, 3 * int(count), gl.GL_UNSIGNED_INT,
                          ctypes.c_void_p(12 * int(first)))


def compile_program(gl, vertex_shader: str, fragment_shader: str, what: str) -> int:
    """A linked program of the two shader sources, in the current context; ``what`` names
    it in the error that a driver's refusal raises."""
    program = gl.glCreateProgram()
    for kind, source in ((gl.GL_VERTEX_SHADER, vertex_shader),
                         (gl.GL_FRAGMENT_SHADER, fragment_shader)):
        shader = gl.glCreateShader(kind)
        gl.glShaderSource(shader, source)
        gl.glCompileShader(shader)
        if not gl.glGetShaderiv(shader, gl.GL_COMPILE_STATUS):
            raise RuntimeError(f"{what} shader: {gl.glGetShaderInfoLog(shader)!r}")
        gl.glAttachShader(program, shader)
        gl.glDeleteShader(shader)          # freed with the program
    gl.glLinkProgram(program)
    if not gl.glGetProgramiv(program, gl.GL_LINK_STATUS):
        raise RuntimeError(f"{what} program: {gl.glGetProgramInfoLog(program)!r}")
    return program


class DepthPass:
    """A depth-only framebuffer of ``size`` (width, height) and the program that fills it,
    made in the current OpenGL context and used only there."""

    def __init__(self, gl, size: tuple[int, int]):
        self.gl = gl
        self.width, self.height = size
        self.program = compile_program(gl, VERTEX_SHADER, FRAGMENT_SHADER, "depth")
        self.matrix = gl.glGetUniformLocation(self.program, "clip_from_draw")
        self.renderbuffer = gl.glGenRenderbuffers(1)
        gl.glBindRenderbuffer(gl.GL_RENDERBUFFER, self.renderbuffer)
        gl.glRenderbufferStorage(gl.GL_RENDERBUFFER, gl.GL_DEPTH_COMPONENT24, self.width,
                                 self.height)
        self.framebuffer = gl.glGenFramebuffers(1)
        gl.glBindFramebuffer(gl.GL_FRAMEBUFFER, self.framebuffer)
        gl.glFramebufferRenderbuffer(gl.GL_FRAMEBUFFER, gl.GL_DEPTH_ATTACHMENT,
                                     gl.GL_RENDERBUFFER, self.renderbuffer)
        gl.glDrawBuffer(gl.GL_NONE)
        gl.glReadBuffer(gl.GL_NONE)
        status = gl.glCheckFramebufferStatus(gl.GL_FRAMEBUFFER)
        gl.glBindFramebuffer(gl.GL_FRAMEBUFFER, 0)
        if status != gl.GL_FRAMEBUFFER_COMPLETE:
            raise RuntimeError(f"the depth framebuffer is incomplete (status {status:#x})")

    def draw(self, draws, clip_from_draw: np.ndarray, back: bool) -> np.ndarray:
        """Draw pyrender primitives (already in the context) and read the depth buffer.

        draws: per primitive, (primitive, cull, spans): cull, whether the colour pass
        culls its back faces (the front pass follows it; the back pass culls every front
        face); spans, the (first triangle, triangles) ranges of it to draw, or None for
        all. clip_from_draw: (4, 4) the projection times the view matrix. Returns (H, W)
        float32 buffer values, top row first.
        """
        gl = self.gl
        begin_model_pass(gl, self.framebuffer, (self.width, self.height))
        gl.glUseProgram(self.program)
        gl.glUniformMatrix4fv(self.matrix, 1, gl.GL_TRUE,
                              np.ascontiguousarray(clip_from_draw, dtype=np.float32))
        for primitive, cull, spans in draws:
            if back or cull:
                gl.glEnable(gl.GL_CULL_FACE)
                gl.glCullFace(gl.GL_FRONT if back else gl.GL_BACK)
            else:
                gl.glDisable(gl.GL_CULL_FACE)
            primitive._bind()
            draw_spans(gl, primitive, spans)
            primitive._unbind()
        gl.glUseProgram(0)
        gl.glCullFace(gl.GL_BACK)
        gl.glBindFramebuffer(gl.GL_READ_FRAMEBUFFER, self.framebuffer)
        data = gl.glReadPixels(0, 0, self.width, self.height, gl.GL_DEPTH_COMPONENT,
                               gl.GL_FLOAT)
        gl.glBindFramebuffer(gl.GL_FRAMEBUFFER, 0)
        return np.frombuffer(data, dtype=np.float32).reshape(self.height, self.width)[::-1]

    def delete(self) -> None:
        gl = self.gl
        gl.glDeleteFramebuffers(1, [self.framebuffer])
        gl.glDeleteRenderbuffers(1, [self.renderbuffer])
        gl.glDeleteProgram(self.program)
