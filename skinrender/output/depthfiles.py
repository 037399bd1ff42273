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

from .png16 import save_png16

MM_PER_UNIT = 1000            # the model's units read as metres
MAX_MM = 65535
NORMAL_ZERO = 32768           # round(0.5 x 65535): the value of a 0 component
EXR_PACKAGE = "openexr"
EXR_INSTALL = "pip install skinrender[exr]"


def surface_rows(present: np.ndarray) -> tuple[int, int]:
    """The first and past-the-last row in which ``present`` (H, W) has a pixel."""
    rows = np.flatnonzero(present.any(axis=1))
    return (0, 0) if rows.size == 0 else (int(rows[0]), int(rows[-1]) + 1)


def depth_millimetres(depth: np.ndarray) -> tuple[np.ndarray, int, dict]:
    """(H, W) float32 depth -> (the rows with a surface in millimetres, (B, W) uint16;
    the first such row; {"depth far": pixels clipped to 65535, "depth near": surface
    pixels nearer than 0.5 mm written as 1})."""
    top, bottom = surface_rows(depth > 0)
    band = depth[top:bottom]
    surface = band > 0
    mm = np.rint(band.astype(np.float64) * MM_PER_UNIT)
    far = surface & (mm > MAX_MM)
    near = surface & (mm < 1)
    mm[~surface] = 0
    np.clip(mm, 0, MAX_MM, out=mm)
    mm[near] = 1
    return mm.astype(">u2"), top, {"depth far": int(np.count_nonzero(far)),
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
    """(H, W, 3) float32 normals -> (the rows with a surface, (B, W, 3) uint16
    round((n + 1) / 2 x 65535); the first such row). Other rows are all 32768."""
    # Component by component: a reduction over an axis of three is several times slower.
    top, bottom = surface_rows((normals[..., 0] != 0) | (normals[..., 1] != 0)
                               | (normals[..., 2] != 0))
    band = normals[top:bottom].astype(np.float64)     # float32 would round past half a step
    scaled = np.rint((band + 1) * (MAX_MM / 2))
    np.clip(scaled, 0, MAX_MM, out=scaled)
    return scaled.astype(">u2"), top


def save_normals_png16(path: str | os.PathLike, normals: np.ndarray) -> dict:
    band, top = normals_band(normals)
    save_png16(path, band, normals.shape[0], top, (NORMAL_ZERO,) * 3)
    return {}
