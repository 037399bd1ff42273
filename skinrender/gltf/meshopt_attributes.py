"""The meshopt attribute codec (mode ATTRIBUTES, Appendix A of EXT_meshopt_compression and
KHR_meshopt_compression), decoded with numpy: byte deltas in groups of 16 elements.

Version 0 (header 0xa0, EXT's only one): each byte lane of a block has 2-bit group headers
choosing zero, 2-bit, 4-bit or whole-byte deltas, zigzag-coded, summed per byte.
Version 1 (0xa1, KHR's): a block first gives each byte lane a control (headers choosing
from {0, 1, 2, 4} bits or from {1, 2, 4, 8}, all zero, or the lane's bytes as they are),
and the tail gives each 4-byte channel how its deltas sum: per byte (zigzag), per 16-bit
word (zigzag) or per 32-bit word by XOR, after a rotation.

Where each group starts depends on the groups before it (a group's length grows with its
escaped bytes), so one pass in Python walks the group headers (a list lookup per group of
16 bytes); unpacking the groups, the running sums and XORs are done on whole arrays.
"""

from __future__ import annotations

import numpy as np

from .meshopt_stream import CodecError, header_problem

GROUP = 16                     # elements per group of byte deltas
TAIL_MIN = {0: 32, 1: 24}      # the tail (baseline, channel modes) is padded to this size
# What a group holds: nothing, 1-, 2- or 4-bit deltas with escapes, or 16 bytes.
ZERO, BITS1, BITS2, BITS4, BYTES = range(5)
GROUP_KINDS = {"v0": (ZERO, BITS2, BITS4, BYTES),     # by the group's 2-bit header
               0: (ZERO, BITS1, BITS2, BITS4),        # version 1, lane control 0
               1: (BITS1, BITS2, BITS4, BYTES)}       # version 1, lane control 1
ZERO_LANE, LITERAL_LANE = 2, 3                        # version 1's other lane controls
_ARANGE = np.arange(GROUP)
# For each byte value: how many of its 1-bit (2-bit, 4-bit) fields are the sentinel.
_ESCAPES = {1: np.array([bin(b).count("1") for b in range(256)], np.int64),
            2: np.array([sum(((b >> s) & 3) == 3 for s in (0, 2, 4, 6)) for b in range(256)],
                        np.int64),
            4: np.array([((b & 15) == 15) + ((b >> 4) == 15) for b in range(256)], np.int64)}
_PACKED = {BITS1: 2, BITS2: 4, BITS4: 8}              # bytes of packed fields per group
_UNZIGZAG = np.array([(b >> 1) ^ (0xFF if b & 1 else 0) for b in range(256)], np.uint8)


def block_elements(stride: int) -> int:
    """Elements per attribute block: min((8192 / byteStride) & ~15, 256)."""
    return min((8192 // stride) & ~15, 256)


def decode_attributes(data: bytes, count: int, stride: int) -> np.ndarray:
    """(count, stride) uint8: the elements of an attribute stream (version 0 or 1)."""
    buf = np.frombuffer(data, np.uint8)
    if len(buf) < 1 or buf[0] not in (0xA0, 0xA1):
        raise CodecError(header_problem(buf, "0xa0 or 0xa1 (attributes, version 0 or 1)"))
    version = int(buf[0]) & 1
    channels = stride // 4 if version else 0
    tail = max(stride + channels, TAIL_MIN[version])
    if len(buf) < 1 + tail:
        raise CodecError(f"{len(buf)} bytes cannot hold the header and the {tail}-byte tail")
    end = len(buf) - tail
    groups, literals, rows = _walk(buf, count, stride, version, end)
    deltas = np.zeros((-(-count // GROUP) * GROUP + block_elements(stride), stride), np.uint8)
    starts, kinds, first_rows, lanes = groups
    for kind in (BITS1, BITS2, BITS4, BYTES):
        chosen = kinds == kind
        if chosen.any():
            values = _unpack(buf, starts[chosen], kind)
            deltas[first_rows[chosen][:, None] + _ARANGE, lanes[chosen][:, None]] = values
    for pos, row, lane, n in literals:
        deltas[row:row + n, lane] = buf[pos:pos + n]
    deltas = deltas[rows]
    baseline = buf[len(buf) - stride - channels:len(buf) - channels]
    modes = buf[len(buf) - channels:] if channels else np.zeros(stride // 4, np.uint8)
    return _summed(deltas, baseline, modes)


def _walk(buf: np.ndarray, count: int, stride: int, version: int, end: int):
    """Where every group of every byte lane of every block starts, and what it holds.

    Returns ((starts, kinds, rows, lanes) per group: its first byte, its kind, the first
    row it fills in the block-aligned delta table, its byte lane; a zero group's entries
    too), the literal lanes (version 1) as (first byte, first row, lane, length), and the
    table's rows that are elements (blocks are padded to whole groups)."""
    padded = np.concatenate([buf, np.zeros(GROUP + 8, np.uint8)])
    positions = np.arange(len(buf))
    length = [0] * 5
    length[BYTES] = GROUP
    # Version 0 has no 1-bit groups: no table for them.
    for kind, bits in ((BITS1, 1), (BITS2, 2), (BITS4, 4))[1 - version:]:
        sums = np.concatenate([[0], np.cumsum(_ESCAPES[bits][padded])])
        size = _PACKED[kind]
        # A group's length if it started at each position: its packed fields and escapes.
        length[kind] = (size + sums[positions + size] - sums[positions]).tolist()
    data = buf.tobytes()
    size = block_elements(stride)
    starts, kinds, runs, literals, kept = [], [], [], [], []
    pos, row = 1, 0
    try:
        for first in range(0, count, size):
            n = min(size, count - first)
            group_count = (n + GROUP - 1) // GROUP
            header_size = (group_count + 3) // 4
            control = data[pos:pos + stride // 4] if version else b""
            pos += len(control)
            if len(control) != (stride // 4 if version else 0):
                raise IndexError
            for lane in range(stride):
                table = GROUP_KINDS["v0"]
                if version:
                    lane_control = (control[lane >> 2] >> ((lane & 3) << 1)) & 3
                    if lane_control == ZERO_LANE:
                        continue
                    if lane_control == LITERAL_LANE:
                        literals.append((pos, row, lane, n))
                        pos += n
                        continue
                    table = GROUP_KINDS[lane_control]
                header = data[pos:pos + header_size]
                pos += header_size
                runs.append((row, lane, group_count))
                for g in range(group_count):
                    kind = table[(header[g >> 2] >> ((g & 3) << 1)) & 3]
                    starts.append(pos)
                    kinds.append(kind)
                    if kind == BYTES:
                        pos += GROUP
                    elif kind:
                        pos += length[kind][pos]
            kept.append(np.arange(row, row + n))
            row += group_count * GROUP
    except IndexError:
        pos = len(buf) + 1      # ran past the data: told below
    if pos != end:
        raise CodecError(f"the groups of {count} elements of {stride} bytes end at byte {pos}, "
                         f"not where the tail starts ({end})")
    # Each run of a lane's groups: its first row, its lane, how many; group g of it fills
    # rows first + 16 g.
    first, lane, n = np.asarray(runs, np.int64).reshape(-1, 3).T
    within = np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)
    groups = (np.asarray(starts, np.int64), np.asarray(kinds, np.int64),
              np.repeat(first, n) + GROUP * within, np.repeat(lane, n))
    return groups, literals, np.concatenate(kept)


def _unpack(buf: np.ndarray, starts: np.ndarray, kind: int) -> np.ndarray:
    """(G, 16) deltas of the groups of one kind starting at ``starts``: the packed fields
    (1-bit ones least significant first, 2- and 4-bit ones most significant first), each
    sentinel replaced by the next byte after them, in order."""
    if kind == BYTES:
        return buf[starts[:, None] + _ARANGE]
    size = _PACKED[kind]
    bits = {BITS1: 1, BITS2: 2, BITS4: 4}[kind]
    shifts = {BITS1: np.arange(8), BITS2: np.array([6, 4, 2, 0]),
              BITS4: np.array([4, 0])}[kind].astype(np.uint8)
    packed = buf[starts[:, None] + np.arange(size)]
    sentinel = (1 << bits) - 1
    values = ((packed[:, :, None] >> shifts) & sentinel).reshape(-1, GROUP)
    escape = values == sentinel
    rank = np.cumsum(escape, axis=1) - 1
    extra = buf[np.where(escape, starts[:, None] + size + rank, 0)]
    return np.where(escape, extra, values).astype(np.uint8)


def _summed(deltas: np.ndarray, baseline: np.ndarray, modes: np.ndarray) -> np.ndarray:
    """(count, stride) uint8 elements from their (count, stride) deltas: each 4-byte
    channel by its mode (the low 4 bits; version 0's are all 0): 0, zigzag byte deltas
    summed per byte; 1, zigzag 16-bit deltas summed per word; 2, 32-bit words XORed in
    turn, each delta first rotated right by the mode's high 4 bits."""
    if not modes.any():                 # byte deltas throughout (all of version 0)
        return baseline + np.cumsum(_UNZIGZAG[deltas], axis=0, dtype=np.uint8)
    out = np.empty_like(deltas)
    for c, mode in enumerate(modes.tolist()):
        lanes = slice(4 * c, 4 * c + 4)
        kind, rotation = mode & 15, mode >> 4
        if kind > 2 or (kind < 2 and rotation):
            raise CodecError(f"channel {c} has mode 0x{mode:02x}, which is none of byte, "
                             "16-bit or rotated 32-bit deltas")
        base = baseline[lanes]
        if kind == 0:
            out[:, lanes] = base + np.cumsum(_UNZIGZAG[deltas[:, lanes]], axis=0,
                                             dtype=np.uint8)
        elif kind == 1:
            words = np.ascontiguousarray(deltas[:, lanes]).view("<u2")
            words = (words >> 1) ^ (np.uint16(0) - (words & 1))
            summed = base.view("<u2") + np.cumsum(words, axis=0, dtype=np.uint16)
            out[:, lanes] = summed.astype("<u2").view(np.uint8)
        else:
            words = np.ascontiguousarray(deltas[:, lanes]).view("<u4")[:, 0]
            if rotation:
                words = (words >> np.uint32(rotation)) | (words << np.uint32(32 - rotation))
            summed = base.view("<u4")[0] ^ np.bitwise_xor.accumulate(words)
            out[:, lanes] = summed.astype("<u4").view(np.uint8).reshape(-1, 4)
    return out
