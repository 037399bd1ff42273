"""What a renderer reads back of the model's surface beside the colour, each from a pass
that draws the model's parts alone, as uploaded last, at the output's size: the depth
(:mod:`.depth`), the triangle seen at each pixel (:mod:`.triangles`), and the flow,
normals and triangles computed on the GPU (:mod:`.surface_pass`). A mixin of
:class:`.renderer.Renderer`: the passes are made at their first use and deleted with it."""

from __future__ import annotations

import numpy as np

from .. import stopping


class ModelPasses:
    """The model-only passes of a Renderer (which owns ``_renderer``, ``_buffers``,
    ``parts``, ``_frame``, ``_camera``, ``_pose``, ``width``, ``height``)."""

    _depth_pass = None
    _triangle_pass = None
    _surface_passes: dict | None = None
    _renumbered = None          # (the triangle renumbering table or None,), made once

    def depth(self, back: bool = False, parts=None) -> np.ndarray:
        """The camera-plane distance (z in camera coordinates, scene units) of the model's
        nearest surface at each pixel centre, as uploaded last: (H, W) float32 at the
        output size, 0 where no part is. ``back``: the nearest back-facing surface instead
        (see :mod:`.depth`). Only the model's parts are drawn, nothing else in the scene;
        ``parts``: only these of them (indices in the draw order)."""
        with stopping.deferred(), self._memory_errors():
            from OpenGL import GL

            from .depth import DepthPass, linear_depth

            self._renderer._platform.make_current()
            if self._depth_pass is None:
                self._depth_pass = DepthPass(GL, (self.width, self.height))
            frame = self._frame
            buffer = self._depth_pass.draw(self._draws(parts), self._clip_from_draw(), back)
        return linear_depth(buffer, frame.near, frame.far, frame.unit)

    def triangles(self) -> np.ndarray:
        """Which triangle of the model the camera sees at each pixel centre, as uploaded
        last: (H, W) uint32 at the output size, 0 where no part is, else 1 + the
        triangle's index in the draw order (the parts in turn, each part's faces in
        order: :func:`.triangles.triangle_offsets`). Drawn as the depth pass draws, so it
        covers exactly the pixels where depth() is above 0."""
        with stopping.deferred(), self._memory_errors():
            from OpenGL import GL

            from .triangles import TrianglePass, triangle_offsets

            self._renderer._platform.make_current()
            if self._triangle_pass is None:
                self._triangle_pass = TrianglePass(GL, (self.width, self.height))
            ids = self._triangle_pass.draw(
                [b.primitive for b in self._buffers], [b.part.cull for b in self._buffers],
                triangle_offsets([len(b.indices) for b in self._buffers]),
                self._clip_from_draw())
        return self._in_draw_order(ids)

    def _draws(self, parts=None) -> list:
        """Per group of parts drawn as one (the renderer's ``_groups``), (primitive,
        cull, spans): the spans of ``parts`` (indices in the draw order; None: all) in its
        index buffer, None for the whole; groups without any left out."""
        chosen = None if parts is None else set(int(i) for i in parts)
        if chosen is not None and not chosen <= set(range(len(self.parts))):
            raise IndexError(f"no parts {sorted(chosen - set(range(len(self.parts))))} "
                             f"among {len(self.parts)}")
        draws = []
        for group, buffer in zip(self._groups, self._buffers):
            spans = None
            if chosen is not None:
                spans = [span for i, span in zip(group, buffer.spans) if i in chosen]
                if not spans:
                    continue
                if len(spans) == len(group):
                    spans = None
            draws.append((buffer.primitive, buffer.part.cull, spans))
        return draws

    def _in_draw_order(self, ids: np.ndarray) -> np.ndarray:
        """(H, W) uint32 triangle ids numbered as the groups draw them (each group's
        parts in turn) -> as the draw order numbers them (:meth:`triangles`)."""
        table = self._renumbering()
        return ids if table is None else table[ids]

    def _renumbering(self):
        """(T + 1,) uint32: 1 + a triangle's index in the draw order, at 1 + its index
        as the groups draw it (0 at 0); None where the two are the same."""
        if self._renumbered is None:
            from .triangles import triangle_offsets

            firsts = triangle_offsets([len(p.faces) for p in self.parts])
            order = [i for group in self._groups for i in group]
            table = None
            if order != sorted(order):
                table = np.concatenate([[0]] + [
                    np.arange(firsts[i], firsts[i] + len(self.parts[i].faces)) + 1
                    for i in order]).astype(np.uint32)
            self._renumbered = (table,)
        return self._renumbered[0]

    def surface(self, posed, previous=None, following=None, normals: bool = False,
                triangles: bool = False, covered: bool = False) -> dict[str, np.ndarray]:
        """The flow, normals and triangles of the model as uploaded last, from the GPU
        (:mod:`.surface_pass`): ``posed``, the PosedParts drawn; ``previous`` and
        ``following`` (for the flow), each the neighbour frame's (PosedParts, (4, 4)
        camera pose); ``normals``, ``triangles``, ``covered``: whether to read them.
        Returns what was asked of "forward", "backward" (H, W, 2), "normals" (H, W, 3)
        float32, "triangles" (H, W) uint32 and "covered" (H, W) bool (where the
        triangles are), top row first, 0 where no surface."""
        return self.surface_finish(self.surface_start(posed, previous, following, normals,
                                                      triangles, covered))

    def surface_start(self, posed, previous=None, following=None, normals: bool = False,
                      triangles: bool = False, covered: bool = False):
        """:meth:`surface`'s pass drawn and not yet read: called between ``upload`` and
        ``draw``, the rasterizer (a CPU one: llvmpipe's threads) draws it while the colour
        pass is being set up. Returns what :meth:`surface_finish` takes, once ``draw``
        (and any other pass) is done; one pass at a time (a second one asking for the same
        outputs would draw over the first before it is read)."""
        from ..annotations import intrinsics, world_to_camera
        from .surface_pass import ROW_FLOATS, SurfacePass
        from .triangles import triangle_offsets

        outputs = (("forward", "backward") if previous is not None else ()) \
            + (("normals",) if normals else ()) \
            + (("triangles",) if triangles or covered else ())
        flows = [] if previous is None else [
            (neighbour, world_to_camera(pose)) for neighbour, pose in (previous, following)]
        turn = world_to_camera(self._pose)[:3, :3]
        firsts = triangle_offsets([len(b.indices) for b in self._buffers])
        parts = []
        for group, buffer, first in zip(self._groups, self._buffers, firsts):
            rows = np.zeros((len(buffer.data), ROW_FLOATS), dtype=np.float32)
            for index, part, block, corners in zip(group, buffer.parts, buffer.rows,
                                                   buffer.corners):
                for k, (neighbour, to_cam) in enumerate(flows):
                    points = neighbour[index].vertices
                    points = points if corners is None else points[corners]
                    rows[block, 3 * k:3 * k + 3] = points @ to_cam[:3, :3].T + to_cam[:3, 3]
                if normals:
                    now = posed[index]
                    shading = np.repeat(now.face_normals, 3, axis=0) if part.flat \
                        else now.normals
                    rows[block, 6:9] = shading @ turn.T
            parts.append((buffer.primitive, buffer.data.shape[1] * 4, rows, buffer.part.cull,
                          first))
        with stopping.deferred(), self._memory_errors():
            from OpenGL import GL

            self._renderer._platform.make_current()
            passes = self._surface_passes = self._surface_passes or {}
            if outputs not in passes:
                passes[outputs] = SurfacePass(GL, (self.width, self.height), outputs)
            started = passes[outputs].start(
                parts, self._clip_from_draw(), intrinsics((self.width, self.height), self._yfov),
                [buffer.data[:, :3] for buffer in self._buffers], covered=covered)
        return passes[outputs], started, triangles

    def surface_finish(self, pending) -> dict[str, np.ndarray]:
        """The outputs of a :meth:`surface_start` (what :meth:`surface` returns)."""
        surface_pass, started, triangles = pending
        with stopping.deferred(), self._memory_errors():
            self._renderer._platform.make_current()
            read = surface_pass.finish(started)
        if not triangles:
            read.pop("triangles", None)
        if "triangles" in read:
            read["triangles"] = self._in_draw_order(read["triangles"])
        return read

    def _clip_from_draw(self) -> np.ndarray:
        """(4, 4) the projection times the view matrix of the last upload, in draw
        coordinates, at the output size."""
        camera = self._camera.camera
        return camera.get_projection_matrix(self.width, self.height) \
            @ np.linalg.inv(self._frame.pose)

    def _delete_passes(self) -> None:
        """Delete the passes made (in this renderer's context)."""
        made = [self._depth_pass, self._triangle_pass, *(self._surface_passes or {}).values()]
        if any(p is not None for p in made):
            self._renderer._platform.make_current()
        for made_pass in made:
            if made_pass is not None:
                made_pass.delete()
        self._depth_pass = self._triangle_pass = self._surface_passes = None
