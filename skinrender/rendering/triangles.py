"""The triangle pass: the model's parts alone drawn once more, writing at each pixel which
triangle the camera sees at its centre, for the ground truth that follows from the surface
itself (flow, normals, parts: :mod:`..groundtruth`).

It draws as the depth pass does (:mod:`.depth`: the same vertex shader, so the same
positions to the bit, the output's size, no multisampling, the colour pass's culling),
into a framebuffer of its own with an unsigned integer colour attachment (R32UI) and a
depth buffer: each fragment writes ``first + gl_PrimitiveID + 1``, where ``first`` is its
primitive's first triangle (a primitive draws a group of parts, each part's triangles in
turn: the renderer renumbers the ids to the parts' draw order), so that 0 is "no
surface" and the depth test keeps the nearest triangle. The pixels it covers are exactly
those of the depth pass.
"""

from __future__ import annotations

import ctypes

import numpy as np

from .depth import VERTEX_SHADER, begin_model_pass, compile_program

FRAGMENT_SHADER = """#version 330 core
uniform uint first;
out uint triangle;
void main() { triangle = first + uint(gl_PrimitiveID) + 1u; }
"""


def triangle_offsets(face_counts) -> np.ndarray:
    """(P,) faces per part, in draw order -> (P,) each part's first triangle in the whole
    model's numbering (triangle t of part p is ``offsets[p] + t``)."""
    counts = np.asarray(face_counts, dtype=np.int64)
    return np.concatenate([[0], np.cumsum(counts)[:-1]]) if len(counts) else counts


class TrianglePass:
    """A triangle-index framebuffer of ``size`` (width, height) and the program that fills
    it, made in the current OpenGL context and used only there."""

    def __init__(self, gl, size: tuple[int, int]):
        self.gl = gl
        self.width, self.height = size
        self.program = compile_program(gl, VERTEX_SHADER, FRAGMENT_SHADER, "triangle")
        self.matrix = gl.glGetUniformLocation(self.program, "clip_from_draw")
        self.first = gl.glGetUniformLocation(self.program, "first")
        self.renderbuffers = gl.glGenRenderbuffers(2)
        colour, depth = self.renderbuffers
        gl.glBindRenderbuffer(gl.GL_RENDERBUFFER, colour)
        gl.glRenderbufferStorage(gl.GL_RENDERBUFFER, gl.GL_R32UI, self.width, self.height)
        gl.glBindRenderbuffer(gl.GL_RENDERBUFFER, depth)
        gl.glRenderbufferStorage(gl.GL_RENDERBUFFER, gl.GL_DEPTH_COMPONENT24, self.width,
                                 self.height)
        self.framebuffer = gl.glGenFramebuffers(1)
        gl.glBindFramebuffer(gl.GL_FRAMEBUFFER, self.framebuffer)
        gl.glFramebufferRenderbuffer(gl.GL_FRAMEBUFFER, gl.GL_COLOR_ATTACHMENT0,
                                     gl.GL_RENDERBUFFER, colour)
        gl.glFramebufferRenderbuffer(gl.GL_FRAMEBUFFER, gl.GL_DEPTH_ATTACHMENT,
                                     gl.GL_RENDERBUFFER, depth)
        gl.glDrawBuffer(gl.GL_COLOR_ATTACHMENT0)
        gl.glReadBuffer(gl.GL_COLOR_ATTACHMENT0)
        status = gl.glCheckFramebufferStatus(gl.GL_FRAMEBUFFER)
        gl.glBindFramebuffer(gl.GL_FRAMEBUFFER, 0)
        if status != gl.GL_FRAMEBUFFER_COMPLETE:
            raise RuntimeError(f"the triangle framebuffer is incomplete (status {status:#x})")

    def draw(self, primitives, culls, firsts, clip_from_draw: np.ndarray) -> np.ndarray:
        """Draw pyrender primitives (already in the context) and read the triangles.

        culls: per primitive, whether the colour pass culls its back faces (this pass
        does too); firsts: per primitive, its first triangle (:func:`triangle_offsets`);
        clip_from_draw: (4, 4) the projection times the view matrix. Returns (H, W)
        uint32, top row first: 0 where no part is, else 1 + the triangle's index.
        """
        gl = self.gl
        begin_model_pass(gl, self.framebuffer, (self.width, self.height))
        gl.glClearBufferuiv(gl.GL_COLOR, 0, np.zeros(4, dtype=np.uint32))
        gl.glUseProgram(self.program)
        gl.glUniformMatrix4fv(self.matrix, 1, gl.GL_TRUE,
                              np.ascontiguousarray(clip_from_draw, dtype=np.float32))
        for primitive, cull, first in zip(primitives, culls, firsts):
            if cull:
                gl.glEnable(gl.GL_CULL_FACE)
                gl.glCullFace(gl.GL_BACK)
            else:
                gl.glDisable(gl.GL_CULL_FACE)
            gl.glUniform1ui(self.first, int(first))
            primitive._bind()
            gl.glDrawElements(gl.GL_TRIANGLES, primitive.indices.size, gl.GL_UNSIGNED_INT,
                              ctypes.c_void_p(0))
            primitive._unbind()
        gl.glUseProgram(0)
        gl.glBindFramebuffer(gl.GL_READ_FRAMEBUFFER, self.framebuffer)
        gl.glReadBuffer(gl.GL_COLOR_ATTACHMENT0)
        gl.glPixelStorei(gl.GL_PACK_ALIGNMENT, 4)
        data = gl.glReadPixels(0, 0, self.width, self.height, gl.GL_RED_INTEGER,
                               gl.GL_UNSIGNED_INT)
        gl.glBindFramebuffer(gl.GL_FRAMEBUFFER, 0)
        ids = np.frombuffer(data, dtype=np.uint32).reshape(self.height, self.width)
        return np.ascontiguousarray(ids[::-1])

    def delete(self) -> None:
        gl = self.gl
        gl.glDeleteFramebuffers(1, [self.framebuffer])
        gl.glDeleteRenderbuffers(2, list(self.renderbuffers))
        gl.glDeleteProgram(self.program)
