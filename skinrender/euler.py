"""Euler angles as BVH files hold them, to and from quaternions, batched.

A joint's rotation channels are applied in the order written: channels about axes a1, a2,
a3 with angles t1, t2, t3 are R = R_a1(t1) · R_a2(t2) · R_a3(t3) (intrinsic rotations, as
Blender's importer reads ``Zrotation Yrotation Xrotation`` as Rz · Ry · Rx). Angles are in
degrees; quaternions (w, x, y, z).
"""

from __future__ import annotations

import numpy as np

from .quaternions import quaternion_multiply

NO_AXIS = -1


def euler_to_quaternion(degrees: np.ndarray, axes: np.ndarray) -> np.ndarray:
    """(..., J, 3) angles and (J, 3) axes (0 x, 1 y, 2 z, or NO_AXIS for a missing
    channel, which turns nothing) -> (..., J, 4) the quaternions of R_a1 · R_a2 · R_a3."""
    axes = np.asarray(axes, dtype=np.int64)
    half = np.radians(np.asarray(degrees, dtype=np.float64)) * 0.5
    half = np.where(axes >= 0, half, 0.0)
    factors = np.zeros(half.shape + (4,))
    factors[..., 0] = np.cos(half)
    one_hot = np.zeros(axes.shape + (3,))
    np.put_along_axis(one_hot, np.maximum(axes, 0)[..., None], 1.0, axis=-1)
    factors[..., 1:] = np.sin(half)[..., None] * one_hot
    q = quaternion_multiply(factors[..., 0, :], factors[..., 1, :])
    return quaternion_multiply(q, factors[..., 2, :])


def continuous_signs(q: np.ndarray, axis: int = 0) -> np.ndarray:
    """(..., 4) quaternions with each one's sign chosen so that it lies in the hemisphere
    of the one before it along ``axis`` (q and -q are one rotation): interpolating the
    components, as engines such as Blender do, then takes the short way too."""
    q = np.moveaxis(np.asarray(q, dtype=np.float64), axis, 0)
    if len(q) < 2:
        return np.moveaxis(q.copy(), 0, axis)
    dots = np.einsum("f...i,f...i->f...", q[1:], q[:-1])
    flips = np.concatenate([np.ones((1,) + dots.shape[1:]), np.where(dots < 0, -1.0, 1.0)])
    signs = np.cumprod(flips, axis=0)
    return np.moveaxis(q * signs[..., None], 0, axis)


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
