"""Surface normals at each pixel: the shading normal the frame was lit with, in the
annotations' OpenCV camera coordinates, turned towards the camera.

pyrender's vertex shader normalizes each vertex normal, the rasterizer interpolates them
perspective-correctly (by the surface point's own barycentric coordinates) and the
fragment shader normalizes the result: so the normal here is the posed vertex normals
weighted by :class:`.surface.SurfaceSamples` weights and normalized (a flat part's face
normal as it is). pyrender lights a back face seen through a double-sided material with
its normal as given, pointing away; here every normal is turned to face the camera:
n · d <= 0 for the ray d from the eye through the pixel. Where the interpolated normal
vanishes (opposed vertex normals) the triangle's geometric normal stands in.
"""

from __future__ import annotations

import numpy as np

from .surface import SurfaceSamples, SurfaceTable


def surface_normals(samples: SurfaceSamples, table: SurfaceTable, posed) -> np.ndarray:
    """(P, 3) float64 unit normals at the samples, camera coordinates, facing the camera."""
    # The normals in the camera's axes (fewer than the corners that share them), then per
    # triangle seen; the blend at each pixel comes out times n · d, which the
    # normalization and the turn towards the camera divide out together.
    turned = table.normals(posed) @ samples.world_to_camera[:3, :3].T
    corners = turned.take(table.normal_faces.take(samples.used, axis=0), axis=0)  # (U, 3, 3)
    normals = samples.through(samples.corner_matrix(corners))
    length = np.sqrt(np.einsum("pk,pk->p", normals, normals))
    vanished = ~(length > 1e-12)
    if vanished.any():
        normals[vanished] = samples.face_normals[vanished]
        length[vanished] = np.sqrt(np.einsum("pk,pk->p", normals[vanished], normals[vanished]))
    away = np.einsum("pk,pk->p", normals, samples.rays) > 0
    scale = np.where(away, -1.0, 1.0) / np.where(length > 0, length, 1.0)
    normals *= scale[:, None]
    return normals


def normals_image(samples: SurfaceSamples, table: SurfaceTable, posed) -> np.ndarray:
    """(H, W, 3) float32: :func:`surface_normals` at each covered pixel, 0 elsewhere."""
    return samples.image(surface_normals(samples, table, posed))
