"""A scene's camera for every frame of a shot: fixed, orbiting, following a character or
along keyframes, as eyes, targets and fields of view (a :class:`CameraTrack`), and as
camera-to-world matrices for the renderer.

The conventions are the renderer's (skinrender/rendering/camera.py): y up, metres, the
camera looks down its -z with its y up (OpenGL), the vertical field of view in degrees.
Angles about y turn +z towards +x (right-handed about +y: anticlockwise seen from above),
as the scene file's headings do.

    spec = {"type": "path", "keys": [{"time": 0, "eye": [0, 1.6, 5], "target": [0, 1, 0]},
                                     {"time": 2, "eye": [4, 2, 3], "target": [0, 1, 0]}]}
    check_camera(spec)
    track = camera_path(spec, np.arange(60) / 30)
    poses = camera_matrices(track)          # (60, 4, 4)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from skinrender.rendering.camera import look_at

from .camera_checks import DEFAULTS, VERTICAL, SceneValueError, check_camera, pointer
from .camera_curves import hermite, smoothed, soft_limit

__all__ = ["SceneValueError", "check_camera", "CameraTrack", "camera_path", "camera_matrices",
           "DEFAULTS"]

UP = (0.0, 1.0, 0.0)
THIRD = 1 / 3          # the middle third of the frame: |x|, |y| within a third of the half-size
VIEW_MARGIN = 0.9      # the follow camera's hips stay within this share of the middle third


@dataclass(frozen=True)
class CameraTrack:
    """The camera at each of F frames.

    eye: (F, 3) where it is; target: (F, 3) the point at the centre of the picture;
    fov_y: (F,) vertical field of view, degrees; up: (3,) the world's up (y).
    """

    eye: np.ndarray
    target: np.ndarray
    fov_y: np.ndarray
    up: np.ndarray


def camera_path(spec: dict, times: np.ndarray, hips: np.ndarray | None = None,
                aspect: float = 4 / 3, where: str = "/camera") -> CameraTrack:
    """The camera of a checked camera object (:func:`check_camera`) at (F,) scene times
    (seconds, any start, increasing for follow).

    hips: (F, 3) the followed character's hips at those times (a follow camera needs
    them; the others ignore them); aspect: the picture's width / height, which the follow
    camera keeps the hips in the middle third of. Raises SceneValueError at ``where``
    when a path's interpolated camera looks at its own eye or straight up or down.
    """
    times = np.asarray(times, dtype=np.float64)
    if times.ndim != 1 or not np.isfinite(times).all():
        raise ValueError(f"times must be (F,) finite seconds, not shape {times.shape}")
    if not (np.isfinite(aspect) and aspect > 0):
        raise ValueError(f"aspect must be a width / height > 0, not {aspect!r}")
    camera_type = spec["type"]
    fov = float(spec.get("fov", DEFAULTS["fov"]))
    if camera_type == "fixed":
        eye, target = fixed(spec["eye"], len(times)), fixed(spec["target"], len(times))
    elif camera_type == "orbit":
        eye, target = orbit(spec, times)
    elif camera_type == "follow":
        eye, target = follow(spec, times, hips, aspect)
    elif camera_type == "path":
        return along_keys(spec, times, where)
    else:
        raise ValueError(f"unknown camera type {camera_type!r}: check_camera first")
    return CameraTrack(eye, target, np.full(len(times), fov), np.array(UP))


def camera_matrices(track: CameraTrack) -> np.ndarray:
    """(F, 4, 4) camera-to-world poses of a track: the camera at the eye looking down its
    -z at the target, its y towards the world's up (look_at's, batched)."""
    return look_at(track.eye, track.target, track.up)


def fixed(point, frames: int) -> np.ndarray:
    """(F, 3) one point at every frame."""
    return np.broadcast_to(np.asarray(point, dtype=np.float64), (frames, 3)).copy()


def orbit(spec: dict, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(F, 3) eyes and targets circling the centre: eye = centre + (r sin θ, height,
    r cos θ), θ = radians(degrees_per_second · t). At t = 0 the eye is on the centre's +z
    side (in front of a character at heading 0), turning towards +x for a positive rate
    (anticlockwise seen from above); one turn takes 360 / |rate| seconds."""
    centre = np.asarray(spec["centre"], dtype=np.float64)
    radius = float(spec["radius"])
    height = float(spec.get("height", DEFAULTS["height"]))
    theta = np.radians(float(spec.get("degrees_per_second", DEFAULTS["degrees_per_second"]))
                       * times)                                            # (F,)
    ring = np.stack([radius * np.sin(theta), np.full_like(theta, height),
                     radius * np.cos(theta)], axis=-1)                     # (F, 3)
    return centre + ring, fixed(centre, len(times))


def follow(spec: dict, times: np.ndarray, hips: np.ndarray | None,
           aspect: float) -> tuple[np.ndarray, np.ndarray]:
    """(F, 3) eyes and targets following the hips: the target is the hips smoothed
    (exponentially, time constant ``smoothing`` s, causal), then held where the hips
    show within the middle third of the picture (:func:`kept_in_view`), and the eye is
    the target plus ``offset``."""
    if hips is None:
        raise ValueError("a follow camera needs the followed character's hips")
    hips = np.asarray(hips, dtype=np.float64)
    if hips.shape != (len(times), 3) or not np.isfinite(hips).all():
        raise ValueError(f"hips must be ({len(times)}, 3) finite positions, not {hips.shape}")
    if len(times) > 1 and not (np.diff(times) >= 0).all():
        raise ValueError("a follow camera's times must not decrease")
    offset = np.asarray(spec.get("offset", DEFAULTS["offset"]), dtype=np.float64)
    fov = float(spec.get("fov", DEFAULTS["fov"]))
    target = smoothed(times, hips, float(spec.get("smoothing", DEFAULTS["smoothing"])))
    target = kept_in_view(target, hips, offset, fov, aspect)
    return target + offset, target


def kept_in_view(target: np.ndarray, hips: np.ndarray, offset: np.ndarray, fov: float,
                 aspect: float) -> np.ndarray:
    """(F, 3) targets moved so that the (F, 3) hips show within VIEW_MARGIN of the
    middle third of the picture, seen from target + offset with vertical field of view
    ``fov`` degrees and width / height ``aspect``.

    The camera turns with nothing (its eye - target is the offset), so its axes are one
    rotation for all frames. In them the hips sit at e = hips - target: across e_x, up
    e_y and towards the camera e_z, at depth D - e_z (D = |offset|), and show at
    e_x / ((D - e_z) tan(fov_x / 2)) across and e_y / ((D - e_z) tan(fov / 2)) up.
    e_z is softly kept within D / 2 (the hips never come nearer than half the distance,
    nor go farther than one and a half), then both picture coordinates softly within
    the limit, and the target moved by what changed: a walk the smoothing trails
    behind stays in the middle third, a small lag is kept as it is.
    """
    axes = look_at(offset, np.zeros(3))[:3, :3]              # (3, 3) right, up, back
    distance = float(np.linalg.norm(offset))
    lag = (hips - target) @ axes                             # (F, 3) e in camera axes
    depth = distance - soft_limit(lag[:, 2], 0.5 * distance)             # (F,) D - e_z
    tan_y = np.tan(np.radians(fov) / 2)
    limit = VIEW_MARGIN * THIRD
    across = soft_limit(lag[:, 0] / (depth * tan_y * aspect), limit) * depth * tan_y * aspect
    up = soft_limit(lag[:, 1] / (depth * tan_y), limit) * depth * tan_y
    kept = np.stack([across, up, distance - depth], axis=-1)             # (F, 3)
    return hips - kept @ axes.T


def along_keys(spec: dict, times: np.ndarray, where: str) -> CameraTrack:
    """The path camera: eye, target and fov each a monotone cubic Hermite curve through
    the keys (exactly each key at its time, C1, holding the first key before it and the
    last after it); a key without a fov takes the path's (40° by default)."""
    keys = spec["keys"]
    fov = float(spec.get("fov", DEFAULTS["fov"]))
    key_times = np.array([float(k["time"]) for k in keys])                     # (K,)
    values = np.array([[*k["eye"], *k["target"], k.get("fov", fov)] for k in keys],
                      dtype=np.float64)                                        # (K, 7)
    curve = hermite(key_times, values, times)                                  # (F, 7)
    eye, target, fov_y = curve[:, :3], curve[:, 3:6], curve[:, 6]
    check_views(eye, target, times, pointer(where, "keys"))
    return CameraTrack(eye, target, fov_y, np.array(UP))


def check_views(eye: np.ndarray, target: np.ndarray, times: np.ndarray, where: str) -> None:
    """Raise SceneValueError when some frame's camera looks at its own eye or along y."""
    direction = eye - target                                                   # (F, 3)
    across = np.hypot(direction[:, 0], direction[:, 2])
    bad = across <= VERTICAL * np.linalg.norm(direction, axis=-1)
    if bad.any():
        raise SceneValueError(where, f"at {times[bad.argmax()]:g} s between the keys the "
                              "camera looks straight up or down or at its own eye")
