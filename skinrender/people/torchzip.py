"""A torch ``state_dict`` saved by ``torch.save`` (a zip of ``data.pkl`` and raw little-
endian storages) read as numpy arrays, without torch: Anny keeps its population tables
so. Only what such a file needs is unpickled (ordered dicts, tensors rebuilt from their
storages); anything else is refused, so no code from the file runs."""

from __future__ import annotations

import io
import pickle
import zipfile
from collections import OrderedDict

import numpy as np

from ..errors import FormatError

STORAGES = {"DoubleStorage": "<f8", "FloatStorage": "<f4", "LongStorage": "<i8",
            "IntStorage": "<i4", "HalfStorage": "<f2", "ByteStorage": "u1",
            "BoolStorage": "?"}


class _Storage:
    def __init__(self, dtype: str):
        self.dtype = dtype


def _rebuild_tensor(storage, offset, size, stride, *rest):
    """A tensor as torch rebuilds it: ``size`` elements from ``offset`` with ``stride``
    (in elements) into the storage's flat array."""
    item = storage.itemsize
    return np.lib.stride_tricks.as_strided(storage[offset:], shape=tuple(size),
                                           strides=tuple(s * item for s in stride)).copy()


class _Unpickler(pickle.Unpickler):
    def __init__(self, data: bytes, archive: zipfile.ZipFile, prefix: str, name: str):
        super().__init__(io.BytesIO(data))
        self.archive, self.prefix, self.name = archive, prefix, name

    def find_class(self, module, name):
        if (module, name) == ("collections", "OrderedDict"):
            return OrderedDict
        if (module, name) == ("torch._utils", "_rebuild_tensor_v2"):
            return _rebuild_tensor
        if module == "torch" and name in STORAGES:
            return _Storage(STORAGES[name])
        raise FormatError(self.name, f"data.pkl: {module}.{name} is not part of a state dict")

    def persistent_load(self, pid):
        if not (isinstance(pid, tuple) and len(pid) == 5 and pid[0] == "storage"
                and isinstance(pid[1], _Storage)):
            raise FormatError(self.name, f"data.pkl: unknown persistent id {pid!r:.60}")
        try:
            raw = self.archive.read(f"{self.prefix}data/{pid[2]}")
        except KeyError:
            raise FormatError(self.name, f"no storage data/{pid[2]}") from None
        return np.frombuffer(raw, dtype=pid[1].dtype)


def read_state_dict(data: bytes, name: str) -> dict[str, np.ndarray]:
    """The zip's nested state dict flattened: {"module_key": array}."""
    try:
        archive = zipfile.ZipFile(io.BytesIO(data))
        pickles = [n for n in archive.namelist() if n.endswith("/data.pkl")]
        if len(pickles) != 1:
            raise FormatError(name, "not a torch.save zip (no one data.pkl)")
        prefix = pickles[0][:-len("data.pkl")]
        state = _Unpickler(archive.read(pickles[0]), archive, prefix, name).load()
    except (zipfile.BadZipFile, pickle.UnpicklingError, EOFError, ValueError) as e:
        raise FormatError(name, f"not a readable torch.save zip ({e})") from None
    flat = {}
    for module, tensors in state.items():
        for key, value in tensors.items():
            flat[f"{module}_{key}"] = np.asarray(value, dtype=np.float64)
    return flat
