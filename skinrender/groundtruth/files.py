"""What a dataset writes for the ground truth, and one object that computes it per frame,
for the frame loop and the dataset writer to call (the options choose the outputs).

Beside each ``frame_K.png``: ``frame_K_flow_forward.npy`` and ``frame_K_flow_backward.npy``
(H, W, 2) float32, ``frame_K_normals.npy`` (H, W, 3) float32, ``frame_K_parts.png``
(8- or 16-bit grey); the definitions are in :mod:`.flow`, :mod:`.normals` and
:mod:`.parts`.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from .flow import flow_image
from .normals import normals_image
from .parts import PartLabels, write_labels
from .surface import SurfaceTable, sample_surface

FLOW_FORWARD_SUFFIX = "_flow_forward.npy"
FLOW_BACKWARD_SUFFIX = "_flow_backward.npy"
NORMALS_SUFFIX = "_normals.npy"
PARTS_SUFFIX = "_parts.png"


def write_array(path: str | os.PathLike, array: np.ndarray) -> None:
    """Save a float32 array as .npy (numpy.load reads it)."""
    with open(path, "wb") as f:
        np.save(f, np.ascontiguousarray(array, dtype=np.float32))


@dataclass(frozen=True)
class FrameTruth:
    """One frame's ground truth in one view; None for what was not asked for."""

    flow_forward: np.ndarray | None = None
    flow_backward: np.ndarray | None = None
    normals: np.ndarray | None = None
    parts: np.ndarray | None = None

    def write(self, stem: str | os.PathLike) -> list[str]:
        """Save what is here beside ``stem`` (``.../frame_0003``): the paths written."""
        stem = os.fspath(stem)
        written = []
        for array, suffix in ((self.flow_forward, FLOW_FORWARD_SUFFIX),
                              (self.flow_backward, FLOW_BACKWARD_SUFFIX),
                              (self.normals, NORMALS_SUFFIX)):
            if array is not None:
                write_array(stem + suffix, array)
                written.append(stem + suffix)
        if self.parts is not None:
            write_labels(stem + PARTS_SUFFIX, self.parts)
            written.append(stem + PARTS_SUFFIX)
        return written


class GroundTruth:
    """The ground truth a run asks for, read from ``renderer`` after each frame's render.

    model: the Model the renderer draws (one DrawPart per MeshPart); flow, normals: whether
    to compute them; parts: the PartLabels to draw (:func:`.parts.default_parts`,
    :func:`.parts.mapped_parts`), or None.
    """

    def __init__(self, model, renderer, *, flow: bool = False, normals: bool = False,
                 parts: PartLabels | None = None):
        self.renderer = renderer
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
        (PosedParts, (4, 4) camera pose) (:class:`.flow.PoseWindow` gives them)."""
        if not self.wanted:
            return FrameTruth()
        samples = sample_surface(self.renderer.triangles(), self.table, posed, camera_pose)
        forward = backward = None
        if self.flow:
            if previous is None or following is None:
                raise ValueError("flow needs the previous and the following frame")
            forward = flow_image(samples, *following)
            backward = flow_image(samples, *previous)
        return FrameTruth(
            flow_forward=forward, flow_backward=backward,
            normals=normals_image(samples, self.table, posed) if self.normals else None,
            parts=self.parts.image(samples) if self.parts is not None else None)
