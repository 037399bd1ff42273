"""Wavefront OBJ, as far as a skinned mesh needs it.

Read: ``v`` (x y z, extra columns ignored), ``f`` with corners ``a``, ``a/b``, ``a//c``
or ``a/b/c`` and negative (relative) indices, polygons fan-triangulated. ``vt``, ``vn``,
comments, groups, smoothing, materials and other statements are ignored. Vertex i is the
i-th ``v`` line, always: vertices are never reordered, merged or dropped, because row i
of the skinning weights belongs to vertex i. Numbers are decimal with ASCII digits, and
coordinates at most 1e12 in magnitude; a leading byte-order mark is skipped.
"""

from __future__ import annotations

import os
import re

import numpy as np

from ..errors import FormatError
from ._text import MAX_COORDINATE, parse_float, read_text, shown, write_atomic_text

MAX_INDEX = 2 ** 62
INDEX = re.compile(r"[+-]?[0-9]+")     # ASCII digits: int() also takes "1_0" and "\u0663"


def read_obj(path: str | os.PathLike) -> tuple[np.ndarray, np.ndarray]:
    """Read an OBJ file.

    Returns:
        vertices: (V, 3) float64, in file order.
        faces: (F, 3) int64, zero-based triangle corners, counter-clockwise as in the file.
    """
    text = read_text(path)
    vertices: list[tuple[float, float, float]] = []
    triangles: list[tuple[int, int, int]] = []
    triangle_lines: list[int] = []
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0]
        words = line.split()
        if not words:
            continue
        keyword = words[0]
        if keyword == "v":
            if len(words) < 4:
                raise FormatError(path, f"vertex needs x y z, got {shown(line.strip())}",
                                  line=number)
            vertices.append(tuple(parse_float(path, w, number, "vertex coordinate",
                                              limit=MAX_COORDINATE) for w in words[1:4]))
        elif keyword == "f":
            corners = [_corner_index(path, w, number, len(vertices)) for w in words[1:]]
            if len(corners) < 3:
                raise FormatError(path, f"face needs at least 3 corners, got {len(corners)}",
                                  line=number)
            for k in range(1, len(corners) - 1):
                triangles.append((corners[0], corners[k], corners[k + 1]))
                triangle_lines.append(number)
    if not vertices:
        raise FormatError(path, "no vertices ('v' lines)")
    if not triangles:
        raise FormatError(path, "no faces ('f' lines)")
    vertex_array = np.array(vertices, dtype=np.float64)
    face_array = np.array(triangles, dtype=np.int64)
    out_of_range = np.flatnonzero((face_array >= len(vertices)).any(axis=1))
    if out_of_range.size:
        bad = int(out_of_range[0])
        index = int(face_array[bad].max()) + 1
        raise FormatError(path, f"face refers to vertex {index}, but the file has only "
                          f"{len(vertices)} vertices", line=triangle_lines[bad])
    return vertex_array, face_array


def _corner_index(path, word: str, line: int, vertices_so_far: int) -> int:
    """Zero-based vertex index of one face corner (``a``, ``a/b``, ``a//c``, ``a/b/c``)."""
    token = word.split("/", 1)[0]
    if not INDEX.fullmatch(token):
        raise FormatError(path, f"face corner {shown(word)} does not start with a vertex index",
                          line=line)
    if len(token.lstrip("+-").lstrip("0")) > 19:  # int() refuses thousands of digits
        digits = token if len(token) <= 30 else token[:30] + "..."
        raise FormatError(path, f"face refers to vertex {digits}, far beyond any vertex count",
                          line=line)
    index = int(token)
    if index == 0:
        raise FormatError(path, "face index 0 (OBJ indices start at 1)", line=line)
    if index < 0:
        resolved = vertices_so_far + index
        if resolved < 0:
            raise FormatError(path, f"relative face index {index} reaches before the first "
                              f"vertex ({vertices_so_far} defined so far)", line=line)
        return resolved
    if index > MAX_INDEX:  # no file holds that many vertices; int64 could not hold it
        raise FormatError(path, f"face refers to vertex {index}, far beyond any vertex count",
                          line=line)
    return index - 1


def format_obj(vertices: np.ndarray, faces: np.ndarray, normals: np.ndarray | None = None,
               header: str | None = None, normal_faces: np.ndarray | None = None) -> str:
    """OBJ text for (V, 3) vertices, (F, 3) zero-based faces and optional normals: (V, 3)
    one per vertex, or (M, 3) with ``normal_faces`` (F, 3) giving each corner's normal."""
    parts = [f"# {line}\n" for line in (header or "").splitlines()]
    parts.append(_rows("v %.9g %.9g %.9g\n", vertices))
    one_based = np.asarray(faces, dtype=np.int64) + 1
    if normals is not None:
        normal_index = one_based if normal_faces is None else \
            np.asarray(normal_faces, dtype=np.int64) + 1
        corners = np.stack([one_based, normal_index], axis=2).reshape(len(one_based), 6)
        parts.append(_rows("vn %.6g %.6g %.6g\n", normals))
        parts.append(_rows("f %d//%d %d//%d %d//%d\n", corners))
    else:
        parts.append(_rows("f %d %d %d\n", one_based))
    return "".join(parts)


def _rows(line_format: str, rows: np.ndarray) -> str:
    """One formatted line per row, in a single %-formatting call (no loop over rows)."""
    rows = np.asarray(rows)
    return (line_format * len(rows)) % tuple(rows.ravel().tolist())


def write_obj(path: str | os.PathLike, vertices: np.ndarray, faces: np.ndarray,
              normals: np.ndarray | None = None, header: str | None = None,
              normal_faces: np.ndarray | None = None) -> None:
    """Write an OBJ file atomically; vertex and face order are kept as given."""
    write_atomic_text(path, format_obj(vertices, faces, normals, header, normal_faces))
