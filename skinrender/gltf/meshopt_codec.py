"""EXT_meshopt_compression's bitstreams (Appendix A) and filters (Appendix B), decoded with
numpy: what the extension's bufferViews hold, back to the bytes the accessors read.

- :func:`decode_attributes` (mode ATTRIBUTES, header 0xa0): per-byte zigzag deltas in
  groups of 16 elements. Where each group starts depends on the groups before it (a
  group's length grows with its escaped bytes), so one pass in Python walks the group
  headers (a list lookup per group of 16 bytes); everything else, unpacking the groups,
  the deltas' running sums and the filters, is done on whole arrays.
- :func:`decode_triangles` (mode TRIANGLES, 0xe0/0xe1): the edge and vertex FIFOs make
  each triangle depend on the ones before; a tight loop, one step per triangle.
- :func:`decode_indices` (mode INDICES, 0xd0/0xd1): LEB128 deltas from two baselines;
  each baseline's indices are a running sum of its own deltas, so it is all arrays.

Every malformed stream is a :class:`CodecError` (a ValueError) that says what is wrong;
nothing here reads outside the bytes it is given.
"""

from __future__ import annotations

import numpy as np

MODES = ("ATTRIBUTES", "TRIANGLES", "INDICES")
FILTERS = ("NONE", "OCTAHEDRAL", "QUATERNION", "EXPONENTIAL")

GROUP = 16                     # elements per group of byte deltas
TAIL_MIN = 32                  # the attribute stream's tail: the baseline element, padded
_ARANGE = np.arange(GROUP)
# For each byte value: how many of its 2-bit (4-bit) fields hold the sentinel 3 (15).
_ESCAPES_2 = np.array([sum(((b >> s) & 3) == 3 for s in (0, 2, 4, 6)) for b in range(256)],
                      np.int64)
_ESCAPES_4 = np.array([((b & 15) == 15) + ((b >> 4) == 15) for b in range(256)], np.int64)
_UNZIGZAG = np.array([(b >> 1) ^ (0xFF if b & 1 else 0) for b in range(256)], np.uint8)


class CodecError(ValueError):
    """A compressed stream that does not decode; the message says why."""


def decode_buffer(data: bytes, count: int, stride: int, mode: str,
                  filter: str = "NONE") -> bytes:
    """The ``count * stride`` bytes a compressed bufferView stands for."""
    if mode == "ATTRIBUTES":
        elements = decode_attributes(data, count, stride)
        return apply_filter(elements, filter).tobytes()
    indices = decode_triangles(data, count) if mode == "TRIANGLES" else decode_indices(data, count)
    return indices.astype("<u2" if stride == 2 else "<u4").tobytes()


# -- mode 0: attributes ------------------------------------------------------------------

def block_elements(stride: int) -> int:
    """Elements per attribute block: min((8192 / byteStride) & ~15, 256)."""
    return min((8192 // stride) & ~15, 256)


def decode_attributes(data: bytes, count: int, stride: int) -> np.ndarray:
    """(count, stride) uint8: the elements of an attribute stream."""
    buf = np.frombuffer(data, np.uint8)
    if len(buf) < 1 or buf[0] != 0xA0:
        raise CodecError(_header(buf, "0xa0 (attributes, version 0)"))
    tail = max(stride, TAIL_MIN)
    if len(buf) < 1 + tail:
        raise CodecError(f"{len(buf)} bytes cannot hold the header and the {tail}-byte tail")
    end = len(buf) - tail
    starts, modes, rows, lanes, kept = _walk_groups(buf, count, stride, end)
    deltas = np.zeros((-(-count // GROUP) * GROUP + block_elements(stride), stride), np.uint8)
    for mode, unpack in ((1, _unpack_2bit), (2, _unpack_4bit), (3, _unpack_bytes)):
        chosen = modes == mode
        if chosen.any():
            values = unpack(buf, starts[chosen])
            deltas[rows[chosen][:, None] + _ARANGE, lanes[chosen][:, None]] = values
    baseline = buf[len(buf) - stride:]
    return baseline + np.cumsum(_UNZIGZAG[deltas[kept]], axis=0, dtype=np.uint8)


def _walk_groups(buf: np.ndarray, count: int, stride: int, end: int):
    """Where every group of every byte lane of every block starts, and its mode.

    Returns (starts, modes, rows, lanes, kept): per group its first byte, its mode 0..3,
    the first row it fills in the block-aligned delta table and its byte lane; kept:
    the table's rows that are elements (blocks are padded to whole groups)."""
    padded = np.concatenate([buf, np.zeros(GROUP + 8, np.uint8)])
    sums2 = np.concatenate([[0], np.cumsum(_ESCAPES_2[padded])])
    sums4 = np.concatenate([[0], np.cumsum(_ESCAPES_4[padded])])
    positions = np.arange(len(buf))
    # A group's length if it started at each position: its packed bits and escapes.
    length = [None, (4 + sums2[positions + 4] - sums2[positions]).tolist(),
              (8 + sums4[positions + 8] - sums4[positions]).tolist(), None]
    data = buf.tobytes()
    size = block_elements(stride)
    starts, modes, row_list, kept = [], [], [], []
    pos, row = 1, 0
    try:
        for first in range(0, count, size):
            n = min(size, count - first)
            groups = (n + GROUP - 1) // GROUP
            header_size = (groups + 3) // 4
            for lane in range(stride):
                header = data[pos:pos + header_size]
                pos += header_size
                for g in range(groups):
                    mode = (header[g >> 2] >> ((g & 3) << 1)) & 3
                    starts.append(pos)
                    modes.append(mode)
                    if mode == 3:
                        pos += GROUP
                    elif mode:
                        pos += length[mode][pos]
            row_list.append((row, groups))
            kept.append(np.arange(row, row + n))
            row += groups * GROUP
    except IndexError:
        pos = len(buf) + 1      # ran past the data: told below
    if pos != end:
        raise CodecError(f"the groups of {count} elements of {stride} bytes end at byte {pos}, "
                         f"not where the tail starts ({end})")
    rows, lanes = [], []
    for first_row, groups in row_list:
        rows.append(np.tile(first_row + GROUP * np.arange(groups), stride))
        lanes.append(np.repeat(np.arange(stride), groups))
    return (np.asarray(starts, np.int64), np.asarray(modes, np.int64),
            np.concatenate(rows), np.concatenate(lanes), np.concatenate(kept))


def _unpack_bytes(buf, starts) -> np.ndarray:
    return buf[starts[:, None] + _ARANGE]


def _unpack_2bit(buf, starts) -> np.ndarray:
    """(G, 16) deltas of 2-bit groups: 4 bytes, most significant bits first, then a byte
    for each sentinel 3 in order."""
    packed = buf[starts[:, None] + np.arange(4)]
    values = (packed[:, :, None] >> np.array([6, 4, 2, 0], np.uint8)) & 3
    return _escaped(buf, starts, values.reshape(-1, GROUP), 3, 4)


def _unpack_4bit(buf, starts) -> np.ndarray:
    packed = buf[starts[:, None] + np.arange(8)]
    values = (packed[:, :, None] >> np.array([4, 0], np.uint8)) & 15
    return _escaped(buf, starts, values.reshape(-1, GROUP), 15, 8)


def _escaped(buf, starts, values, sentinel, packed_size) -> np.ndarray:
    escape = values == sentinel
    rank = np.cumsum(escape, axis=1) - 1
    extra = buf[np.where(escape, starts[:, None] + packed_size + rank, 0)]
    return np.where(escape, extra, values).astype(np.uint8)


# -- filters -----------------------------------------------------------------------------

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


# -- mode 1: triangles --------------------------------------------------------------------

def decode_triangles(data: bytes, count: int) -> np.ndarray:
    """(count,) uint32 triangle-list indices of a TRIANGLES stream (index codec v0 or v1)."""
    triangles = count // 3
    if len(data) < 1 + triangles + 16:
        raise CodecError(f"{len(data)} bytes cannot hold {triangles} triangle codes and the "
                         "16-byte table")
    if data[0] & 0xF0 != 0xE0 or data[0] & 0x0F > 1:
        raise CodecError(_header(data, "0xe1 (triangles)"))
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
        raise CodecError(_header(buf, "0xd1 (indices)"))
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


def _header(buf, expected: str) -> str:
    if not len(buf):
        return "no data"
    return f"header byte 0x{int(buf[0]):02x} is not {expected}"
