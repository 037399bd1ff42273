"""EXT_meshopt_compression and KHR_meshopt_compression: bufferViews whose bytes are stored
compressed elsewhere.

The extension's object names the buffer range that holds the compressed stream and how
to decode it (mode, count, byteStride, filter; :mod:`.meshopt_codec`); the decoded bytes
stand in for the bufferView's own, so every accessor, sparse section or image on the view
reads them as it would plain data. The view's own ``buffer`` may be a fallback: a
placeholder without data (no uri, often tagged ``fallback``), never read.

KHR's is EXT's with the attribute codec's version 1 and the COLOR filter; both are read
under either name (meshoptimizer's decoder, which three.js runs for both, takes any
stream), and a view may carry only one of the two.
"""

from __future__ import annotations

from functools import partial

from .meshopt_codec import FILTERS, MODES, CodecError, decode_buffer

EXT = "EXT_meshopt_compression"
KHR = "KHR_meshopt_compression"
NAMES = (EXT, KHR)


def check_buffer(fields, obj: dict, ptr: str, buffer: dict) -> None:
    fields.boolean(obj, ptr, "fallback")


def check_view(fields, obj: dict, ptr: str, view: dict, name: str = EXT) -> None:
    """The extension ``name``'s object of a bufferView, as the extension's rules have it."""
    other = KHR if name == EXT else EXT
    if other in view.get("extensions", {}):
        raise fields.error(ptr, f"the bufferView also carries {other}: one of the two only")
    b = fields.index(obj, ptr, "buffer", "buffers", required=True)
    offset = fields.integer(obj, ptr, "byteOffset", minimum=0) or 0
    length = fields.integer(obj, ptr, "byteLength", required=True, minimum=1)
    stride = fields.integer(obj, ptr, "byteStride", required=True, minimum=1, maximum=256)
    count = fields.integer(obj, ptr, "count", required=True, minimum=1)
    mode = fields.enum(obj, ptr, "mode", MODES, required=True)
    filter = fields.enum(obj, ptr, "filter", FILTERS) or "NONE"
    buffer = fields.root["buffers"][b]
    if any(buffer.get("extensions", {}).get(n, {}).get("fallback") is True for n in NAMES):
        raise fields.error(f"{ptr}/buffer", f"buffer {b} is a fallback buffer; compressed "
                           "data must come from another")
    if offset + length > buffer["byteLength"]:
        raise fields.error(ptr, f"bytes {offset}..{offset + length} lie outside buffer {b} "
                           f"(byteLength {buffer['byteLength']})")
    if "byteStride" in view and view["byteStride"] != stride:
        raise fields.error(f"{ptr}/byteStride", f"{stride}, but the bufferView's byteStride "
                           f"is {view['byteStride']}")
    if view["byteLength"] != stride * count:
        raise fields.error(ptr, f"{count} elements of {stride} bytes are {stride * count} "
                           f"bytes, but the bufferView's byteLength is {view['byteLength']}")
    rule = _stride_rule(mode, filter, stride, count)
    if rule:
        raise fields.error(ptr, rule)


def _stride_rule(mode: str, filter: str, stride: int, count: int) -> str | None:
    """What the extension's rules say against this combination, or None."""
    if mode == "ATTRIBUTES" and stride % 4:
        return f"byteStride {stride} of ATTRIBUTES must be a multiple of 4"
    if mode != "ATTRIBUTES":
        if stride not in (2, 4):
            return f"byteStride {stride} of {mode} must be 2 or 4"
        if filter != "NONE":
            return f"filter {filter} is only for ATTRIBUTES, not {mode}"
        if mode == "TRIANGLES" and count % 3:
            return f"count {count} of TRIANGLES must be a multiple of 3"
    if filter == "OCTAHEDRAL" and stride not in (4, 8):
        return f"byteStride {stride} of the OCTAHEDRAL filter must be 4 or 8"
    if filter == "QUATERNION" and stride != 8:
        return f"byteStride {stride} of the QUATERNION filter must be 8"
    if filter == "COLOR" and stride not in (4, 8):
        return f"byteStride {stride} of the COLOR filter must be 4 or 8"
    return None


def decode_view(doc, i: int, obj: dict, name: str = EXT) -> bytes:
    """The decoded bytes of bufferView ``i``, whose extension ``name``'s object is ``obj``."""
    offset = obj.get("byteOffset", 0)
    data = bytes(doc.buffer(obj["buffer"])[offset:offset + obj["byteLength"]])
    try:
        return decode_buffer(data, obj["count"], obj["byteStride"], obj["mode"],
                             obj.get("filter", "NONE"))
    except CodecError as e:
        raise doc.error(f"/bufferViews/{i}/extensions/{name}", f"the {obj['mode']} stream "
                        f"({len(data)} bytes) does not decode: {e}") from None


def plug_ins(name: str) -> dict:
    """register_extension's arguments for extension ``name`` (EXT or KHR)."""
    return {"checks": {"buffer": check_buffer, "bufferView": partial(check_view, name=name)},
            "buffer_view": partial(decode_view, name=name)}
