"""A worker's loaded models: a model that many jobs use is parsed once per worker, and
parsed again when one of its files changes.

A model is known by its resolved path and the modification time and size of each file
it is read from: a folder's files, a glTF file and the buffers and images its JSON names
by relative URI (data URIs are inside it). The least recently used model goes when more
than ``size`` are held. A model that fails to load is not kept: the next job tries again
and gets the same one-line error.
"""

from __future__ import annotations

import json
import os
import struct
from collections import OrderedDict
from pathlib import Path
from urllib.parse import unquote, urlsplit

MODELS_KEPT = 16
GLB_MAGIC = b"glTF"


class ModelCache:
    """``load(name_or_path)``: like :func:`loading.load_model`, from memory when the same
    files were loaded before. ``loads`` counts the models really parsed."""

    def __init__(self, size: int = MODELS_KEPT):
        self.size = size
        self.loads = 0
        self._models: OrderedDict = OrderedDict()

    def load(self, name_or_path):
        from ..loading import load_model, resolve_model

        path = resolve_model(name_or_path).resolve()
        key = (str(path), signature(path))
        model = self._models.get(key)
        if model is not None:
            self._models.move_to_end(key)
            return model
        model = load_model(name_or_path)     # as the command would: the same messages
        self.loads += 1
        self._forget(str(path))
        self._models[key] = model
        while len(self._models) > self.size:
            self._models.popitem(last=False)
        return model

    def _forget(self, path: str) -> None:
        """Drop the earlier versions of a model whose files changed."""
        for key in [k for k in self._models if k[0] == path]:
            del self._models[key]


def signature(path: Path) -> tuple:
    """(name, mtime_ns, size) of every file the model at ``path`` is read from; a file
    that is missing counts as (name, None, None)."""
    return tuple((str(f), *_stat(f)) for f in model_files(path))


def model_files(path: Path) -> list[Path]:
    """The files a model folder or glTF file is read from (as far as a glance tells)."""
    if path.is_dir():
        from ..formats.folder import FOLDER_FILES

        return [path / name for name in FOLDER_FILES]
    return [path, *(path.parent / uri for uri in _external_uris(path))]


def _stat(path: Path) -> tuple:
    try:
        status = os.stat(path)
    except OSError:
        return None, None
    return status.st_mtime_ns, status.st_size


def _external_uris(path: Path) -> list[str]:
    """The relative URIs of the buffers and images of a .gltf or .glb file; none when its
    JSON cannot be read (loading it will say why)."""
    try:
        document = json.loads(_json_text(path))
    except (OSError, ValueError, struct.error):
        return []
    uris = []
    if isinstance(document, dict):
        for kind in ("buffers", "images"):
            entries = document.get(kind)
            for entry in entries if isinstance(entries, list) else []:
                uri = entry.get("uri") if isinstance(entry, dict) else None
                if isinstance(uri, str) and not urlsplit(uri).scheme:
                    uris.append(unquote(uri))
    return uris


def _json_text(path: Path) -> bytes:
    """A .gltf file's bytes, or a .glb file's JSON chunk."""
    with open(path, "rb") as f:
        head = f.read(20)
        if head[:4] != GLB_MAGIC:
            return head + f.read()
        length = struct.unpack("<I", head[12:16])[0]
        return f.read(length)
