"""The meshopt filters (Appendix B of EXT_meshopt_compression and KHR_meshopt_compression):
what an ATTRIBUTES stream's decoded elements become. OCTAHEDRAL (unit vectors), QUATERNION
(rotations), EXPONENTIAL (floats), and KHR's COLOR (YCoCg colours); each on whole arrays."""

from __future__ import annotations

import numpy as np

FILTERS = ("NONE", "OCTAHEDRAL", "QUATERNION", "EXPONENTIAL", "COLOR")


def apply_filter(elements: np.ndarray, filter: str) -> np.ndarray:
    """(count, stride) uint8 elements after Appendix B's filter (the same shape)."""
    if filter == "NONE":
        return elements
    count, stride = elements.shape
    with np.errstate(all="ignore"):     # invalid data decodes to something, as specified
        if filter == "OCTAHEDRAL":
            return _octahedral(elements.view("<i1" if stride == 4 else "<i2")).view(np.uint8)
        if filter == "QUATERNION":
            return _quaternion(elements.view("<i2")).view(np.uint8)
        if filter == "COLOR":
            return _color(elements.view(np.uint8 if stride == 4 else "<u2")).view(np.uint8)
        return _exponential(elements.view("<i4")).view(np.uint8)


def _rounded(values: np.ndarray, dtype) -> np.ndarray:
    info = np.iinfo(dtype)
    return np.clip(np.nan_to_num(np.round(values)), info.min, info.max).astype(dtype)


def _octahedral(encoded: np.ndarray) -> np.ndarray:
    """(count, 4) int8 or int16 octahedral vectors -> unit vectors, the 4th kept."""
    top = float(np.iinfo(encoded.dtype).max)
    one = encoded[:, 2].astype(np.float32)
    x = encoded[:, 0] / one
    y = encoded[:, 1] / one
    z = 1.0 - np.abs(x) - np.abs(y)
    t = np.minimum(z, 0.0)
    x = x - np.copysign(t, x)
    y = y - np.copysign(t, y)
    length = np.sqrt(x * x + y * y + z * z)
    out = encoded.copy()
    out[:, :3] = _rounded(np.stack([x, y, z], axis=1) / length[:, None] * top, encoded.dtype)
    return out


def _quaternion(encoded: np.ndarray) -> np.ndarray:
    """(count, 4) int16: three components and the dropped one's index -> 4 components."""
    scale = np.float32(1.0 / np.sqrt(2.0))
    one = (encoded[:, 3] | 3).astype(np.float32)
    xyz = encoded[:, :3].astype(np.float32) / one[:, None] * scale
    w = np.sqrt(np.maximum(0.0, 1.0 - (xyz * xyz).sum(axis=1, dtype=np.float32)))
    largest = (encoded[:, 3] & 3).astype(np.int64)
    values = _rounded(np.column_stack([w, xyz]) * 32767.0, np.int16)
    out = np.empty_like(encoded)
    rows = np.arange(len(encoded))[:, None]
    out[rows, (largest[:, None] + np.arange(4)) % 4] = values
    return out


def _exponential(encoded: np.ndarray) -> np.ndarray:
    """int32 words with an 8-bit exponent over a 24-bit mantissa -> float32 2^e * m."""
    exponent = encoded >> 24
    mantissa = (encoded << 8) >> 8
    return np.ldexp(mantissa.astype(np.float32), exponent.astype(np.int32)).astype("<f4")


def _color(encoded: np.ndarray) -> np.ndarray:
    """(count, 4) uint8 or uint16 YCoCg colours -> RGBA unsigned normalized integers.

    Y is unsigned, Co and Cg signed (two's complement), and alpha holds K - 1 bits under
    a marker bit K - 1 that gives the precision K of the element."""
    signed = encoded.view(np.int8 if encoded.dtype == np.uint8 else "<i2")
    top = float(np.iinfo(encoded.dtype).max)
    y = encoded[:, 0].astype(np.int64)
    co, cg = signed[:, 1].astype(np.int64), signed[:, 2].astype(np.int64)
    alpha = encoded[:, 3].astype(np.int64)
    marker = np.floor(np.log2(np.maximum(alpha, 1))).astype(np.int64)
    scale_max = (np.int64(1) << (marker + 1)) - 1            # K bits, all set
    a = alpha & (scale_max >> 1)
    a = (a << 1) | (a & 1)                                   # one bit more, the last repeated
    rgba = np.stack([y + co - cg, y + cg, y - co - cg, a], axis=1).astype(np.float32)
    scaled = rgba * (np.float32(top) / scale_max.astype(np.float32))[:, None]
    # Half away from zero, as specified (np.round would take halves to even).
    return np.clip(np.floor(np.abs(scaled) + 0.5) * np.sign(scaled), 0, top) \
        .astype(encoded.dtype)
