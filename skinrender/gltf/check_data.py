"""Validation of the binary data's description: buffers, bufferViews and accessors.

Everything an accessor read depends on is checked here, on the JSON alone: after this
pass every accessor and sparse section lies inside its bufferView, every bufferView inside
its buffer's declared byteLength, and every offset is aligned, so decoding only has to
check that each buffer really holds byteLength bytes.
"""

from __future__ import annotations

from .extensions import check_extension_objects
from .layout import (ARRAY_BUFFER, COMPONENT_NAMES, COMPONENT_SIZES, ELEMENT_ARRAY_BUFFER,
                     FLOAT, TYPE_SHAPES, UNSIGNED_BYTE, UNSIGNED_INT, UNSIGNED_SHORT,
                     components, element_size)

TARGETS = {ARRAY_BUFFER: "ARRAY_BUFFER", ELEMENT_ARRAY_BUFFER: "ELEMENT_ARRAY_BUFFER"}
SPARSE_INDEX_TYPES = {UNSIGNED_BYTE: "UNSIGNED_BYTE", UNSIGNED_SHORT: "UNSIGNED_SHORT",
                      UNSIGNED_INT: "UNSIGNED_INT"}
# An accessor without a bufferView is zeros of any count a 4-byte integer allows; this caps
# what a few bytes of JSON can make us allocate (a 2**24-value accessor is 128 MB of float64).
MAX_ZERO_VALUES = 1 << 24


def check_buffers(fields) -> None:
    for _, buf, ptr in fields.objects(fields.root, "", "buffers"):
        fields.string(buf, ptr, "uri")
        fields.integer(buf, ptr, "byteLength", required=True, minimum=1)
        check_extension_objects(fields, buf, ptr, "buffer")


def check_buffer_views(fields) -> None:
    buffers = fields.root.get("buffers", [])
    for _, view, ptr in fields.objects(fields.root, "", "bufferViews"):
        b = fields.index(view, ptr, "buffer", "buffers", required=True)
        offset = fields.integer(view, ptr, "byteOffset", minimum=0) or 0
        length = fields.integer(view, ptr, "byteLength", required=True, minimum=1)
        stride = fields.integer(view, ptr, "byteStride", minimum=4, maximum=252)
        if stride is not None and stride % 4:
            raise fields.error(f"{ptr}/byteStride", f"must be a multiple of 4, not {stride}")
        fields.enum(view, ptr, "target", TARGETS)
        size = buffers[b]["byteLength"]
        if offset + length > size:
            raise fields.error(ptr, f"bytes {offset}..{offset + length} lie outside buffer {b} "
                               f"(byteLength {size})")
        check_extension_objects(fields, view, ptr, "bufferView")


def check_accessors(fields) -> None:
    for _, acc, ptr in fields.objects(fields.root, "", "accessors"):
        ctype = fields.enum(acc, ptr, "componentType", COMPONENT_NAMES, required=True)
        type_ = fields.enum(acc, ptr, "type", tuple(TYPE_SHAPES), required=True)
        count = fields.integer(acc, ptr, "count", required=True, minimum=1)
        if fields.boolean(acc, ptr, "normalized") and ctype in (FLOAT, UNSIGNED_INT):
            raise fields.error(f"{ptr}/normalized", f"must not be true for "
                               f"{COMPONENT_NAMES[ctype]} components")
        view = fields.index(acc, ptr, "bufferView", "bufferViews")
        if view is None:
            if "byteOffset" in acc:
                raise fields.error(f"{ptr}/byteOffset", "must not be given without a bufferView")
            if count * components(type_) > MAX_ZERO_VALUES:
                raise fields.error(f"{ptr}/count", f"{count} {type_} elements without a "
                                   f"bufferView exceed the limit of {MAX_ZERO_VALUES} values")
        else:
            _check_placement(fields, acc, ptr, view, count, ctype, type_)
        for key in ("min", "max"):
            fields.numbers(acc, ptr, key, length=components(type_))
        sparse = fields.object(acc, ptr, "sparse")
        if sparse is not None:
            _check_sparse(fields, sparse, f"{ptr}/sparse", count, ctype, type_)


def _check_placement(fields, acc, ptr, v, count, ctype, type_) -> None:
    """The accessor's elements lie inside bufferView ``v``, aligned to their component size."""
    view = fields.root["bufferViews"][v]
    offset = fields.integer(acc, ptr, "byteOffset", minimum=0) or 0
    size, comp = element_size(type_, ctype), COMPONENT_SIZES[ctype]
    stride = view.get("byteStride")
    if stride is not None and stride < size:
        raise fields.error(ptr, f"its {type_} {COMPONENT_NAMES[ctype]} elements are {size} "
                           f"bytes, more than bufferView {v}'s byteStride {stride}")
    _check_aligned(fields, ptr, offset, view, v, comp, ctype)
    end = offset + (stride or size) * (count - 1) + size
    if end > view["byteLength"]:
        raise fields.error(ptr, f"{count} elements from byteOffset {offset} end at byte {end}, "
                           f"past the end of bufferView {v} (byteLength {view['byteLength']})")


def _check_aligned(fields, ptr, offset, view, v, comp, ctype) -> None:
    if offset % comp:
        raise fields.error(f"{ptr}/byteOffset", f"{offset} is not a multiple of {comp}, the "
                           f"size of {COMPONENT_NAMES[ctype]}")
    start = view.get("byteOffset", 0) + offset
    if start % comp:
        raise fields.error(ptr, f"starts at byte {start} of buffer {view['buffer']} (bufferView "
                           f"{v} at {view.get('byteOffset', 0)} + {offset}), not a multiple of "
                           f"{comp}, the size of {COMPONENT_NAMES[ctype]}")


def _check_sparse(fields, sparse, ptr, count, ctype, type_) -> None:
    n = fields.integer(sparse, ptr, "count", required=True, minimum=1, maximum=count)
    indices = fields.object(sparse, ptr, "indices", required=True)
    values = fields.object(sparse, ptr, "values", required=True)
    index_type = fields.enum(indices, f"{ptr}/indices", "componentType", SPARSE_INDEX_TYPES,
                             required=True)
    _check_section(fields, indices, f"{ptr}/indices", n, COMPONENT_SIZES[index_type], index_type)
    _check_section(fields, values, f"{ptr}/values", n, element_size(type_, ctype), ctype)


def _check_section(fields, section, ptr, n, size, ctype) -> None:
    """A sparse section: n tightly packed items of ``size`` bytes in a bufferView with no stride."""
    v = fields.index(section, ptr, "bufferView", "bufferViews", required=True)
    offset = fields.integer(section, ptr, "byteOffset", minimum=0) or 0
    view = fields.root["bufferViews"][v]
    if "byteStride" in view:
        raise fields.error(f"{ptr}/bufferView", f"bufferView {v} has a byteStride; sparse data "
                           "must be tightly packed")
    _check_aligned(fields, ptr, offset, view, v, COMPONENT_SIZES[ctype], ctype)
    end = offset + n * size
    if end > view["byteLength"]:
        raise fields.error(ptr, f"{n} items of {size} bytes from byteOffset {offset} end at "
                           f"byte {end}, past the end of bufferView {v} "
                           f"(byteLength {view['byteLength']})")
