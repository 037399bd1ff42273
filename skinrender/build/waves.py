"""Looping keyframe channels from sums of sines, with their exact derivatives.

A clip of length T is built from :class:`Wave` terms a · sin(2π n t / T + p) (n whole, so
every term loops). Keys sit at t_k = k T / K for k = 0..K, and the last key's values are
the first's (computed at k mod K, so they are equal bit for bit and the clip loops without
a seam). CUBICSPLINE tangents are the exact time derivatives, in units per second as glTF
stores them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..animation import Channel
from ..quaternions import quaternion_multiply


@dataclass(frozen=True)
class Wave:
    """Σ amplitude · sin(2π · harmonic · t / T + phase) over its terms, plus ``offset``."""

    terms: tuple[tuple[float, int, float], ...] = ()
    offset: float = 0.0

    def at(self, t: np.ndarray, period: float) -> tuple[np.ndarray, np.ndarray]:
        """(K,) values and (K,) time derivatives at times t (K,)."""
        value = np.full(len(t), self.offset, dtype=np.float64)
        slope = np.zeros(len(t))
        for amplitude, harmonic, phase in self.terms:
            omega = 2.0 * np.pi * harmonic / period
            value += amplitude * np.sin(omega * t + phase)
            slope += amplitude * omega * np.cos(omega * t + phase)
        return value, slope


def wave(*terms: tuple[float, int, float], offset: float = 0.0) -> Wave:
    return Wave(tuple(terms), offset)


def key_times(period: float, keys: int) -> tuple[np.ndarray, np.ndarray]:
    """(K+1,) key times 0..T, and (K+1,) the times their values are computed at (the last
    one is 0 again)."""
    k = np.arange(keys + 1)
    return k * (period / keys), (k % keys) * (period / keys)


def rotation_keys(factors, t: np.ndarray, period: float) -> tuple[np.ndarray, np.ndarray]:
    """Quaternions q(t) = q_1(t) q_2(t) ..., each factor (axis (3,), Wave of its angle).

    Returns (K, 4) values and (K, 4) derivatives, both w, x, y, z (skinrender's order).
    """
    value = np.tile([1.0, 0.0, 0.0, 0.0], (len(t), 1))
    slope = np.zeros((len(t), 4))
    for axis, angle_wave in factors:
        axis = np.asarray(axis, dtype=np.float64) / np.linalg.norm(axis)
        angle, rate = angle_wave.at(t, period)
        half = 0.5 * angle
        q = np.concatenate([np.cos(half)[:, None], np.sin(half)[:, None] * axis], axis=1)
        dq = 0.5 * rate[:, None] * np.concatenate([-np.sin(half)[:, None],
                                                   np.cos(half)[:, None] * axis], axis=1)
        value, slope = (quaternion_multiply(value, q),
                        quaternion_multiply(slope, q) + quaternion_multiply(value, dq))
    return value, slope


def vector_keys(waves, t: np.ndarray, period: float) -> tuple[np.ndarray, np.ndarray]:
    """(K, C) values and derivatives, one Wave per component."""
    pairs = [w.at(t, period) for w in waves]
    return (np.stack([p[0] for p in pairs], axis=1), np.stack([p[1] for p in pairs], axis=1))


def channel(node: int, path: str, interpolation: str, period: float, keys: int,
            spec) -> Channel:
    """A looping channel of ``node`` with ``keys`` segments: ``spec`` is a list of (axis,
    Wave) factors for a rotation, else one Wave per component."""
    times, at = key_times(period, keys)
    sample = rotation_keys if path == "rotation" else vector_keys
    values, slopes = sample(spec, at, period)
    if interpolation == "CUBICSPLINE":
        values = np.stack([slopes, values, slopes], axis=1)
    elif interpolation != "LINEAR":
        raise ValueError(f"unsupported interpolation {interpolation}")
    return Channel(node=node, path=path, times=times, values=values,
                   interpolation=interpolation)
