"""One object that computes a frame's ground truth from the renderer, for the frame loop
to call (the options choose the outputs): flow (:mod:`.flow`), normals (:mod:`.normals`)
and parts (:mod:`.parts`), all from one sampling of the triangle pass (:mod:`.surface`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .flow import flow_image
from .normals import normals_image
from .parts import PartLabels
from .surface import SurfaceTable, sample_surface

@dataclass(frozen=True)
class FrameTruth:
    """One frame's ground truth in one view; None for what was not asked for (the
    dataset writer, :mod:`..output.dataset`, saves each beside the frame)."""

    flow_forward: np.ndarray | None = None
    flow_backward: np.ndarray | None = None
    normals: np.ndarray | None = None
    parts: np.ndarray | None = None
    covered: np.ndarray | None = None     # (H, W) bool: where the surface pass saw the model


class GroundTruth:
    """The ground truth a run asks for, read from ``renderer`` after each frame's render.

    model: the Model the renderer draws (one DrawPart per MeshPart); flow, normals: whether
    to compute them; parts: the PartLabels to draw (:func:`.parts.default_parts`,
    :func:`.parts.mapped_parts`), or None; covered: also where the model is seen (the
    triangle pass's pixels; a flow file that marks its defined pixels needs them).
    """

    def __init__(self, model, renderer, *, flow: bool = False, normals: bool = False,
                 parts: PartLabels | None = None, covered: bool = False):
        self.renderer = renderer
        self.covered = covered
        self.table = SurfaceTable.of(renderer.parts, model)
        self.flow, self.normals, self.parts = flow, normals, parts
        if parts is not None and len(parts.triangle_part) != len(self.table.faces):
            raise ValueError("the part labels are of another model")

    @property
    def wanted(self) -> bool:
        return self.flow or self.normals or self.parts is not None

    def compute(self, posed, camera_pose: np.ndarray, previous=None, following=None) -> FrameTruth:
        """The frame just rendered (``posed``, seen from ``camera_pose``); with flow,
        ``previous`` and ``following`` are the neighbour frames of the same view, each
        (PosedParts, (4, 4) camera pose) (:class:`.flow.PoseWindow` gives them). Computed
        on the GPU, where the rasterizer interpolates the surface
        (``Renderer.surface``); :meth:`exact` computes the same in float64 on the CPU."""
        return self.finish(self.start(posed, previous, following))

    def start(self, posed, previous=None, following=None):
        """:meth:`compute`'s pass drawn, not read (``Renderer.surface_start``): called after
        the frame's upload and before its draw, the rasterizer draws it while the colour
        pass is set up. Returns what :meth:`finish` takes."""
        if not self.wanted:
            return None
        if self.flow and (previous is None or following is None):
            raise ValueError("flow needs the previous and the following frame")
        return self.renderer.surface_start(posed, previous if self.flow else None,
                                           following if self.flow else None,
                                           normals=self.normals,
                                           triangles=self.parts is not None,
                                           covered=self.covered)

    def finish(self, started) -> FrameTruth:
        """The frame's ground truth, read from the pass :meth:`start` drew."""
        if started is None:
            return FrameTruth()
        read = self.renderer.surface_finish(started)
        return FrameTruth(
            flow_forward=read.get("forward"), flow_backward=read.get("backward"),
            normals=read.get("normals"),
            parts=None if self.parts is None else self.parts.of_triangles(read["triangles"]),
            covered=read.get("covered"))

    def exact(self, posed, camera_pose: np.ndarray, previous=None, following=None) -> FrameTruth:
        """What :meth:`compute` gives, computed on the CPU in float64 from the triangle
        pass and the ray through each pixel's centre (:mod:`.surface`): the reference the
        GPU's is checked against."""
        if not self.wanted:
            return FrameTruth()
        ids = self.renderer.triangles()
        samples = sample_surface(ids, self.table, posed, camera_pose)
        forward = backward = None
        if self.flow:
            if previous is None or following is None:
                raise ValueError("flow needs the previous and the following frame")
            forward = flow_image(samples, *following)
            backward = flow_image(samples, *previous)
        return FrameTruth(
            flow_forward=forward, flow_backward=backward,
            normals=normals_image(samples, self.table, posed) if self.normals else None,
            parts=self.parts.image(samples) if self.parts is not None else None,
            covered=ids > 0 if self.covered else None)
