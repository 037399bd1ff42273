"""Accessor data decoded to numpy arrays, exactly as glTF 2.0 (3.6.2, 3.11) says.

Shapes: SCALAR (count,), VECn (count, n), MATn (count, n, n) indexed [k, row, column], so
that ``m[k] @ column_vector`` applies matrix k (the file stores columns one after the other;
they are transposed here). FLOAT and normalized integers come out as float64, plain
integers as int64. Normalized integers map to floats by the spec's formulas: unsigned
c / (2^n - 1), signed max(c / (2^(n-1) - 1), -1).

Sparse values are tightly packed elements laid out like the base accessor's, matrix
column padding included ("aligned following the same rules as the base accessor"; cgltf
reads them so, the Khronos validator without the padding).

Elements are read in place with a strided view (byteStride, matrix column padding), then
converted once: no Python loop over elements. The validation pass has already placed every
read inside its bufferView, so only the data's own content is checked here.
"""

from __future__ import annotations

import numpy as np

from .layout import (COMPONENT_DTYPES, COMPONENT_SIZES, FLOAT, TYPE_SHAPES, column_stride,
                     element_shape, element_size)

_SIGNED_MAX = {1: 127.0, 2: 32767.0}
_UNSIGNED_MAX = {1: 255.0, 2: 65535.0}


def decode_accessor(doc, i: int) -> np.ndarray:
    """Accessor ``i`` of Document ``doc`` as a new read-only array (shapes above)."""
    acc = doc.json["accessors"][i]
    ctype, type_, count = acc["componentType"], acc["type"], acc["count"]
    normalized = bool(acc.get("normalized", False))
    if "bufferView" in acc:
        view = doc.buffer_view(acc["bufferView"])
        stride = doc.json["bufferViews"][acc["bufferView"]].get("byteStride")
        raw = read_elements(view, acc.get("byteOffset", 0), count, ctype, type_, stride)
        values = convert(raw, ctype, normalized)
    else:
        dtype = np.float64 if ctype == FLOAT or normalized else np.int64
        values = np.zeros((count,) + element_shape(type_), dtype)
    if "sparse" in acc:
        _apply_sparse(doc, i, acc, values, ctype, type_, normalized)
    if ctype == FLOAT:
        check_finite(doc, i, values)
    values.flags.writeable = False
    return values


def read_elements(data, offset: int, count: int, ctype: int, type_: str,
                  stride: int | None = None) -> np.ndarray:
    """A view of ``count`` raw elements at ``offset`` of ``data``, in the file's component
    type, shaped (count,), (count, n) or (count, n, n) [k, row, column]."""
    columns, rows = TYPE_SHAPES[type_]
    size = COMPONENT_SIZES[ctype]
    raw = np.ndarray((count, columns, rows), dtype=COMPONENT_DTYPES[ctype], buffer=data,
                     offset=offset, strides=(stride or element_size(type_, ctype),
                                             column_stride(type_, ctype), size))
    if columns > 1:
        return raw.transpose(0, 2, 1)
    return raw.reshape((count,) + element_shape(type_))


def convert(raw: np.ndarray, ctype: int, normalized: bool) -> np.ndarray:
    """Raw components to float64 (FLOAT, normalized) or int64 (other integers), a new array."""
    if ctype == FLOAT:
        # A signalling NaN in the bytes makes the cast raise (numpy's "invalid value"):
        # quiet, it is the NaN that check_finite names at its accessor.
        with np.errstate(invalid="ignore"):
            return raw.astype(np.float64)
    if not normalized:
        return raw.astype(np.int64)
    size = COMPONENT_SIZES[ctype]
    if raw.dtype.kind == "i":
        return np.maximum(raw / _SIGNED_MAX[size], -1.0)
    return raw / _UNSIGNED_MAX[size]


def _apply_sparse(doc, i, acc, values, ctype, type_, normalized) -> None:
    sparse = acc["sparse"]
    n, where = sparse["count"], f"/accessors/{i}/sparse/indices"
    spec = sparse["indices"]
    index_view = doc.buffer_view(spec["bufferView"])
    indices = read_elements(index_view, spec.get("byteOffset", 0), n, spec["componentType"],
                            "SCALAR").astype(np.int64)
    steps = np.diff(indices)
    if np.any(steps <= 0):
        k = int(np.argmax(steps <= 0)) + 1
        raise doc.error(where, f"indices must strictly increase, but index {k} is "
                        f"{indices[k]} after {indices[k - 1]}")
    if indices[-1] >= acc["count"]:
        k = int(np.argmax(indices >= acc["count"]))
        raise doc.error(where, f"index {k} is {indices[k]}, out of range for count "
                        f"{acc['count']}")
    spec = sparse["values"]
    raw = read_elements(doc.buffer_view(spec["bufferView"]), spec.get("byteOffset", 0), n,
                        ctype, type_)
    values[indices] = convert(raw, ctype, normalized)


def check_finite(doc, i, values) -> None:
    bad = ~np.isfinite(values)
    if bad.any():
        k = int(np.argmax(bad.reshape(len(values), -1).any(axis=1)))
        value = values[k][bad[k]].flat[0] if values.ndim > 1 else values[k]
        raise doc.error(f"/accessors/{i}", f"element {k} holds {value}, not a finite number")

