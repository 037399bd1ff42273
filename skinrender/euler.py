"""Euler angles as BVH files hold them, to and from quaternions, batched.

A joint's rotation channels are applied in the order written: channels about axes a1, a2,
a3 with angles t1, t2, t3 are R = R_a1(t1) · R_a2(t2) · R_a3(t3) (intrinsic rotations, as
Blender's importer reads ``Zrotation Yrotation Xrotation`` as Rz · Ry · Rx). Angles are in
degrees; quaternions (w, x, y, z).
"""

from __future__ import annotations

import numpy as np

NO_AXIS = -1


def euler_to_quaternion(degrees: np.ndarray, axes) -> np.ndarray:
    """(..., 3) angles about ``axes`` (3 ints: 0 x, 1 y, 2 z, or NO_AXIS for a missing
    channel, which turns nothing), in that order -> (..., 4) the quaternions of
    R_a1 · R_a2 · R_a3."""
    half = np.radians(np.asarray(degrees, dtype=np.float64)) * 0.5
    q = None
    for slot, axis in enumerate(axes):
        if axis == NO_AXIS:
            continue
        c, s = np.cos(half[..., slot]), np.sin(half[..., slot])
        if q is None:           # the first turn alone: (c, s·e_axis)
            zero = np.zeros_like(c)
            q = (c,) + tuple(s if a == axis else zero for a in range(3))
        else:
            q = _times_axis(*q, c, s, int(axis))
    if q is None:
        q = (np.ones(half.shape[:-1]),) + (np.zeros(half.shape[:-1]),) * 3
    return np.stack(q, axis=-1)


def _times_axis(w, x, y, z, c, s, axis: int):
    """(w, x, y, z) · (c, s·e_axis): the Hamilton product with a turn about one axis,
    written out (v · e_axis and v × e_axis pick and swap components)."""
    if axis == 0:
        return w * c - x * s, x * c + w * s, y * c + z * s, z * c - y * s
    if axis == 1:
        return w * c - y * s, x * c - z * s, y * c + w * s, z * c + x * s
    return w * c - z * s, x * c + y * s, y * c - x * s, z * c + w * s


def continuous_signs(q: np.ndarray, axis: int = 0) -> np.ndarray:
    """(..., 4) quaternions with each one's sign chosen so that it lies in the hemisphere
    of the one before it along ``axis`` (q and -q are one rotation): interpolating the
    components, as engines such as Blender do, then takes the short way too."""
    q = np.moveaxis(np.array(q, dtype=np.float64), axis, 0)     # a copy, turned in place
    if len(q) < 2:
        return np.moveaxis(q, 0, axis)
    signs = np.ones(q.shape[:-1])
    signs[1:] = np.where(np.einsum("f...i,f...i->f...", q[1:], q[:-1]) < 0, -1.0, 1.0)
    q *= np.cumprod(signs, axis=0)[..., None]
    return np.moveaxis(q, 0, axis)


def matrix_to_euler_zyx(m: np.ndarray) -> np.ndarray:
    """(..., 3, 3) rotation matrices -> (..., 3) degrees (z, y, x) with R = Rz · Ry · Rx,
    y in [-90, 90]. At y = ±90 (gimbal lock) x is 0 and z carries the whole turn."""
    m = np.asarray(m, dtype=np.float64)
    sin_y = np.clip(-m[..., 2, 0], -1.0, 1.0)
    cos_y = np.hypot(m[..., 0, 0], m[..., 1, 0])
    locked = cos_y < 1e-12
    y = np.arctan2(sin_y, cos_y)
    z = np.where(locked, np.arctan2(-m[..., 0, 1], m[..., 1, 1]),
                 np.arctan2(m[..., 1, 0], m[..., 0, 0]))
    x = np.where(locked, 0.0, np.arctan2(m[..., 2, 1], m[..., 2, 2]))
    return np.degrees(np.stack([z, y, x], axis=-1))


def unwrap_degrees(angles: np.ndarray, axis: int = 0) -> np.ndarray:
    """Angles with whole turns added so that no step along ``axis`` exceeds 180 degrees
    (the same rotations; component-wise interpolation between them takes the short way)."""
    return np.unwrap(np.asarray(angles, dtype=np.float64), period=360.0, axis=axis)
