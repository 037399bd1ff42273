"""A rendered view's camera and joints in the OpenCV convention, as the dataset's
annotations give them: x right, y down, z forward (into the picture); pixel (0, 0) is the
top-left corner of the image, so the centre of the pixel in row i and column j is at
(j + 0.5, i + 0.5).

The renderer's cameras look down -z with y up (OpenGL); world_to_camera turns that round
(y and z negated), and the intrinsics are those of its perspective projection: square
pixels, the principal point at the image's centre.
"""

from __future__ import annotations

import numpy as np

from .rendering.camera import YFOV

CV_FROM_GL = np.diag([1.0, -1.0, -1.0, 1.0])
# A joint still counts as visible this share of its depth behind the nearest back-facing
# surface at its pixel: that surface is sampled at the pixel's centre, the joint anywhere
# in the pixel, and a slanted surface's depth changes across it.
VISIBLE_TOLERANCE = 0.01


def intrinsics(size: tuple[int, int], yfov: float = YFOV) -> tuple[float, float, float, float]:
    """(fx, fy, cx, cy) in pixels for an image of ``size`` (width, height) and vertical
    field of view ``yfov`` (radians)."""
    width, height = size
    focal = height / (2.0 * np.tan(yfov / 2.0))
    return focal, focal, width / 2.0, height / 2.0


def world_to_camera(camera_pose: np.ndarray) -> np.ndarray:
    """(4, 4) OpenCV world-to-camera matrix of a (4, 4) camera-to-world pose that looks
    down -z with y up (inverted exactly as a rotation and a translation)."""
    pose = np.asarray(camera_pose, dtype=np.float64)
    inverse = np.eye(4)
    inverse[:3, :3] = pose[:3, :3].T
    inverse[:3, 3] = -pose[:3, :3].T @ pose[:3, 3]
    return CV_FROM_GL @ inverse


def to_camera(points: np.ndarray, world_to_cam: np.ndarray) -> np.ndarray:
    """(N, 3) world points -> (N, 3) camera coordinates (z: the camera-plane distance)."""
    return np.asarray(points, dtype=np.float64) @ world_to_cam[:3, :3].T + world_to_cam[:3, 3]


def project(camera_points: np.ndarray, size: tuple[int, int], yfov: float = YFOV) -> np.ndarray:
    """(N, 3) camera coordinates -> (N, 2) pixel coordinates (u, v); NaN for points not
    in front of the camera (z <= 0)."""
    fx, fy, cx, cy = intrinsics(size, yfov)
    z = camera_points[:, 2]
    in_front = z > 0
    safe = np.where(in_front, z, 1.0)
    pixels = np.stack([fx * camera_points[:, 0] / safe + cx,
                       fy * camera_points[:, 1] / safe + cy], axis=-1)
    pixels[~in_front] = np.nan
    return pixels


def joints_visible(camera_points: np.ndarray, back_depth: np.ndarray,
                   tolerance: float = VISIBLE_TOLERANCE, yfov: float = YFOV) -> np.ndarray:
    """(J,) bool: is each joint ((J, 3) camera coordinates) seen in the image?

    A joint sits inside its body part, behind the surface the camera sees. Along the ray
    through it, a closed surface is entered at a front face and left at a back face, so
    the joint is in the first part the ray enters (not hidden by another) exactly when
    the nearest back-facing surface at its pixel (``back_depth``, (H, W) camera-plane
    distances, 0 where none) is no nearer than the joint, less ``tolerance`` of its depth.
    A joint outside the image or behind the camera is not visible. ``yfov``: the
    camera's vertical field of view (radians).
    """
    inside, behind = depth_at_points(camera_points, back_depth, yfov)
    z = camera_points[:, 2]
    return inside & ((behind == 0) | (behind >= (1.0 - tolerance) * z))


def hidden_in_front(camera_points: np.ndarray, front_depth: np.ndarray,
                    tolerance: float = VISIBLE_TOLERANCE, yfov: float = YFOV) -> np.ndarray:
    """(J,) bool: is a surface of ``front_depth`` ((H, W) camera-plane distances of
    what could hide the joints, say a scene's set, 0 where none) in front of each joint
    ((J, 3) camera coordinates) at its pixel, by more than ``tolerance`` of its depth?"""
    inside, front = depth_at_points(camera_points, front_depth, yfov)
    return inside & (front > 0) & (front < (1.0 - tolerance) * camera_points[:, 2])


def depth_at_points(camera_points: np.ndarray, depth: np.ndarray, yfov: float = YFOV):
    """((J,) bool whether each point projects into the (H, W) image, (J,) the depth
    image at its pixel, 0 outside)."""
    height, width = depth.shape
    pixels = project(camera_points, (width, height), yfov)
    inside = np.isfinite(pixels).all(axis=1)
    inside[inside] = ((pixels[inside] >= 0) & (pixels[inside] < (width, height))).all(axis=1)
    columns = np.where(inside, np.floor(np.nan_to_num(pixels[:, 0])), 0).astype(np.int64)
    rows = np.where(inside, np.floor(np.nan_to_num(pixels[:, 1])), 0).astype(np.int64)
    return inside, np.where(inside, depth[rows, columns], 0.0)


def drawn_bounds(parts, drawn: list[np.ndarray]) -> np.ndarray:
    """(2, 3) the min and max corner of the posed parts' drawn vertices (``drawn``: per
    part, the vertex indices some face uses)."""
    points = np.concatenate([p.vertices[d] for p, d in zip(parts, drawn)])
    return np.stack([points.min(axis=0), points.max(axis=0)])
