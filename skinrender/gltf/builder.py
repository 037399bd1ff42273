"""GltfBuilder: a small deterministic glTF writer (tests now, the exporter later).

Binary data goes into one buffer through :meth:`GltfBuilder.add_buffer_view` and
:meth:`GltfBuilder.add_accessor` (and :meth:`GltfBuilder.add_interleaved`), each view
starting on a 4-byte boundary; everything else is plain JSON editing of
:attr:`GltfBuilder.json`. The same calls give the same bytes: keys are sorted and nothing
depends on the time or the machine.

Arrays go in with the shapes the reader gives back: SCALAR (count,), VECn (count, n),
MATn (count, n, n) with m[k] @ column_vector (written column-major, columns padded to
4 bytes).
"""

from __future__ import annotations

import base64
import copy
import json
import struct

import numpy as np

from .container import CHUNK_BIN, CHUNK_JSON, GLB_MAGIC
from .layout import (ARRAY_BUFFER, BYTE, COMPONENT_DTYPES, COMPONENT_SIZES, FLOAT, SHORT,
                     TYPE_SHAPES, UNSIGNED_BYTE, UNSIGNED_INT, UNSIGNED_SHORT, column_stride,
                     element_shape, element_size)

_DTYPE_COMPONENTS = {np.dtype(np.int8): BYTE, np.dtype(np.uint8): UNSIGNED_BYTE,
                     np.dtype(np.int16): SHORT, np.dtype(np.uint16): UNSIGNED_SHORT,
                     np.dtype(np.uint32): UNSIGNED_INT}


class GltfBuilder:
    """Builds one glTF document; ``json`` is the document (buffers are added on output)."""

    def __init__(self, generator: str = "skinrender"):
        self.json: dict = {"asset": {"version": "2.0", "generator": generator}}
        self._data = bytearray()

    def add(self, collection: str, obj: dict) -> int:
        """Append ``obj`` to top-level array ``collection``; returns its index."""
        items = self.json.setdefault(collection, [])
        items.append(obj)
        return len(items) - 1

    def add_buffer_view(self, data: bytes, target: int | None = None,
                        byte_stride: int | None = None) -> int:
        """Append ``data`` to the buffer (at a 4-byte boundary) as a new bufferView."""
        self._data += bytes(-len(self._data) % 4)
        view = {"buffer": 0, "byteOffset": len(self._data), "byteLength": len(data)}
        self._data += bytes(data)
        if target is not None:
            view["target"] = target
        if byte_stride is not None:
            view["byteStride"] = byte_stride
        return self.add("bufferViews", view)

    def add_accessor(self, array, component_type: int | None = None, normalized: bool = False,
                     type: str | None = None, min_max: bool = False,
                     byte_stride: int | None = None, sparse=None, buffer_view: bool = True,
                     target: int | None = None) -> int:
        """Add an accessor whose decoded values are ``array``; returns its index.

        ``component_type`` defaults from the dtype (floats -> FLOAT; int8 ... uint32 -> their
        type). With ``normalized``, float values are quantized (unsigned round(f*(2^n-1)),
        signed round(f*(2^(n-1)-1))) and integer values are stored as they are.
        ``byte_stride`` spaces the elements apart in their own bufferView; ``target`` sets
        the view's target, and ARRAY_BUFFER pads the stride to 4 bytes as vertex attributes
        need. ``sparse`` (indices, strictly increasing; their dtype picks the index type if
        unsigned) stores those elements in a sparse section and zeros in their place in the
        bufferView; with ``buffer_view=False`` there is no bufferView at all, and the
        elements outside ``sparse`` must be zero.
        """
        values = np.asarray(array)
        type_ = type or _infer_type(values.shape)
        ctype = _component_type(values, component_type, normalized)
        stored = encode_components(values, ctype, normalized, type_)
        acc = {"componentType": ctype, "count": len(values), "type": type_}
        if normalized:
            acc["normalized"] = True
        if min_max:
            flat = _file_order(stored, type_).reshape(len(values), -1)
            acc["min"] = flat.min(axis=0).tolist()
            acc["max"] = flat.max(axis=0).tolist()
        base = stored
        if sparse is not None:
            acc["sparse"] = self._sparse(stored, np.asarray(sparse), ctype, type_)
            base = stored.copy()
            base[np.asarray(sparse, dtype=np.int64)] = 0
        if buffer_view:
            size = element_size(type_, ctype)
            stride = byte_stride
            if stride is None and target == ARRAY_BUFFER and size % 4:
                stride = size + (-size % 4)
            data = element_bytes(base, ctype, type_, stride)
            acc["bufferView"] = self.add_buffer_view(data, target, stride)
        elif np.any(base):
            raise ValueError("without a bufferView, the values outside sparse must be zero")
        return self.add("accessors", acc)

    def add_interleaved(self, arrays, component_types=None, normalized=None,
                        target: int | None = ARRAY_BUFFER, min_max: bool = False) -> list[int]:
        """Several arrays of one count interleaved in one bufferView (each element field
        starting on a 4-byte boundary); returns their accessor indices."""
        arrays = [np.asarray(a) for a in arrays]
        count = len(arrays[0])
        if any(len(a) != count for a in arrays):
            raise ValueError("interleaved arrays must have the same count")
        ctypes = component_types or [None] * len(arrays)
        norms = normalized or [False] * len(arrays)
        fields, offset = [], 0
        for a, ct, norm in zip(arrays, ctypes, norms):
            type_ = _infer_type(a.shape)
            ctype = _component_type(a, ct, norm)
            stored = encode_components(a, ctype, norm, type_)
            fields.append((offset, type_, ctype, norm, stored))
            size = element_size(type_, ctype)
            offset += size + (-size % 4)
        block = np.zeros((count, offset), np.uint8)
        for start, type_, ctype, norm, stored in fields:
            size = element_size(type_, ctype)
            block[:, start:start + size] = np.frombuffer(
                element_bytes(stored, ctype, type_), np.uint8).reshape(count, size)
        view = self.add_buffer_view(block.tobytes(), target, offset)
        out = []
        for start, type_, ctype, norm, stored in fields:
            acc = {"bufferView": view, "byteOffset": start, "componentType": ctype,
                   "count": count, "type": type_}
            if norm:
                acc["normalized"] = True
            if min_max:
                flat = _file_order(stored, type_).reshape(count, -1)
                acc["min"], acc["max"] = flat.min(axis=0).tolist(), flat.max(axis=0).tolist()
            out.append(self.add("accessors", acc))
        return out

    def _sparse(self, stored, indices, ctype, type_) -> dict:
        index_type = _DTYPE_COMPONENTS.get(indices.dtype)
        if index_type not in (UNSIGNED_BYTE, UNSIGNED_SHORT, UNSIGNED_INT):
            top = int(indices.max()) if indices.size else 0
            index_type = (UNSIGNED_BYTE if top < 256 else
                          UNSIGNED_SHORT if top < 65536 else UNSIGNED_INT)
        index_bytes = indices.astype(COMPONENT_DTYPES[index_type]).tobytes()
        values = stored[indices.astype(np.int64)]
        return {"count": len(indices),
                "indices": {"bufferView": self.add_buffer_view(index_bytes),
                            "componentType": index_type},
                "values": {"bufferView": self.add_buffer_view(
                    element_bytes(values, ctype, type_))}}

    # -- output -------------------------------------------------------------------------

    def _document(self, uri: str | None) -> dict:
        doc = copy.deepcopy(self.json)
        if self._data:
            buffer = {"byteLength": len(self._data)}
            if uri is not None:
                buffer["uri"] = uri
            doc["buffers"] = [buffer]
        return doc

    def to_glb(self) -> bytes:
        """The document as a .glb: the JSON chunk, then the BIN chunk if there is data."""
        text = _dumps(self._document(None), indent=None).encode("utf-8")
        chunks = [(CHUNK_JSON, text + b" " * (-len(text) % 4))]
        if self._data:
            chunks.append((CHUNK_BIN, bytes(self._data) + bytes(-len(self._data) % 4)))
        total = 12 + sum(8 + len(body) for _, body in chunks)
        out = [struct.pack("<4sII", GLB_MAGIC, 2, total)]
        for kind, body in chunks:
            out += [struct.pack("<II", len(body), kind), body]
        return b"".join(out)

    def to_gltf(self, bin_uri: str) -> tuple[str, bytes]:
        """(the .gltf JSON text, the .bin bytes) with buffer 0 at ``bin_uri`` (a URI
        reference: percent-encode names with spaces or non-ASCII characters)."""
        return _dumps(self._document(bin_uri)), bytes(self._data)

    def to_gltf_embedded(self) -> str:
        """The .gltf JSON text with the buffer inline as a base64 data URI."""
        uri = "data:application/octet-stream;base64," + base64.b64encode(self._data).decode()
        return _dumps(self._document(uri))


def encode_components(values: np.ndarray, ctype: int, normalized: bool, type_: str) -> np.ndarray:
    """Values as the file stores them (dtype of ``ctype``), shape kept; checks the shape."""
    expected = element_shape(type_)
    if values.shape[1:] != expected or values.ndim == 0 or len(values) == 0:
        raise ValueError(f"{type_} needs an array of shape (count>0,{expected}), "
                         f"not {values.shape}")
    dtype = np.dtype(COMPONENT_DTYPES[ctype])
    if ctype == FLOAT:
        return values.astype(dtype)
    if normalized and values.dtype.kind == "f":
        top = float(2 ** (8 * COMPONENT_SIZES[ctype] - (dtype.kind == "i")) - 1)
        low = -top if dtype.kind == "i" else 0.0
        return np.clip(np.round(values * top), low, top).astype(dtype)
    info = np.iinfo(dtype)
    if values.dtype.kind == "f" and not np.array_equal(values, np.round(values)):
        raise ValueError("non-integer values for an integer component type; pass normalized=True")
    if values.size and (values.min() < info.min or values.max() > info.max):
        raise ValueError(f"values outside {info.min}..{info.max} for {dtype}")
    return values.astype(dtype)


def element_bytes(stored: np.ndarray, ctype: int, type_: str, stride: int | None = None) -> bytes:
    """Elements laid out as in a bufferView: columns padded to 4 bytes, ``stride`` apart."""
    columns, rows = TYPE_SHAPES[type_]
    count, size = len(stored), COMPONENT_SIZES[ctype]
    cstride = column_stride(type_, ctype)
    cols = np.ascontiguousarray(_file_order(stored, type_).reshape(count, columns, rows))
    block = np.zeros((count, columns, cstride), np.uint8)
    block[:, :, :rows * size] = cols.view(np.uint8).reshape(count, columns, rows * size)
    block = block.reshape(count, -1)
    stride = stride or block.shape[1]
    if stride < block.shape[1]:
        raise ValueError(f"byte_stride {stride} is less than the element size {block.shape[1]}")
    out = np.zeros((count, stride), np.uint8)
    out[:, :block.shape[1]] = block
    # The last element needs no trailing gap: the view ends where its data ends.
    return out.tobytes()[:stride * (count - 1) + block.shape[1]]


def _file_order(stored: np.ndarray, type_: str) -> np.ndarray:
    """Matrices [k, row, column] -> [k, column, row], the file's column-major order."""
    return stored.transpose(0, 2, 1) if TYPE_SHAPES[type_][0] > 1 else stored


def _infer_type(shape) -> str:
    if len(shape) == 1:
        return "SCALAR"
    if len(shape) == 2 and 2 <= shape[1] <= 4:
        return f"VEC{shape[1]}"
    if len(shape) == 3 and shape[1] == shape[2] and 2 <= shape[1] <= 4:
        return f"MAT{shape[1]}"
    raise ValueError(f"no accessor type for an array of shape {shape}")


def _component_type(values: np.ndarray, ctype: int | None, normalized: bool) -> int:
    if ctype is not None:
        return ctype
    if values.dtype.kind == "f":
        if normalized:
            raise ValueError("normalized float values need an integer component_type")
        return FLOAT
    if values.dtype in _DTYPE_COMPONENTS:
        return _DTYPE_COMPONENTS[values.dtype]
    raise ValueError(f"give a component_type for an array of {values.dtype}")


def _dumps(doc: dict, indent: int | None = 2) -> str:
    separators = (",", ":") if indent is None else (",", ": ")
    return json.dumps(doc, sort_keys=True, indent=indent, separators=separators,
                      ensure_ascii=False, allow_nan=False, default=_plain)


def _plain(value):
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"{type(value).__name__} is not JSON")
