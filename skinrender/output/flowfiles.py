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

from .png16 import fill_outside, save_png16, surface_box
from .scratch import scratch

KITTI_SCALE = 64              # 1/64 px steps
KITTI_ZERO = 1 << 15          # the value of no motion
KITTI_FILL = (KITTI_ZERO, KITTI_ZERO, 0)    # a pixel without a flow
FLO_MAGIC = b"PIEH"           # 202021.25 as a little-endian float32
FLO_UNKNOWN = np.float32(1e10)   # Middlebury's UNKNOWN_FLOW (readers: > 1e9 is unknown)


BOTH_FINITE = np.uint16(0x0101)    # two True bytes, in either byte order

# A KITTI pixel as PNG stores it: R and G (big-endian, one 32-bit word), then B.
PIXEL = np.dtype([("rg", ">u4"), ("b", ">u2")])


def defined(flow: np.ndarray, covered: np.ndarray) -> np.ndarray:
    """(H, W) bool: a surface at the pixel, and both components finite."""
    # Component by component: a reduction over an axis of two is several times slower.
    return covered & np.isfinite(flow[..., 0]) & np.isfinite(flow[..., 1])


def kitti_band(flow: np.ndarray, covered: np.ndarray) -> tuple[np.ndarray, int, int]:
    """(H, W, 2) float32 flow and (H, W) bool ``covered`` -> (the KITTI pixels of the rows
    that hold a surface, (B, W, 3) big-endian uint16 RGB; the first such row; how many
    defined pixels were clipped). Every other row is :data:`KITTI_FILL`. The pixels are
    this thread's scratch memory (:mod:`.scratch`): valid until its next call."""
    width = covered.shape[1]
    box = surface_box(covered)
    if box is None:
        return np.empty((0, width, 3), ">u2"), 0, 0
    top, bottom, left, right = box
    flow, covered = flow[top:bottom, left:right], covered[top:bottom, left:right]
    steps = scratch("kitti steps", flow.shape, np.float32)
    with np.errstate(invalid="ignore", over="ignore"):
        np.multiply(flow, np.float32(KITTI_SCALE), out=steps)     # exact: a power of two
        np.rint(steps, out=steps)
    # Defined: covered, and both components finite; the pair's two flags read as one
    # 16-bit word (faster than a component at a time).
    finite = scratch("kitti finite", steps.shape, bool)
    np.isfinite(flow, out=finite)
    known = scratch("kitti known", covered.shape, bool)
    np.equal(finite.view(np.uint16)[..., 0], BOTH_FINITE, out=known)
    np.logical_and(known, covered, out=known)        # covered may be any array of truth
    # Both components of an undefined pixel to +0.0 at once (its bits are all zero).
    both = steps.view(np.uint64)[..., 0]
    np.multiply(both, known, out=both)
    fits = known
    if steps.min() < -KITTI_ZERO or steps.max() > KITTI_ZERO - 1:
        u, v = steps[..., 0], steps[..., 1]
        fits = known & (u >= -KITTI_ZERO) & (u <= KITTI_ZERO - 1) \
            & (v >= -KITTI_ZERO) & (v <= KITTI_ZERO - 1)
        np.clip(steps, -KITTI_ZERO, KITTI_ZERO - 1, out=steps)
    steps += np.float32(KITTI_ZERO)
    rg = scratch("kitti rg", steps.shape, ">u2")
    rg[...] = steps
    pixels = scratch("kitti pixels", (bottom - top, width), PIXEL)
    fill_outside(pixels.view(">u2").reshape(bottom - top, width, 3), left, right, KITTI_FILL)
    pixels["rg"][:, left:right] = rg.view(">u4")[..., 0]
    pixels["b"][:, left:right] = fits
    clipped = int(np.count_nonzero(known)) - int(np.count_nonzero(fits))
    return pixels.view(">u2").reshape(bottom - top, width, 3), top, clipped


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
