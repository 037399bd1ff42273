"""The surface pass: the model's parts drawn once more, the ground truth computed where the
GPU interpolates it (flow, normals, triangle indices), for :mod:`..groundtruth`.

Each part is drawn from the colour pass's own vertex positions and indices (the same
positions to the bit, so the covered pixels are exactly those of the depth pass), at the
output's size without multisampling, with the colour pass's culling, and with three more
attributes per vertex: where the vertex is in the previous and in the next frame of the
view, in that frame's OpenCV camera coordinates, and its shading normal (a flat part's
face normal) in this frame's. The rasterizer interpolates them perspective-correctly: at a
pixel's centre, the blend of a triangle's corners by the barycentric coordinates of the
surface point seen there. So the fragment shader has that same point of the same triangle
in each neighbour frame, and projects it through that frame's camera: the flow is the
pixel it lands on less this pixel's centre; and the normal is the blended normal,
normalized and turned towards the camera (n . d <= 0 for the ray d through the pixel).
A point behind a neighbour's camera has no pixel: NaN.

The picture is drawn upside down (the projection's y negated, the front faces' winding
with it), so that the rows read back come top row first, as the outputs keep them: the
arrays read are the outputs, without a copy.
"""

from __future__ import annotations

import ctypes

import numpy as np

from .depth import begin_model_pass, compile_program

VERTEX_SHADER = """#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 previous;
layout(location = 2) in vec3 following;
layout(location = 3) in vec3 normal;
uniform mat4 clip_from_draw;
out vec3 v_previous;
out vec3 v_following;
out vec3 v_normal;
void main() {
    gl_Position = clip_from_draw * vec4(position, 1.0);
    v_previous = previous;
    v_following = following;
    v_normal = normal;
}
"""
FRAGMENT_SHADER = """#version 330 core
in vec3 v_previous;
in vec3 v_following;
in vec3 v_normal;
uniform vec4 intrinsics;            // fx, fy, cx, cy
uniform uint first;
layout(location = 0) out vec2 forward;
layout(location = 1) out vec2 backward;
layout(location = 2) out vec4 normal;
layout(location = 3) out uint triangle;

vec2 moved(vec3 point, vec2 centre) {
    if (point.z <= 0.0) return vec2(intBitsToFloat(0x7fc00000));   // behind: no pixel
    return intrinsics.xy * point.xy / point.z + intrinsics.zw - centre;
}

void main() {
    vec2 centre = gl_FragCoord.xy;  // drawn upside down: OpenCV's (u, v) of the centre
    forward = moved(v_following, centre);
    backward = moved(v_previous, centre);
    vec3 n = normalize(v_normal);
    vec3 ray = vec3((centre - intrinsics.zw) / intrinsics.xy, 1.0);
    normal = vec4(dot(n, ray) > 0.0 ? -n : n, 0.0);
    triangle = first + uint(gl_PrimitiveID) + 1u;
}
"""
OUTPUTS = ("forward", "backward", "normals", "triangles")
FORMATS = {"forward": ("GL_RG32F", "GL_RG", "GL_FLOAT", np.float32, 2),
           "backward": ("GL_RG32F", "GL_RG", "GL_FLOAT", np.float32, 2),
           "normals": ("GL_RGBA32F", "GL_RGB", "GL_FLOAT", np.float32, 3),
           "triangles": ("GL_R32UI", "GL_RED_INTEGER", "GL_UNSIGNED_INT", np.uint32, 1)}
ROW_FLOATS = 9      # previous (3), following (3), normal (3)
UPSIDE_DOWN = np.diag([1.0, -1.0, 1.0, 1.0])


class SurfacePass:
    """A framebuffer of ``size`` (width, height) with an attachment per output asked for
    (of OUTPUTS), and the program that fills it, made in the current OpenGL context and
    used only there."""

    def __init__(self, gl, size: tuple[int, int], outputs):
        self.gl = gl
        self.width, self.height = size
        self.outputs = tuple(name for name in OUTPUTS if name in outputs)
        self.program = compile_program(gl, VERTEX_SHADER, FRAGMENT_SHADER, "surface")
        self.uniforms = {name: gl.glGetUniformLocation(self.program, name)
                         for name in ("clip_from_draw", "intrinsics", "first")}
        self.framebuffer = gl.glGenFramebuffers(1)
        gl.glBindFramebuffer(gl.GL_FRAMEBUFFER, self.framebuffer)
        self.renderbuffers = list(gl.glGenRenderbuffers(len(self.outputs) + 1))
        draw = [gl.GL_NONE] * len(OUTPUTS)
        for rb, name in zip(self.renderbuffers, self.outputs):
            slot = OUTPUTS.index(name)
            gl.glBindRenderbuffer(gl.GL_RENDERBUFFER, rb)
            gl.glRenderbufferStorage(gl.GL_RENDERBUFFER, getattr(gl, FORMATS[name][0]),
                                     self.width, self.height)
            gl.glFramebufferRenderbuffer(gl.GL_FRAMEBUFFER, gl.GL_COLOR_ATTACHMENT0 + slot,
                                         gl.GL_RENDERBUFFER, rb)
            draw[slot] = gl.GL_COLOR_ATTACHMENT0 + slot
        gl.glBindRenderbuffer(gl.GL_RENDERBUFFER, self.renderbuffers[-1])
        gl.glRenderbufferStorage(gl.GL_RENDERBUFFER, gl.GL_DEPTH_COMPONENT24, self.width,
                                 self.height)
        gl.glFramebufferRenderbuffer(gl.GL_FRAMEBUFFER, gl.GL_DEPTH_ATTACHMENT,
                                     gl.GL_RENDERBUFFER, self.renderbuffers[-1])
        gl.glDrawBuffers(len(draw), np.array(draw, dtype=np.uint32))
        status = gl.glCheckFramebufferStatus(gl.GL_FRAMEBUFFER)
        gl.glBindFramebuffer(gl.GL_FRAMEBUFFER, 0)
        if status != gl.GL_FRAMEBUFFER_COMPLETE:
            raise RuntimeError(f"the surface framebuffer is incomplete (status {status:#x})")
        self._vaos: dict[int, tuple[int, int]] = {}     # part -> (vertex array, buffer)

    def _vao(self, index: int, primitive, stride: int) -> tuple[int, int]:
        """Part ``index``'s vertex array: the colour pass's positions and indices, and a
        buffer of this pass's attributes."""
        if index in self._vaos:
            return self._vaos[index]
        gl = self.gl
        vao = gl.glGenVertexArrays(1)
        buffer = gl.glGenBuffers(1)
        gl.glBindVertexArray(vao)
        gl.glBindBuffer(gl.GL_ARRAY_BUFFER, primitive._buffers[0])
        gl.glEnableVertexAttribArray(0)
        gl.glVertexAttribPointer(0, 3, gl.GL_FLOAT, gl.GL_FALSE, stride, ctypes.c_void_p(0))
        gl.glBindBuffer(gl.GL_ARRAY_BUFFER, buffer)
        for location in (1, 2, 3):
            gl.glEnableVertexAttribArray(location)
            gl.glVertexAttribPointer(location, 3, gl.GL_FLOAT, gl.GL_FALSE, 4 * ROW_FLOATS,
                                     ctypes.c_void_p(12 * (location - 1)))
        gl.glBindBuffer(gl.GL_ELEMENT_ARRAY_BUFFER, primitive._buffers[-1])
        gl.glBindVertexArray(0)
        gl.glBindBuffer(gl.GL_ARRAY_BUFFER, 0)
        self._vaos[index] = (vao, buffer)
        return vao, buffer

    def draw(self, parts, clip_from_draw: np.ndarray, intrinsics) -> dict[str, np.ndarray]:
        """Draw the parts and read each output.

        parts: per part, (pyrender primitive, its vertex row's bytes, (n, 9) float32 rows
        of this pass's attributes (one per GL vertex), cull, first triangle); the
        projection times the view matrix, (4, 4); intrinsics: (fx, fy, cx, cy) of the
        output. Returns output name -> (H, W, C) (or (H, W)) arrays, top row first:
        forward and backward (H, W, 2) float32, normals (H, W, 3) float32, triangles
        (H, W) uint32 (0: no surface, else 1 + the triangle's index); 0 where no surface.
        """
        gl = self.gl
        begin_model_pass(gl, self.framebuffer, (self.width, self.height))
        for name in self.outputs:
            slot = OUTPUTS.index(name)
            if name == "triangles":
                gl.glClearBufferuiv(gl.GL_COLOR, slot, np.zeros(4, dtype=np.uint32))
            else:
                gl.glClearBufferfv(gl.GL_COLOR, slot, np.zeros(4, dtype=np.float32))
        gl.glUseProgram(self.program)
        gl.glUniformMatrix4fv(self.uniforms["clip_from_draw"], 1, gl.GL_TRUE,
                              np.ascontiguousarray(UPSIDE_DOWN @ clip_from_draw,
                                                   dtype=np.float32))
        gl.glUniform4f(self.uniforms["intrinsics"], *(float(v) for v in intrinsics))
        gl.glFrontFace(gl.GL_CW)            # upside down, the front faces wind the other way
        try:
            for index, (primitive, stride, rows, cull, first) in enumerate(parts):
                vao, buffer = self._vao(index, primitive, stride)
                gl.glBindBuffer(gl.GL_ARRAY_BUFFER, buffer)
                gl.glBufferData(gl.GL_ARRAY_BUFFER, rows.nbytes, rows, gl.GL_STREAM_DRAW)
                gl.glBindBuffer(gl.GL_ARRAY_BUFFER, 0)
                if cull:
                    gl.glEnable(gl.GL_CULL_FACE)
                    gl.glCullFace(gl.GL_BACK)
                else:
                    gl.glDisable(gl.GL_CULL_FACE)
                gl.glUniform1ui(self.uniforms["first"], int(first))
                gl.glBindVertexArray(vao)
                gl.glDrawElements(gl.GL_TRIANGLES, primitive.indices.size,
                                  gl.GL_UNSIGNED_INT, ctypes.c_void_p(0))
                gl.glBindVertexArray(0)
        finally:
            gl.glFrontFace(gl.GL_CCW)
            gl.glUseProgram(0)
        out = {name: self._read(name) for name in self.outputs}
        gl.glBindFramebuffer(gl.GL_FRAMEBUFFER, 0)
        return out

    def _read(self, name: str) -> np.ndarray:
        gl = self.gl
        _, layout, kind, dtype, channels = FORMATS[name]
        shape = (self.height, self.width) + ((channels,) if channels > 1 else ())
        array = np.empty(shape, dtype=dtype)
        gl.glBindFramebuffer(gl.GL_READ_FRAMEBUFFER, self.framebuffer)
        gl.glReadBuffer(gl.GL_COLOR_ATTACHMENT0 + OUTPUTS.index(name))
        gl.glPixelStorei(gl.GL_PACK_ALIGNMENT, 4)
        gl.glReadPixels(0, 0, self.width, self.height, getattr(gl, layout), getattr(gl, kind),
                        array)
        return array

    def delete(self) -> None:
        gl = self.gl
        for vao, buffer in self._vaos.values():
            gl.glDeleteVertexArrays(1, [vao])
            gl.glDeleteBuffers(1, [buffer])
        gl.glDeleteFramebuffers(1, [self.framebuffer])
        gl.glDeleteRenderbuffers(len(self.renderbuffers), self.renderbuffers)
        gl.glDeleteProgram(self.program)
