"""Optical flow as the field's loaders read it (``--flow-format``, see docs/datasets.md):

- KITTI's 16-bit PNG (``kitti``), as the KITTI devkit and RAFT's ``readFlowKITTI`` decode
  it: R = u x 64 + 2^15, G = v x 64 + 2^15, B = 1 where the flow is defined (a surface at
  the pixel, seen in the neighbour frame's camera), else 0 (and R = G = 2^15). A flow past
  what 16 bits hold (u x 64 rounded outside -32768..32767: below -512 px or past
  +511.98 px) is clipped to the limit and marked undefined (B = 0), and counted;
- Middlebury's ``.flo`` (``flo``, Sintel's), as RAFT's ``readFlow`` and torchvision read
  it: "PIEH", the width and the height as int32, then u, v interleaved as float32 row by
  row, little-endian; where the flow is undefined both are 1e10, Middlebury's unknown
  value (its readers treat |u| or |v| above 1e9 as unknown).

"Defined" is a surface at the pixel's centre (``covered``) whose point has a pixel in the
neighbour frame (the .npy's NaN, a point behind that camera, is undefined too).
"""

from __future__ import annotations

import os
import struct

import numpy as np

from .png16 import save_png16

KITTI_SCALE = 64              # 1/64 px steps
KITTI_ZERO = 1 << 15          # the value of no motion
KITTI_FILL = (KITTI_ZERO, KITTI_ZERO, 0)    # a pixel without a flow
FLO_MAGIC = b"PIEH"           # 202021.25 as a little-endian float32
FLO_UNKNOWN = np.float32(1e10)   # Middlebury's UNKNOWN_FLOW (readers: > 1e9 is unknown)


def defined(flow: np.ndarray, covered: np.ndarray) -> np.ndarray:
    """(H, W) bool: a surface at the pixel, and both components finite."""
    # Component by component: a reduction over an axis of two is several times slower.
    return covered & np.isfinite(flow[..., 0]) & np.isfinite(flow[..., 1])


def kitti_band(flow: np.ndarray, covered: np.ndarray) -> tuple[np.ndarray, int, int]:
    """(H, W, 2) float32 flow and (H, W) bool ``covered`` -> (the KITTI pixels of the rows
    that hold a surface, (B, W, 3) uint16 RGB; the first such row; how many defined
    pixels were clipped). Every other row is :data:`KITTI_FILL`."""
    rows = np.flatnonzero(covered.any(axis=1))
    if rows.size == 0:
        return np.empty((0, covered.shape[1], 3), ">u2"), 0, 0
    top, bottom = int(rows[0]), int(rows[-1]) + 1
    flow, covered = flow[top:bottom], covered[top:bottom]
    known = defined(flow, covered)
    pixels = np.empty(covered.shape + (3,), ">u2")        # PNG's byte order
    fits = known.copy()
    with np.errstate(invalid="ignore", over="ignore"):
        for c in (0, 1):
            steps = np.rint(flow[..., c] * np.float32(KITTI_SCALE))   # exact: a power of two
            fits &= (steps >= -KITTI_ZERO) & (steps <= KITTI_ZERO - 1)
            steps = np.where(known, steps, 0)
            np.clip(steps, -KITTI_ZERO, KITTI_ZERO - 1, out=steps)
            steps += KITTI_ZERO
            pixels[..., c] = steps
    pixels[..., 2] = fits
    return pixels, top, int(np.count_nonzero(known)) - int(np.count_nonzero(fits))


def save_kitti(path: str | os.PathLike, flow: np.ndarray, covered: np.ndarray) -> dict:
    """Write ``flow`` as a KITTI flow PNG; returns {"flow clipped": pixels}."""
    band, top, clipped = kitti_band(flow, covered)
    save_png16(path, band, covered.shape[0], top, KITTI_FILL)
    return {"flow clipped": clipped}


def flo_bytes(flow: np.ndarray, covered: np.ndarray) -> bytes:
    """(H, W, 2) float32 flow -> a .flo file's bytes, undefined pixels 1e10."""
    height, width = covered.shape
    values = np.where(defined(flow, covered)[..., None], flow, FLO_UNKNOWN).astype("<f4")
    return FLO_MAGIC + struct.pack("<ii", width, height) + values.tobytes()


def save_flo(path: str | os.PathLike, flow: np.ndarray, covered: np.ndarray) -> dict:
    """Write ``flow`` as a Middlebury .flo file."""
    with open(path, "wb") as f:
        f.write(flo_bytes(flow, covered))
    return {}
