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
arrays read are the outputs, without a copy. Only the box of pixels that the parts can
cover (:func:`screen_box`) is cleared and read back, into arrays of zeros: on a CPU
rasterizer the readback of a frame's float attachments costs more than drawing them. The
arrays are used again once nothing holds them (:mod:`.reuse`).
"""

from __future__ import annotations

import ctypes

import numpy as np

from .depth import begin_model_pass, compile_program
from .reuse import ReusedArrays, hand_out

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
MARGIN = 2      # pixels around the vertices' projections: more than the rasterizer's snap


def screen_box(positions, clip_from_draw: np.ndarray, size: tuple[int, int]):
    """The pixels that triangles over ``positions`` (a list of (V, 3) draw-coordinate
    points) can cover when drawn through (4, 4) ``clip_from_draw`` into a (width,
    height) picture: (x0, y0, x1, y1) in window pixels, x0 <= x < x1, y0 <= y < y1, with
    :data:`MARGIN` to spare; the whole picture when a point is at or behind the camera's
    plane (its triangles' projections are not within the points'); None when the points
    project outside the picture.

    A triangle in front of the camera covers only pixels inside its corners'
    projections (clipping by the near and far planes only cuts it down)."""
    width, height = size
    lows, highs = [], []
    rows = clip_from_draw[[0, 1, 3]].astype(np.float32)    # in float32, as the GPU draws
    for points in positions:
        if not len(points):
            continue
        # Column by column: the positions are a strided view of the vertex rows.
        x, y, w = (points[:, 0] * r[0] + points[:, 1] * r[1] + points[:, 2] * r[2] + r[3]
                   for r in rows)
        if not (w.min() > 0) or not (np.isfinite(x).all() and np.isfinite(y).all()):
            return 0, 0, width, height
        x, y = x / w, y / w
        lows.append((x.min(), y.min()))
        highs.append((x.max(), y.max()))
    if not lows:
        return None
    low, high = np.min(lows, axis=0).astype(np.float64), np.max(highs, axis=0).astype(np.float64)
    x = (np.array([low[0], high[0]]) + 1.0) * (0.5 * width)
    y = (np.array([low[1], high[1]]) + 1.0) * (0.5 * height)
    x0 = max(0, int(np.floor(x.min())) - MARGIN)
    x1 = min(width, int(np.ceil(x.max())) + MARGIN)
    y0 = max(0, int(np.floor(y.min())) - MARGIN)
    y1 = min(height, int(np.ceil(y.max())) + MARGIN)
    if x1 <= x0 or y1 <= y0:
        return None
    return x0, y0, x1, y1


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
        shapes = {name: ((self.height, self.width) + ((channels,) if channels > 1 else ()),
                         dtype) for name, (*_, dtype, channels) in FORMATS.items()}
        self._arrays = ReusedArrays({**shapes, "covered": ((self.height, self.width), bool)})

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

    def draw(self, parts, clip_from_draw: np.ndarray, intrinsics,
             positions=None, covered: bool = False) -> dict[str, np.ndarray]:
        """Draw the parts and read each output.

        parts: per primitive (a group of parts drawn as one), (pyrender primitive, its
        vertex row's bytes, (n, 9) float32 rows of this pass's attributes (one per GL
        vertex), cull, first triangle in the primitives' numbering); the projection times
        the view matrix, (4, 4); intrinsics: (fx, fy, cx, cy) of the output; positions:
        per primitive, the (n, 3) draw-coordinate positions it holds (they bound the
        pixels cleared and read, :func:`screen_box`; None: all).
        Returns output name -> (H, W, C) (or (H, W)) arrays, top row first: forward and
        backward (H, W, 2) float32, normals (H, W, 3) float32, triangles (H, W) uint32
        (0: no surface, else 1 + the triangle's index); 0 where no surface; with
        ``covered`` (and the triangles among the outputs) also "covered", (H, W) bool,
        where the triangles are. The arrays are read-only, and are not written again
        while anything holds them (:mod:`.reuse`).
        """
        return self.finish(self.start(parts, clip_from_draw, intrinsics, positions, covered))

    def start(self, parts, clip_from_draw: np.ndarray, intrinsics, positions=None,
              covered: bool = False) -> tuple:
        """:meth:`draw` without the readback: the parts drawn (the rasterizer may still be
        at it), for :meth:`finish` to read once other work has been given it (the colour
        pass), so that a CPU rasterizer draws this while that is being set up. Returns
        what :meth:`finish` takes."""
        gl = self.gl
        clip = UPSIDE_DOWN @ clip_from_draw
        size = (self.width, self.height)
        box = (0, 0, *size) if positions is None else screen_box(positions, clip, size)
        names = self.outputs + (("covered",) if covered else ())
        if box is not None:
            begin_model_pass(gl, self.framebuffer, size)
            try:
                gl.glEnable(gl.GL_SCISSOR_TEST)
                gl.glScissor(box[0], box[1], box[2] - box[0], box[3] - box[1])
                self._clear()
                self._draw_parts(parts, clip, intrinsics)
            finally:
                gl.glDisable(gl.GL_SCISSOR_TEST)
                gl.glBindFramebuffer(gl.GL_FRAMEBUFFER, 0)
        return box, names

    def finish(self, started: tuple) -> dict[str, np.ndarray]:
        """The outputs of a :meth:`start`, read back (what :meth:`draw` returns)."""
        box, names = started
        out = {name: self._arrays.get(name, box) for name in names}
        if box is None:                      # nothing in the picture
            return hand_out(out)
        x0, y0, x1, y1 = box
        for name in self.outputs:
            self._read(name, out[name], box)
        self.gl.glBindFramebuffer(self.gl.GL_FRAMEBUFFER, 0)
        if "covered" in out:
            inside = np.s_[y0:y1, x0:x1]
            np.not_equal(out["triangles"][inside], 0, out=out["covered"][inside])
        return hand_out(out)

    def _clear(self) -> None:
        gl = self.gl
        for name in self.outputs:
            slot = OUTPUTS.index(name)
            if name == "triangles":
                gl.glClearBufferuiv(gl.GL_COLOR, slot, np.zeros(4, dtype=np.uint32))
            else:
                gl.glClearBufferfv(gl.GL_COLOR, slot, np.zeros(4, dtype=np.float32))

    def _draw_parts(self, parts, clip: np.ndarray, intrinsics) -> None:
        gl = self.gl
        gl.glUseProgram(self.program)
        gl.glUniformMatrix4fv(self.uniforms["clip_from_draw"], 1, gl.GL_TRUE,
                              np.ascontiguousarray(clip, dtype=np.float32))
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

    def _read(self, name: str, array: np.ndarray, box) -> None:
        """Read the box (x0, y0, x1, y1) of output ``name`` into the same pixels of
        ``array`` (rows of the full width: GL_PACK_ROW_LENGTH)."""
        from OpenGL.raw.GL.VERSION.GL_1_0 import glReadPixels

        gl = self.gl
        _, layout, kind, _, _ = FORMATS[name]
        x0, y0, x1, y1 = box
        gl.glBindFramebuffer(gl.GL_READ_FRAMEBUFFER, self.framebuffer)
        gl.glReadBuffer(gl.GL_COLOR_ATTACHMENT0 + OUTPUTS.index(name))
        gl.glPixelStorei(gl.GL_PACK_ALIGNMENT, 4)
        gl.glPixelStorei(gl.GL_PACK_ROW_LENGTH, self.width)
        try:
            address = array.ctypes.data + y0 * array.strides[0] + x0 * array.strides[1]
            glReadPixels(x0, y0, x1 - x0, y1 - y0, getattr(gl, layout), getattr(gl, kind),
                         ctypes.c_void_p(address))
        finally:
            gl.glPixelStorei(gl.GL_PACK_ROW_LENGTH, 0)

    def delete(self) -> None:
        gl = self.gl
        for vao, buffer in self._vaos.values():
            gl.glDeleteVertexArrays(1, [vao])
            gl.glDeleteBuffers(1, [buffer])
        gl.glDeleteFramebuffers(1, [self.framebuffer])
        gl.glDeleteRenderbuffers(len(self.renderbuffers), self.renderbuffers)
        gl.glDeleteProgram(self.program)
