"""The byte layout of accessor data: component types, element shapes and sizes.

Shared by the validation pass, the decoder and the builder, so that all three agree on
the spec's tables (glTF 2.0, 3.6.2 Accessors, 3.6.2.4 Data Alignment).
"""

from __future__ import annotations

BYTE, UNSIGNED_BYTE, SHORT, UNSIGNED_SHORT, UNSIGNED_INT, FLOAT = 5120, 5121, 5122, 5123, 5125, 5126

COMPONENT_NAMES = {BYTE: "BYTE", UNSIGNED_BYTE: "UNSIGNED_BYTE", SHORT: "SHORT",
                   UNSIGNED_SHORT: "UNSIGNED_SHORT", UNSIGNED_INT: "UNSIGNED_INT", FLOAT: "FLOAT"}
COMPONENT_DTYPES = {BYTE: "<i1", UNSIGNED_BYTE: "<u1", SHORT: "<i2", UNSIGNED_SHORT: "<u2",
                    UNSIGNED_INT: "<u4", FLOAT: "<f4"}
COMPONENT_SIZES = {BYTE: 1, UNSIGNED_BYTE: 1, SHORT: 2, UNSIGNED_SHORT: 2, UNSIGNED_INT: 4,
                   FLOAT: 4}

# type -> (columns, rows): a SCALAR or VECn is one column of n rows.
TYPE_SHAPES = {"SCALAR": (1, 1), "VEC2": (1, 2), "VEC3": (1, 3), "VEC4": (1, 4),
               "MAT2": (2, 2), "MAT3": (3, 3), "MAT4": (4, 4)}

ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER = 34962, 34963


def components(type_: str) -> int:
    """Number of components of one element: 1 for SCALAR ... 16 for MAT4."""
    columns, rows = TYPE_SHAPES[type_]
    return columns * rows


def element_shape(type_: str) -> tuple[int, ...]:
    """One decoded element's shape: () for SCALAR, (n,) for VECn, (n, n) for MATn."""
    columns, rows = TYPE_SHAPES[type_]
    if columns > 1:
        return (rows, columns)
    return () if rows == 1 else (rows,)


def column_stride(type_: str, component_type: int) -> int:
    """Bytes from one matrix column to the next.

    Matrix columns start on 4-byte boundaries (3.6.2.4): a column of 2 BYTEs or 3 BYTEs is
    padded to 4 bytes, a column of 3 SHORTs to 8. Vectors and scalars are one unpadded column.
    """
    columns, rows = TYPE_SHAPES[type_]
    size = rows * COMPONENT_SIZES[component_type]
    if columns > 1:
        size = -(-size // 4) * 4
    return size


def element_size(type_: str, component_type: int) -> int:
    """Bytes of one element, matrix column padding included."""
    return TYPE_SHAPES[type_][0] * column_stride(type_, component_type)


def describe_format(component_type: int, normalized: bool) -> str:
    name = COMPONENT_NAMES.get(component_type, str(component_type))
    return f"{name} normalized" if normalized else name
