"""The curves the scene cameras move along, vectorized over frames: a monotone cubic
Hermite through keys (the path camera), an exponential smoothing over unevenly spaced
times (the follow camera) and a soft limit that keeps what it follows in the picture."""

from __future__ import annotations

import numpy as np


def pchip_slopes(times: np.ndarray, values: np.ndarray) -> np.ndarray:
    """(K, D) slopes at (K,) strictly increasing key times of (K, D) key values.

    Fritsch and Butland's monotone rule, as scipy's PchipInterpolator: at an inner key
    the weighted harmonic mean of the two neighbouring secant slopes, or 0 where they
    differ in sign (a local extremum stays at the key, no overshoot). The first and last
    slopes are 0, so the curve meets the holds before the first key and after the last
    with a continuous velocity (the camera starts and stops smoothly).
    """
    slopes = np.zeros_like(values)
    if len(times) < 3:
        return slopes
    h = np.diff(times)[:, None]                           # (K-1, 1)
    secant = np.diff(values, axis=0) / h                  # (K-1, D)
    before, after = secant[:-1], secant[1:]
    w1 = 2 * h[1:] + h[:-1]
    w2 = h[1:] + 2 * h[:-1]
    same_sign = before * after > 0
    with np.errstate(divide="ignore", invalid="ignore"):
        harmonic = (w1 + w2) / (w1 / before + w2 / after)
    slopes[1:-1] = np.where(same_sign, harmonic, 0.0)
    return slopes


def hermite(key_times: np.ndarray, key_values: np.ndarray, times: np.ndarray) -> np.ndarray:
    """(F, D) the monotone cubic Hermite curve through (K, D) values at (K,) key times,
    sampled at (F,) times; held at the first key's value before it and the last's after.

    C1 everywhere (value and velocity continuous, the holds included) and exactly each
    key's value at its time: the basis at a key is exactly 1 and 0s.
    """
    key_times = np.asarray(key_times, dtype=np.float64)
    key_values = np.asarray(key_values, dtype=np.float64)
    times = np.asarray(times, dtype=np.float64)
    if len(key_times) == 1:
        return np.broadcast_to(key_values[0], (len(times), key_values.shape[1])).copy()
    slopes = pchip_slopes(key_times, key_values)
    segment = np.clip(np.searchsorted(key_times, times, side="right") - 1,
                      0, len(key_times) - 2)                                 # (F,)
    start, end = key_times[segment], key_times[segment + 1]
    h = (end - start)[:, None]                                               # (F, 1)
    u = np.clip((times - start) / (end - start), 0.0, 1.0)[:, None]          # (F, 1)
    h00 = (1 + 2 * u) * (1 - u) ** 2
    h10 = u * (1 - u) ** 2
    h01 = u * u * (3 - 2 * u)
    h11 = u * u * (u - 1)
    return (h00 * key_values[segment] + h10 * h * slopes[segment]
            + h01 * key_values[segment + 1] + h11 * h * slopes[segment + 1])


def smoothed(times: np.ndarray, values: np.ndarray, constant: float) -> np.ndarray:
    """(F, D) causal exponential smoothing of (F, D) values sampled at (F,) increasing
    times, with time constant ``constant`` seconds (0: the values themselves).

    s(0) = x(0), s(k) = a(k) s(k-1) + (1 - a(k)) x(k) with a(k) = exp(-(t(k) - t(k-1)) / τ):
    the exact response of ds/dt = (x - s) / τ to x held over each step, so unevenly
    spaced frames smooth alike. The recurrence is a linear scan, done as a prefix scan
    of the affine maps s -> a s + b (doubling: log2(F) whole-array steps, no loop over
    frames); the a's stay in [0, 1], so nothing overflows however long the clip. The
    values are smoothed relative to the first, so positions far from the origin keep
    their precision.
    """
    times = np.asarray(times, dtype=np.float64)
    values = np.asarray(values, dtype=np.float64)
    if constant == 0 or len(times) < 2:
        return values.copy()
    origin = values[0]
    decay = np.ones(len(times))
    decay[1:] = np.exp(-np.diff(times) / constant)                    # (F,) a(k)
    a = decay[:, None]                                               # (F, 1)
    b = (1 - a) * (values - origin)                                  # (F, D)
    b[0] = 0.0                                                       # s(0) = x(0)
    step = 1
    while step < len(times):
        # compose each map with the one `step` frames before it: (a, b) after (a', b')
        b[step:] = a[step:] * b[:-step] + b[step:]
        a[step:] = a[step:] * a[:-step]
        step *= 2
    return b + origin


def soft_limit(values: np.ndarray, limit: float) -> np.ndarray:
    """values (any shape) kept within (-limit, limit), smoothly: themselves up to half the
    limit, above it eased towards the limit (a tanh, matched in value and slope at half
    the limit, so the result is C1 in the values)."""
    knee = 0.5 * limit
    size = np.abs(values)
    eased = knee + knee * np.tanh((size - knee) / knee)
    return np.where(size <= knee, values, np.copysign(eased, values))
