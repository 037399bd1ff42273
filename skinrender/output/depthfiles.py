"""Depth and normals as the field's loaders read them (``--depth-format``,
``--normals-format``, see docs/datasets.md):

- depth ``png16``: 16-bit grey PNG in millimetres, ScanNet's and TUM's convention: the
  model's units taken as metres, round(depth x 1000); 0 where no surface is; a surface
  past 65.535 m is clipped to 65535, one nearer than 0.5 mm written as 1 (0 would read as
  no surface), each counted;
- depth ``exr``: a one-channel float32 OpenEXR file, channel ``Z``, ZIP compression,
  through the official ``openexr`` package (an extra: ``pip install skinrender[exr]``):
  the float32 depth bit for bit, 0 where no surface is;
- normals ``png16``: 16-bit RGB PNG, round((n + 1) / 2 x 65535) of each component of the
  camera-axes normal; where no surface is, n = 0, so 32768 in each.
"""

from __future__ import annotations

import os

import numpy as np

from .png16 import fill_outside, save_png16, surface_box
from .scratch import scratch

MM_PER_UNIT = 1000            # the model's units read as metres
MAX_MM = 65535
NORMAL_ZERO = 32768           # round(0.5 x 65535): the value of a 0 component
EXR_PACKAGE = "openexr"
EXR_INSTALL = "pip install skinrender[exr]"


def depth_millimetres(depth: np.ndarray) -> tuple[np.ndarray, int, dict]:
    """(H, W) float32 depth -> (the rows with a surface in millimetres, (B, W) big-endian
    uint16, this thread's scratch memory; the first such row; {"depth far": pixels
    clipped to 65535, "depth near": surface pixels nearer than 0.5 mm written as 1})."""
    height, width = depth.shape
    box = surface_box(depth > 0)
    if box is None:
        return np.empty((0, width), ">u2"), 0, {}
    top, bottom, left, right = box
    band = depth[top:bottom, left:right]
    surface = band > 0
    mm = scratch("depth mm", band.shape, np.float64)
    np.multiply(band, MM_PER_UNIT, out=mm, dtype=np.float64)
    np.rint(mm, out=mm)
    far = surface & (mm > MAX_MM)
    near = surface & (mm < 1)
    np.copyto(mm, 0, where=~surface)           # 0 where no surface (a NaN is none either)
    np.clip(mm, 0, MAX_MM, out=mm)
    mm[near] = 1
    pixels = scratch("depth pixels", (bottom - top, width), ">u2")
    fill_outside(pixels, left, right, 0)
    pixels[:, left:right] = mm
    return pixels, top, {"depth far": int(np.count_nonzero(far)),
                         "depth near": int(np.count_nonzero(near))}


def save_depth_png16(path: str | os.PathLike, depth: np.ndarray) -> dict:
    band, top, counts = depth_millimetres(depth)
    save_png16(path, band, depth.shape[0], top, 0)
    return counts


def exr_module():
    """The ``OpenEXR`` module, or an ImportError that says how to install it."""
    try:
        import OpenEXR
    except ImportError:
        raise ImportError(f"depth_format 'exr' needs the {EXR_PACKAGE} package "
                          f"({EXR_INSTALL})") from None
    return OpenEXR


def save_depth_exr(path: str | os.PathLike, depth: np.ndarray) -> dict:
    """Write (H, W) float32 depth as an OpenEXR file: one FLOAT channel Z,
    ZIP-compressed, 0 where no surface is."""
    exr = exr_module()
    header = {"compression": exr.ZIP_COMPRESSION, "type": exr.scanlineimage}
    try:
        with exr.File(header, {"Z": np.ascontiguousarray(depth, dtype=np.float32)},
                      num_threads=1) as file:
            file.write(os.fspath(path))
    except RuntimeError as e:
        # OpenEXR's file errors are RuntimeErrors quoting the (staged) path: an OSError
        # here, which the writer names at the final path.
        text = str(e).replace(f'"{os.fspath(path)}"', "the file").strip().rstrip(".")
        raise OSError(0, f"OpenEXR: {text}") from None
    return {}


def normals_band(normals: np.ndarray) -> tuple[np.ndarray, int]:
    """(H, W, 3) float32 normals -> (the rows with a surface, (B, W, 3) big-endian uint16
    round((n + 1) / 2 x 65535), this thread's scratch memory; the first such row). Other
    rows are all 32768."""
    width = normals.shape[1]
    # Component by component: a reduction over an axis of three is several times slower.
    box = surface_box((normals[..., 0] != 0) | (normals[..., 1] != 0) | (normals[..., 2] != 0))
    if box is None:
        return np.empty((0, width, 3), ">u2"), 0
    top, bottom, left, right = box
    band = normals[top:bottom, left:right]
    # In float64, where (n + 1) x 32767.5 is exact: float32 would round past half a step.
    scaled = scratch("normals scaled", band.shape, np.float64)
    np.add(band, 1, out=scaled, dtype=np.float64)
    scaled *= MAX_MM / 2
    np.rint(scaled, out=scaled)
    np.clip(scaled, 0, MAX_MM, out=scaled)
    pixels = scratch("normals pixels", (bottom - top, width, 3), ">u2")
    fill_outside(pixels, left, right, (NORMAL_ZERO,) * 3)
    pixels[:, left:right] = scaled
    return pixels, top


def save_normals_png16(path: str | os.PathLike, normals: np.ndarray) -> dict:
    band, top = normals_band(normals)
    save_png16(path, band, normals.shape[0], top, (NORMAL_ZERO,) * 3)
    return {}
