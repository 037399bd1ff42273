"""The meshopt bitstreams of EXT_meshopt_compression and KHR_meshopt_compression
(Appendix A) and their filters (Appendix B), decoded with numpy: what the extensions'
bufferViews hold, back to the bytes the accessors read.

- ATTRIBUTES (0xa0, 0xa1): :mod:`.meshopt_attributes`, then a filter
  (:mod:`.meshopt_filters`).
- :func:`decode_triangles` (mode TRIANGLES, 0xe0/0xe1): the edge and vertex FIFOs make
  each triangle depend on the ones before; a tight loop, one step per triangle.
- :func:`decode_indices` (mode INDICES, 0xd0/0xd1): LEB128 deltas from two baselines;
  each baseline's indices are a running sum of its own deltas, so it is all arrays.

Every malformed stream is a :class:`CodecError` (a ValueError) that says what is wrong;
nothing here reads outside the bytes it is given.
"""

from __future__ import annotations

import numpy as np

from .meshopt_attributes import decode_attributes
from .meshopt_filters import FILTERS, apply_filter
from .meshopt_stream import CodecError, header_problem

MODES = ("ATTRIBUTES", "TRIANGLES", "INDICES")
__all__ = ["CodecError", "FILTERS", "MODES", "decode_attributes", "decode_buffer",
           "decode_indices", "decode_triangles"]


def decode_buffer(data: bytes, count: int, stride: int, mode: str,
                  filter: str = "NONE") -> bytes:
    """The ``count * stride`` bytes a compressed bufferView stands for."""
    if mode == "ATTRIBUTES":
        elements = decode_attributes(data, count, stride)
        return apply_filter(elements, filter).tobytes()
    indices = decode_triangles(data, count) if mode == "TRIANGLES" else decode_indices(data, count)
    return indices.astype("<u2" if stride == 2 else "<u4").tobytes()


# -- mode 1: triangles --------------------------------------------------------------------

def decode_triangles(data: bytes, count: int) -> np.ndarray:
    """(count,) uint32 triangle-list indices of a TRIANGLES stream (index codec v0 or v1)."""
    triangles = count // 3
    if len(data) < 1 + triangles + 16:
        raise CodecError(f"{len(data)} bytes cannot hold {triangles} triangle codes and the "
                         "16-byte table")
    if data[0] & 0xF0 != 0xE0 or data[0] & 0x0F > 1:
        raise CodecError(header_problem(data, "0xe1 (triangles)"))
    escape_code = 13 if data[0] & 0x0F else 15
    codes = data[1:1 + triangles]
    table = data[len(data) - 16:]
    if table[14:] != b"\0\0" or any(b >> 4 == 15 or b & 15 == 15 for b in table[:14]):
        raise CodecError("the 16-byte table must end in two zeros and hold no nibble 0xf")
    safe_end = len(data) - 16
    out = [0] * (3 * triangles)
    edges_a, edges_b, vertices = [0xFFFFFFFF] * 16, [0xFFFFFFFF] * 16, [0xFFFFFFFF] * 16
    edge, vertex, next_, last, pos, t = 0, 0, 0, 0, 1 + triangles, 0
    try:
        for code in codes:
            if code < 0xF0:
                e = (edge - 1 - (code >> 4)) & 15
                a, b = edges_a[e], edges_b[e]
                fec = code & 15
                if fec < escape_code:
                    if fec:
                        c = vertices[(vertex - 1 - fec) & 15]
                    else:
                        c = next_
                        next_ += 1
                        vertices[vertex] = c
                        vertex = (vertex + 1) & 15
                else:
                    if fec != 15:
                        c = last = (last + fec * 2 - 27) & 0xFFFFFFFF
                    else:
                        if pos > safe_end:
                            raise IndexError
                        v = data[pos]
                        pos += 1
                        if v > 127:
                            v, pos = _varint(data, v, pos)
                        c = last = (last + ((v >> 1) ^ -(v & 1))) & 0xFFFFFFFF
                    vertices[vertex] = c
                    vertex = (vertex + 1) & 15
                edges_a[edge], edges_b[edge] = c, b
                edges_a[(edge + 1) & 15], edges_b[(edge + 1) & 15] = a, c
                edge = (edge + 2) & 15
            else:
                if code < 0xFE:
                    aux = table[code & 15]
                    feb, fec = aux >> 4, aux & 15
                    a = next_
                    next_ += 1
                    b, c = _fifo_pair(vertices, vertex, feb, fec)
                    if not feb:
                        b = next_
                        next_ += 1
                    if not fec:
                        c = next_
                        next_ += 1
                else:
                    if pos > safe_end:
                        raise IndexError
                    a, b, c, feb, fec, next_, last, pos = _explicit(
                        data, pos, code, vertices, vertex, next_, last)
                vertices[vertex] = a
                vertex = (vertex + 1) & 15
                vertices[vertex] = b
                vertex = (vertex + (feb == 0 or feb == 15)) & 15
                vertices[vertex] = c
                vertex = (vertex + (fec == 0 or fec == 15)) & 15
                edges_a[edge], edges_b[edge] = b, a
                edges_a[(edge + 1) & 15], edges_b[(edge + 1) & 15] = c, b
                edges_a[(edge + 2) & 15], edges_b[(edge + 2) & 15] = a, c
                edge = (edge + 3) & 15
            out[t] = a
            out[t + 1] = b
            out[t + 2] = c
            t += 3
    except IndexError:
        raise CodecError(f"the triangle data runs past the end of the {len(data)} "
                         "bytes") from None
    if pos != safe_end:
        raise CodecError(f"the triangle data ends at byte {pos}, not where the 16-byte table "
                         f"starts ({safe_end})")
    return np.array(out, dtype=np.uint32)


def _explicit(data: bytes, pos: int, code: int, vertices, vertex: int, next_: int, last: int):
    """Codes 0xfe and 0xff: a byte of data says where b and c come from (next, the
    vertex FIFO, or an explicit index), and a is next (0xfe) or explicit (0xff); a zero
    byte restarts next. Returns (a, b, c, feb, fec, next, last, pos)."""
    aux = data[pos]
    pos += 1
    feb, fec = aux >> 4, aux & 15
    if aux == 0:
        next_ = 0
    a = 0
    if code == 0xFE:
        a = next_
        next_ += 1
    b, c = _fifo_pair(vertices, vertex, feb, fec)
    if not feb:
        b = next_
        next_ += 1
    if not fec:
        c = next_
        next_ += 1
    explicit = [code == 0xFF, feb == 15, fec == 15]
    found = [a, b, c]
    for k in range(3):          # in order a, b, c: each explicit one moves ``last``
        if explicit[k]:
            v = data[pos]
            pos += 1
            if v > 127:
                v, pos = _varint(data, v, pos)
            last = found[k] = (last + ((v >> 1) ^ -(v & 1))) & 0xFFFFFFFF
    return (*found, feb, fec, next_, last, pos)


def _fifo_pair(vertices, vertex, feb, fec):
    return vertices[(vertex - feb) & 15], vertices[(vertex - fec) & 15]


def _varint(data: bytes, lead: int, pos: int) -> tuple[int, int]:
    """The rest of an LEB128 value whose first byte ``lead`` had its top bit set (at most
    5 bytes in all, as the reference decoder reads)."""
    result, shift = lead & 127, 7
    for _ in range(4):
        byte = data[pos]
        pos += 1
        result |= (byte & 127) << shift
        shift += 7
        if byte < 128:
            break
    return result & 0xFFFFFFFF, pos


# -- mode 2: indices ----------------------------------------------------------------------

def decode_indices(data: bytes, count: int) -> np.ndarray:
    """(count,) uint32 indices of an INDICES stream."""
    buf = np.frombuffer(data, np.uint8)
    if len(buf) < 1 + count + 4:
        raise CodecError(f"{len(buf)} bytes cannot hold {count} indices and the 4-byte tail")
    if buf[0] & 0xF0 != 0xD0 or buf[0] & 0x0F > 1:
        raise CodecError(header_problem(buf, "0xd1 (indices)"))
    values = leb128(buf[1:len(buf) - 4], count)
    baseline = values & 1
    v = values >> 1
    deltas = (v >> 1) ^ (np.uint64(0) - (v & 1))
    out = np.empty(count, np.uint64)
    for b in (0, 1):
        chosen = baseline == b
        out[chosen] = np.cumsum(deltas[chosen], dtype=np.uint64)
    return (out & 0xFFFFFFFF).astype(np.uint32)


def leb128(body: np.ndarray, count: int) -> np.ndarray:
    """(count,) uint64 values of exactly ``count`` unsigned LEB128 numbers filling ``body``."""
    ends = np.flatnonzero(body < 128)
    if len(ends) != count or (count and ends[-1] != len(body) - 1):
        raise CodecError(f"the index data holds {len(ends)} numbers"
                         + ("" if len(ends) != count else " and trailing bytes")
                         + f", not the {count} indices")
    starts = np.concatenate([[0], ends[:-1] + 1])
    lengths = ends - starts + 1
    if lengths.max(initial=0) > 5:
        raise CodecError("an index delta longer than 5 bytes")
    within = np.arange(len(body)) - np.repeat(starts, lengths)
    parts = (body & 127).astype(np.uint64) << (7 * within).astype(np.uint64)
    return np.add.reduceat(parts, starts) & 0xFFFFFFFF if count else parts[:0]
