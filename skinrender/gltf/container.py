"""The glTF containers: a binary .glb (header, JSON chunk, optional BIN chunk) or JSON text.

Which one a file is comes from its content, not its name: the GLB magic ``glTF``, else
JSON (glTF 2.0, 4.4 GLB File Format Specification). Nothing here looks inside the JSON
beyond its top level being an object; that is the validation pass's job.
"""

from __future__ import annotations

import json
import os
import re
import struct

from ..errors import FormatError

GLB_MAGIC = b"glTF"
CHUNK_JSON = 0x4E4F534A
CHUNK_BIN = 0x004E4942
HEADER = "GLB header"
_WHITE_SPACE = re.compile(rb"[ \t\r\n]*")


def parse_container(path: str | os.PathLike, data: bytes) -> tuple[dict, memoryview | None]:
    """(the parsed JSON object, the BIN chunk's bytes or None) of a .glb or .gltf file."""
    if data[:4] == GLB_MAGIC:
        return _parse_glb(path, memoryview(data))
    # JSON allows any amount of white space before the object: look past all of it.
    body = data[3:] if data.startswith(b"\xef\xbb\xbf") else data
    first = _WHITE_SPACE.match(body).end()      # no copy of a large file
    if body[first:first + 1] != b"{":
        raise FormatError(path, "not a glTF file: it starts with neither the GLB magic "
                          "'glTF' nor a JSON object")
    return parse_json(path, data), None


def _parse_glb(path, data: memoryview) -> tuple[dict, memoryview | None]:
    if len(data) < 12:
        raise FormatError(path, f"the file is {len(data)} bytes, shorter than the 12-byte "
                          "header", field=HEADER)
    _, version, length = struct.unpack_from("<4sII", data)
    if version != 2:
        raise FormatError(path, f"version {version}; only GLB version 2 (glTF 2.0) is "
                          "supported", field=HEADER)
    if length != len(data):
        problem = ("(truncated?)" if length > len(data)
                   else f"({len(data) - length} bytes of trailing data)")
        raise FormatError(path, f"says the file is {length} bytes, but it is {len(data)} "
                          f"{problem}", field=HEADER)
    chunks = _chunks(path, data)
    kind, body = chunks[0]
    if kind != CHUNK_JSON:
        raise FormatError(path, f"type 0x{kind:08X} is not JSON; the JSON chunk must come "
                          "first", field="chunk 0")
    # Padding is spaces by the spec; old writers used NULs, which hide no information.
    text = bytes(body).rstrip(b"\x00")
    root = parse_json(path, text, field="chunk 0 (JSON)")
    binary = None
    for i, (kind, body) in enumerate(chunks[1:], start=1):
        if kind == CHUNK_JSON:
            raise FormatError(path, "a second JSON chunk", field=f"chunk {i}")
        if kind == CHUNK_BIN:
            if i != 1:
                raise FormatError(path, "the BIN chunk must come right after the JSON chunk",
                                  field=f"chunk {i}")
            binary = body
        # Chunks of other types are to be ignored (4.4.3.1).
    return root, binary


def _chunks(path, data: memoryview) -> list[tuple[int, memoryview]]:
    chunks, offset = [], 12
    while offset < len(data):
        where = f"chunk {len(chunks)}"
        if len(data) - offset < 8:
            raise FormatError(path, f"truncated chunk header ({len(data) - offset} of 8 bytes)",
                              field=where)
        length, kind = struct.unpack_from("<II", data, offset)
        if length % 4:
            raise FormatError(path, f"length {length} is not a multiple of 4 (chunks are "
                              "padded to 4 bytes)", field=where)
        if length > len(data) - offset - 8:
            raise FormatError(path, f"length {length} runs past the end of the file (only "
                              f"{len(data) - offset - 8} bytes follow its header)", field=where)
        chunks.append((kind, data[offset + 8: offset + 8 + length]))
        offset += 8 + length
    if not chunks:
        raise FormatError(path, "no chunks after the header (a GLB needs a JSON chunk)",
                          field=HEADER)
    return chunks


def parse_json(path, data: bytes, field: str | None = None) -> dict:
    """Parse glTF JSON text; errors name the line and column (inside the chunk for a GLB)."""
    if data.startswith(b"\xef\xbb\xbf"):
        data = data[3:]
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        line, column = _line_column(data, e.start)
        raise _json_error(path, field, line, column,
                          f"not UTF-8 text (byte 0x{data[e.start]:02X})") from None
    try:
        root = json.loads(text, parse_constant=_no_constant)
    except json.JSONDecodeError as e:
        raise _json_error(path, field, e.lineno, e.colno, f"invalid JSON: {e.msg}") from None
    except _Constant as e:
        raise FormatError(path, f"invalid JSON: {e.args[0]} is not a JSON number",
                          field=field) from None
    except RecursionError:
        raise FormatError(path, "invalid JSON: nested too deeply", field=field) from None
    except ValueError as e:  # e.g. an integer literal of thousands of digits
        raise FormatError(path, f"invalid JSON: {e}", field=field) from None
    if not isinstance(root, dict):
        raise FormatError(path, "the JSON must be an object at the top level",
                          field=field or "/")
    return root


class _Constant(ValueError):
    pass


def _no_constant(name: str):
    # Python's json accepts NaN and Infinity, which JSON (and so glTF) does not have.
    raise _Constant(name)


def _line_column(data: bytes, offset: int) -> tuple[int, int]:
    line = data.count(b"\n", 0, offset) + 1
    line_start = data.rfind(b"\n", 0, offset) + 1
    return line, len(data[line_start:offset].decode("utf-8", "replace")) + 1


def _json_error(path, field, line, column, problem) -> FormatError:
    if field is None:  # a .gltf: the compiler convention path:line: ...
        return FormatError(path, f"column {column}: {problem}", line=line)
    return FormatError(path, f"line {line}, column {column}: {problem}", field=field)
