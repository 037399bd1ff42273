"""The camera: the homework's fixed (2, 1, 2) view or its orbit, at the distance that frames
the model."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

YFOV = np.radians(45.0)
VIEW_DIRECTION = np.array([2.0, 1.0, 2.0])   # from the model's centre towards the camera
FRAME_FILL = 0.9                              # the model spans at most this share of the frame
ORBIT_START = 0.2                             # the homework's orbit: eye angle 0.1·time + 0.2
ORBIT_RATE = 0.1


def look_at(eye: np.ndarray, target: np.ndarray, up=(0.0, 1.0, 0.0)) -> np.ndarray:
    """(4, 4) camera-to-world pose looking from eye at target (the camera looks down -z).

    eye, target, up: (3,), or (..., 3) broadcast together for (..., 4, 4) poses, one per
    eye (a scene camera's every frame at once). A single pose is computed exactly as it
    always was, bit for bit, so that renders keep their bytes.
    """
    eye, target, up = (np.asarray(a, dtype=np.float64) for a in (eye, target, up))
    back = eye - target
    back /= _length(back)
    right = np.cross(up, back)
    right /= _length(right)
    true_up = np.cross(back, right)
    pose = np.zeros(back.shape[:-1] + (4, 4))
    pose[..., 3, 3] = 1.0
    pose[..., :3, 0], pose[..., :3, 1], pose[..., :3, 2] = right, true_up, back
    pose[..., :3, 3] = eye
    return pose


def _length(vectors: np.ndarray) -> np.ndarray | float:
    """The length of a (3,) vector (np.linalg.norm's own sum, as look_at always took it),
    or (..., 1) lengths of (..., 3) vectors."""
    if vectors.ndim == 1:
        return np.linalg.norm(vectors)
    return np.linalg.norm(vectors, axis=-1, keepdims=True)


def fit_distance(points: np.ndarray, centre: np.ndarray, direction: np.ndarray,
                 aspect: float, yfov: float = YFOV, fill: float = FRAME_FILL) -> float:
    """The smallest camera distance from ``centre`` along ``direction`` that frames all points.

    points: (N, 3). Every point projects within ``fill`` of the half-width and half-height
    of a perspective view with vertical field of view ``yfov`` and width/height ``aspect``.
    """
    pose = look_at(centre + direction, centre)
    local = (points - centre) @ pose[:3, :3]         # camera axes: right, up, back
    tan_y = np.tan(yfov / 2) * fill
    tan_x = tan_y * aspect
    needed = np.maximum(np.abs(local[:, 0]) / tan_x, np.abs(local[:, 1]) / tan_y) + local[:, 2]
    extent = float(np.abs(local).max()) if len(local) else 0.0
    if not extent > 0:
        return 1.0             # a single point: any distance shows it
    return float(max(needed.max(), 1e-6 * extent))   # relative, so any scale frames


class CameraPath:
    """The camera for every frame: the fixed (2, 1, 2) view, or an orbit around y.

    centre: (3,) what it looks at; distance: how far away it stays; direction: None for
    the homework's view and orbit, else a (3,) unit direction from the centre to the
    camera (a view of ``--view``/``--views``), which the orbit turns about y from there.
    """

    def __init__(self, centre: np.ndarray, distance: float, orbit: bool = False,
                 direction: np.ndarray | None = None):
        self.centre = np.asarray(centre, dtype=np.float64)
        self.distance = float(distance)
        self.orbit = orbit
        self.direction = None if direction is None else np.asarray(direction, dtype=np.float64)

    @classmethod
    def framing(cls, points: np.ndarray, centre: np.ndarray, aspect: float,
                orbit: bool = False) -> "CameraPath":
        """Fit the distance so that points (N, 3) show whole from every view used."""
        if orbit:
            directions = [orbit_direction(orbit_angle(p))
                          for p in np.linspace(0, 2 * np.pi, 24, endpoint=False)]
        else:
            directions = [VIEW_DIRECTION]
        distance = max(fit_distance(points, centre, d / np.linalg.norm(d), aspect)
                       for d in directions)
        return cls(centre, distance, orbit)

    def pose(self, phase: float = 0.0) -> np.ndarray:
        """(4, 4) camera pose at walk phase ``phase`` (radians; one cycle is 2π)."""
        if self.direction is not None:
            direction = turned(self.direction, phase) if self.orbit else self.direction
        else:
            direction = orbit_direction(orbit_angle(phase)) if self.orbit else VIEW_DIRECTION
            direction = direction / np.linalg.norm(direction)
        return look_at(self.centre + self.distance * direction, self.centre)


def view_direction(azimuth: float, elevation: float) -> np.ndarray:
    """(3,) unit direction from the centre to the camera: ``azimuth`` degrees about y from
    +z (the front of a glTF model) towards +x, ``elevation`` degrees above the horizontal.
    The homework's (2, 1, 2) is azimuth 45°, elevation asin(1/3) = 19.47°."""
    a, e = np.radians(azimuth), np.radians(elevation)
    return np.array([np.sin(a) * np.cos(e), np.sin(e), np.cos(a) * np.cos(e)])


def turned(direction: np.ndarray, angle: float) -> np.ndarray:
    """(3,) ``direction`` turned by ``angle`` radians about y (+z towards +x); exactly
    itself at angle 0."""
    c, s = np.cos(angle), np.sin(angle)
    x, y, z = direction
    return np.array([x * c + z * s, y, z * c - x * s])


def views_around(direction: np.ndarray, count: int) -> list[np.ndarray]:
    """``count`` unit directions evenly around y, the first ``direction`` itself."""
    direction = np.asarray(direction, dtype=np.float64) / np.linalg.norm(direction)
    return [turned(direction, 2.0 * np.pi * i / count) for i in range(count)]


def orbit_angle(phase: float) -> float:
    """The orbit's eye angle at walk phase ``phase``: the homework's 0.1·time + 0.2.

    Time runs 1/ORBIT_RATE = 10 units per radian of phase, so one walk cycle (2π) is one
    revolution and a whole number of cycles loops seamlessly.
    """
    time = phase / ORBIT_RATE
    return ORBIT_RATE * time + ORBIT_START


def orbit_direction(angle: float) -> np.ndarray:
    """Horizontal circle around y, slightly above the centre; angle 0 matches (2, 1, 2)."""
    start = np.arctan2(VIEW_DIRECTION[0], VIEW_DIRECTION[2])
    return np.array([np.sin(start + angle), 0.35, np.cos(start + angle)])


CLIP_MARGIN = 0.01     # near and far sit this share of the depth range beyond the points
MAX_DEPTH_RATIO = 1e4  # far / near at most, for the depth buffer's precision


@dataclass(frozen=True)
class DrawFrame:
    """The coordinates the GPU draws one frame in, so that any scale or place renders alike.

    World points become (point - origin) / unit, in float64 before the float32 upload:
    origin is the eye, so a model far from the world's origin loses no precision, and
    unit is a power of two near the farthest point's depth, so the numbers the GPU sees
    are about 1 whatever the model's scale (and dividing by it rounds nothing).
    pose: (4, 4) the camera in these coordinates; near, far: the clip distances that
    hold the points, in these coordinates too.
    """

    origin: np.ndarray
    unit: float
    pose: np.ndarray
    near: float
    far: float

    @classmethod
    def fitted(cls, points: np.ndarray, pose: np.ndarray) -> "DrawFrame":
        """The frame for (N, 3) world points seen from a (4, 4) camera-to-world pose."""
        pose = np.asarray(pose, dtype=np.float64)
        points = np.asarray(points, dtype=np.float64)
        eye, back = pose[:3, 3], pose[:3, 2]          # the camera looks down -back
        depths = eye @ back - points @ back
        farthest = float(depths.max()) if len(depths) else 0.0
        if not (np.isfinite(farthest) and farthest > 0) and len(points):
            farthest = float(np.abs(points - eye).max())     # nothing in front
        unit = 2.0 ** np.round(np.log2(farthest)) if np.isfinite(farthest) and farthest > 0 \
            else 1.0
        local_pose = pose.copy()
        local_pose[:3, 3] = 0.0
        near, far = clip_distances(depths / unit)
        return cls(eye.copy(), float(unit), local_pose, near, far)

    def local(self, points: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """(N, 3) world points in this frame, subtracted in float64 and rounded once into
        ``out`` if given (float32 for the upload, say)."""
        out = np.subtract(np.asarray(points, dtype=np.float64), self.origin, out=out)
        out *= 1.0 / self.unit          # a power of two: exact
        return out


def clip_distances(depths: np.ndarray) -> tuple[float, float]:
    """Near and far planes around (N,) depths in front of the camera, with a margin.

    Points behind the camera (depth <= 0) are clipped by OpenGL anyway; near then stays
    at far / MAX_DEPTH_RATIO.
    """
    depths = depths[np.isfinite(depths)]
    if not len(depths) or depths.max() <= 0:
        return 1.0, 2.0        # nothing in front: any planes draw nothing
    nearest, farthest = float(depths.min()), float(depths.max())
    margin = CLIP_MARGIN * (farthest - nearest) + 1e-6 * farthest
    far = farthest + margin
    return max(nearest - margin, far / MAX_DEPTH_RATIO), far
