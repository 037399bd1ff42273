"""The sRGB transfer function (IEC 61966-2-1), both ways: files and images hold sRGB
values, the model and the shading linear light."""

from __future__ import annotations

import numpy as np


def srgb_decode(values: np.ndarray) -> np.ndarray:
    """sRGB values in [0, 1] (clipped to it) -> linear light in [0, 1]."""
    values = np.clip(np.asarray(values, dtype=np.float64), 0.0, 1.0)
    return np.where(values <= 0.04045, values / 12.92, ((values + 0.055) / 1.055) ** 2.4)


def linear_rgba(srgb: np.ndarray) -> np.ndarray:
    """(V, 3) sRGB colours in [0, 1] -> (V, 4) opaque linear RGBA, as parts hold vertex
    colours (and pyrender's shader takes COLOR_0: it encodes its output as sRGB, so a
    colour comes out as given where fully lit)."""
    linear = srgb_decode(srgb)
    return np.hstack([linear, np.ones((len(linear), 1))])


def srgb_encode(linear: np.ndarray) -> np.ndarray:
    """Linear light in [0, 1] (clipped to it) -> sRGB values in [0, 1]."""
    linear = np.clip(np.asarray(linear, dtype=np.float64), 0.0, 1.0)
    return np.where(linear <= 0.0031308, linear * 12.92,
                    1.055 * np.power(linear, 1 / 2.4) - 0.055)
