"""SMPL-family body model files (SMPL, SMPL-H, SMPL-X) as plain numpy arrays: the
``.npz`` files of the smplx package and AMASS, and the original ``.pkl`` files, read
without chumpy or scipy.

The original pickles were written by Python 2 with chumpy arrays (``chumpy.ch.Ch``) and
a ``scipy.sparse`` joint regressor. chumpy no longer imports on numpy >= 1.24, and a
pickle may name any callable, so they are read by a restricted unpickler: it resolves
only numpy's array reconstruction, the builtins that plain containers need, and stand-ins
for chumpy's and scipy.sparse's classes, which keep the pickled state. A chumpy array
becomes its ``x`` (the array it wraps); a compressed sparse matrix is rebuilt dense from
its ``data``, ``indices`` and ``indptr``, as scipy would (duplicates summed). Anything
else a pickle names is refused, so that a stranger's file runs no code.
"""

from __future__ import annotations

import io
import lzma
import math
import os
import pickle
import zipfile
import zlib

import numpy as np

from ..errors import FormatError
from ..files import MAX_FILE_BYTES, read_bytes

# What reading an archive's member can raise, beyond its own format's errors: zipfile's
# own (an encrypted member is a RuntimeError, an unknown compression method a
# NotImplementedError) and its decompressors'.
ZIP_ERRORS = (OSError, EOFError, zipfile.BadZipFile, KeyError, RuntimeError,
              NotImplementedError, zlib.error, lzma.LZMAError)

# The keys a body model needs, and those a family adds.
REQUIRED = ("v_template", "shapedirs", "posedirs", "J_regressor", "weights",
            "kintree_table", "f")
OPTIONAL = ("hands_componentsl", "hands_componentsr", "hands_meanl", "hands_meanr")
JOINT_COUNTS = (24, 52, 55)      # SMPL, SMPL-H, SMPL-X


class _Stand_in:  # noqa: N801  (what a pickled class becomes)
    """A pickled object of an allowed foreign class: its class's name and its state."""

    kind = "object"

    def __init__(self, *args):
        self.args = args
        self.state = None

    def __setstate__(self, state):
        self.state = state


class _Chumpy(_Stand_in):
    kind = "chumpy"


class _Sparse(_Stand_in):
    kind = "sparse"


def _numpy_global(module: str, name: str):
    """numpy's reconstruction functions, wherever this numpy keeps them (numpy 2 moved
    numpy.core to numpy._core; pickles name the old place)."""
    import importlib

    for place in (module.replace("numpy.core", "numpy._core"), module):   # numpy 2's first
        try:
            return getattr(importlib.import_module(place), name)
        except (ImportError, AttributeError):
            continue
    raise pickle.UnpicklingError(f"{module}.{name} is not in this numpy")


class _NdarrayName:
    """What a pickle's ``numpy.ndarray`` becomes: the type that numpy's own pickles pass
    to ``_reconstruct``, never called (``ndarray((10**9, 3))`` would allocate 24 GB
    from a few bytes)."""

    def __call__(self, *args):
        raise pickle.UnpicklingError("numpy.ndarray called: an array made before its data")


_NDARRAY = _NdarrayName()


def _reconstruct(subtype, shape, dtype):
    """numpy's ``_reconstruct`` as its pickles call it: an empty ndarray, whose data then
    comes with its state (so no array is bigger than the pickle that holds it)."""
    if subtype is not _NDARRAY:
        raise pickle.UnpicklingError("_reconstruct of something other than numpy.ndarray")
    if not isinstance(shape, tuple) or math.prod(int(n) for n in shape) != 0:
        raise pickle.UnpicklingError(f"an array of shape {shape!r} made before its data")
    return _numpy_global("numpy.core.multiarray", "_reconstruct")(np.ndarray, shape, dtype)


def _bytearray(*args):
    """``bytearray`` of bytes or text only: ``bytearray(2**34)`` is 16 GB of zeros."""
    if args and not isinstance(args[0], (bytes, bytearray, str)):
        raise pickle.UnpicklingError("a bytearray of a size, not of data")
    return bytearray(*args)


def _reconstructor(cls, base, state):
    """copyreg's ``_reconstructor`` of a plain object only (what Python 2 pickled a
    chumpy or scipy object with): another base runs its ``__init__`` on ``state``."""
    import copyreg

    if base is not object:
        raise pickle.UnpicklingError("_reconstructor of a base other than object")
    return copyreg._reconstructor(cls, base, state)


NUMPY_GLOBALS = {("numpy.core.multiarray", "_reconstruct"), ("numpy.core.multiarray", "scalar"),
                 ("numpy._core.multiarray", "_reconstruct"),
                 ("numpy._core.multiarray", "scalar"), ("numpy", "ndarray"), ("numpy", "dtype"),
                 ("numpy.core.numeric", "_frombuffer"), ("numpy._core.numeric", "_frombuffer")}
BUILTINS = {"object": object, "tuple": tuple, "list": list, "dict": dict, "set": set,
            "frozenset": frozenset, "bytearray": _bytearray, "complex": complex}


class _RestrictedUnpickler(pickle.Unpickler):
    def find_class(self, module, name):
        if (module, name) in NUMPY_GLOBALS:
            if name == "ndarray":
                return _NDARRAY
            if name == "_reconstruct":
                return _reconstruct
            return _numpy_global(module, name)
        if module in ("copyreg", "copy_reg") and name == "_reconstructor":
            return _reconstructor
        if module in ("builtins", "__builtin__") and name in BUILTINS:
            return BUILTINS[name]
        if module == "chumpy" or module.startswith("chumpy."):
            return type(name, (_Chumpy,), {})
        if module.startswith("scipy.sparse") and name.endswith("_matrix"):
            return type(name, (_Sparse,), {})
        raise pickle.UnpicklingError(f"refused to load {module}.{name}")


def read_body_file(path: str | os.PathLike, data: bytes | None = None) -> dict[str, np.ndarray]:
    """A body model file (``.npz`` or ``.pkl``; its ``data`` where already read) ->
    {key: array} for the keys of REQUIRED and OPTIONAL (and SMPL-X's landmark arrays).
    FormatError naming the file and the key for a file that is no body model or whose
    arrays cannot be read."""
    data = read_bytes(path) if data is None else data
    if data[:4] == b"PK\x03\x04":
        arrays = _read_npz(path, data)
    else:
        arrays = _read_pickle(path, data)
    for key in REQUIRED:
        if key not in arrays:
            raise FormatError(path, f"no {key!r}: not a SMPL, SMPL-H or SMPL-X body model "
                              "(a body model has " + ", ".join(REQUIRED) + ")", field=key)
    return arrays


def npz_keys(path: str | os.PathLike, data: bytes) -> list[str]:
    """The array names of an .npz archive's bytes (FormatError when it is no archive)."""
    try:
        with zipfile.ZipFile(io.BytesIO(data)) as archive:
            members = archive.infolist()
    except (zipfile.BadZipFile, ValueError, OSError) as e:
        raise FormatError(path, f"not a readable .npz archive ({e})") from None
    # A zip bomb (a few MB that inflate to GBs) is refused from its directory, before
    # anything inflates: the archive may hold what a plain file may.
    inflated = sum(member.file_size for member in members)
    if inflated > MAX_FILE_BYTES:
        biggest = max(members, key=lambda member: member.file_size)
        raise FormatError(path, f"inflates to {inflated} bytes ({biggest.filename!r} "
                          f"{biggest.file_size}), beyond the limit of {MAX_FILE_BYTES}")
    return [m.filename[:-4] if m.filename.endswith(".npy") else m.filename for m in members]


def npz_array(path, archive, key: str) -> np.ndarray:
    """One array of an open np.load archive. An object array (some files keep a string
    so, as a pickle) goes through the restricted unpickler, never pickle's own."""
    _check_size(path, archive, key)
    try:
        return np.asarray(archive[key])
    except ValueError as e:
        if "pickle" in str(e):
            return _object_array(path, archive, key)
        raise FormatError(path, f"unreadable array ({e})", field=key) from None
    except ZIP_ERRORS as e:
        raise FormatError(path, f"unreadable array ({e})", field=key) from None


def _check_size(path, archive, key: str) -> None:
    """Refuse a member whose .npy header declares more (or fewer) numbers than the
    member holds, before numpy allocates what the header says."""
    names = set(archive.zip.namelist())
    try:      # np.load's names: "KEY.npy" is KEY, and a member without the suffix its name
        info = archive.zip.getinfo(f"{key}.npy" if f"{key}.npy" in names else key)
        with archive.zip.open(info) as member:
            version = np.lib.format.read_magic(member)
            read = (np.lib.format.read_array_header_1_0 if version == (1, 0)
                    else np.lib.format.read_array_header_2_0)
            shape, _, dtype = read(member)
            start = member.tell()
    except ValueError as e:
        raise FormatError(path, f"unreadable array ({e})", field=key) from None
    except ZIP_ERRORS as e:
        raise FormatError(path, f"unreadable array ({e})", field=key) from None
    if dtype.hasobject:
        return      # a pickle: read by the restricted unpickler, which makes no more
    declared = math.prod(shape) * dtype.itemsize
    if start + declared != info.file_size:
        raise FormatError(path, f"its header declares {' x '.join(map(str, shape))} {dtype} "
                          f"values ({declared} bytes), but the archive holds "
                          f"{info.file_size - start}", field=key)


def _object_array(path, archive, key: str) -> np.ndarray:
    """An .npy member holding a pickled object array, unpickled by the restricted
    unpickler (numpy, builtins and stand-ins only)."""
    try:
        with archive.zip.open(f"{key}.npy") as member:
            version = np.lib.format.read_magic(member)
            if version == (1, 0):
                np.lib.format.read_array_header_1_0(member)
            else:
                np.lib.format.read_array_header_2_0(member)
            value = _RestrictedUnpickler(member, encoding="latin1").load()
    except (pickle.UnpicklingError, ValueError, TypeError, AttributeError, IndexError,
            MemoryError, RecursionError, UnicodeDecodeError) + ZIP_ERRORS as e:
        raise FormatError(path, f"an object array that is not readable ({e})",
                          field=key) from None
    return np.asarray(value)


def _read_npz(path, data: bytes) -> dict[str, np.ndarray]:
    keys = npz_keys(path, data)
    wanted = [k for k in keys if k in REQUIRED + OPTIONAL or k.startswith(("lmk_", "dynamic_"))]
    with np.load(io.BytesIO(data), allow_pickle=False) as archive:
        return {key: npz_array(path, archive, key) for key in wanted}


def _read_pickle(path, data: bytes) -> dict[str, np.ndarray]:
    try:
        loaded = _RestrictedUnpickler(io.BytesIO(data), encoding="latin1").load()
    except (pickle.UnpicklingError, EOFError, ValueError, TypeError, AttributeError,
            IndexError, KeyError, MemoryError, RecursionError, UnicodeDecodeError) as e:
        raise FormatError(path, f"not a readable body model (.npz or .pkl): {e}") from None
    if not isinstance(loaded, dict):
        raise FormatError(path, f"a pickle of a {type(loaded).__name__}, not of a body "
                          "model's dict of arrays")
    arrays, sparse = {}, {}
    for key, value in loaded.items():
        if isinstance(key, bytes):
            key = key.decode("latin1")
        if isinstance(key, str) and (key in REQUIRED + OPTIONAL or key.startswith("lmk_")):
            if isinstance(value, _Sparse):
                sparse[key] = value
            else:
                arrays[key] = plain_array(path, key, value)
    # A sparse matrix is made dense only once its columns are known to be the vertices:
    # a few bytes can declare any shape.
    vertices = arrays.get("v_template")
    for key, value in sparse.items():
        shape = value.state.get("_shape", value.state.get("shape")) \
            if isinstance(value.state, dict) else None
        count = len(vertices) if vertices is not None and vertices.ndim else None
        if count is None:
            continue          # no v_template: the file is refused for that
        try:
            rows, cols = (int(n) for n in shape)
        except (TypeError, ValueError):
            rows = cols = None
        if cols is not None and (cols != count or rows > max(JOINT_COUNTS)):
            raise FormatError(path, f"a sparse matrix of shape {rows} x {cols}, expected "
                              f"at most {max(JOINT_COUNTS)} x {count} (one column a vertex "
                              "of v_template)", field=key)
        arrays[key] = sparse_to_dense(path, key, value.state)
    return arrays


def plain_array(path, key: str, value) -> np.ndarray:
    """A pickled value as a numpy array: a chumpy array's ``x``, a sparse matrix dense."""
    if isinstance(value, _Chumpy):
        state = value.state if isinstance(value.state, dict) else {}
        if "x" not in state:
            raise FormatError(path, "a chumpy expression, not a chumpy array (no 'x' in its "
                              "state): re-save the model without chumpy", field=key)
        if isinstance(state["x"], _Stand_in):      # a chumpy array wraps an array
            raise FormatError(path, "a chumpy array that wraps an object, not an array",
                              field=key)
        return plain_array(path, key, state["x"])
    if isinstance(value, _Sparse):
        return sparse_to_dense(path, key, value.state)
    if isinstance(value, _Stand_in):
        raise FormatError(path, "an object that is not an array", field=key)
    try:
        array = np.asarray(value)
    except (ValueError, TypeError) as e:
        raise FormatError(path, f"not an array ({e})", field=key) from None
    if array.dtype == object:
        raise FormatError(path, "not an array of numbers", field=key)
    return array


def sparse_to_dense(path, key: str, state) -> np.ndarray:
    """A pickled scipy CSC or CSR matrix's state -> the (rows, cols) dense array, entries
    of a repeated index summed (scipy's ``toarray``)."""
    if not isinstance(state, dict):
        raise FormatError(path, "a sparse matrix without its arrays", field=key)
    shape = state.get("_shape", state.get("shape"))
    form = state.get("format", "csc")
    try:
        rows, cols = (int(n) for n in shape)
        data = np.asarray(state["data"], dtype=np.float64)
        indices = np.asarray(state["indices"], dtype=np.int64)
        indptr = np.asarray(state["indptr"], dtype=np.int64)
    except (KeyError, TypeError, ValueError) as e:
        raise FormatError(path, f"a sparse matrix without its shape, data, indices or "
                          f"indptr ({e})", field=key) from None
    if isinstance(form, bytes):
        form = form.decode("latin1")
    if form not in ("csc", "csr"):
        raise FormatError(path, f"a sparse matrix in format {form!r} (csc and csr are read)",
                          field=key)
    outer, inner = (cols, rows) if form == "csc" else (rows, cols)
    if (len(indptr) != outer + 1 or indptr[0] != 0 or np.any(np.diff(indptr) < 0)
            or indptr[-1] != len(data) or len(indices) != len(data)
            or (len(indices) and (indices.min() < 0 or indices.max() >= inner))):
        raise FormatError(path, "a sparse matrix whose indices do not fit its shape "
                          f"{rows}x{cols}", field=key)
    dense = np.zeros((outer, inner))
    np.add.at(dense, (np.repeat(np.arange(outer), np.diff(indptr)), indices), data)
    return dense.T.copy() if form == "csc" else dense


def bounded_float64(path, key: str, array: np.ndarray) -> np.ndarray:
    """``array`` as float64, or a FormatError at ``key``: a value that is not finite, or
    one beyond MAX_COORDINATE in magnitude (what a BVH's or a model folder's numbers are
    held to)."""
    from ._text import MAX_COORDINATE

    with np.errstate(over="ignore"):   # a long double beyond float64: inf, refused below
        array = array.astype(np.float64)
    if not np.isfinite(array).all():
        raise FormatError(path, "holds a value that is not finite", field=key)
    beyond = np.abs(array) > MAX_COORDINATE
    if beyond.any():
        raise FormatError(path, f"{array[beyond][0]:g} is beyond the limit of "
                          f"{MAX_COORDINATE:g} in magnitude", field=key)
    return array
