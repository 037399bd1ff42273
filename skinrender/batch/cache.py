"""A worker's loaded models: a model that many jobs use is parsed once per worker, and
parsed again when one of its files changes.

A model is known by its resolved path. It is kept with what identified each file its
load read (``Model.inputs``: device, inode, modification time and size, from the open
file as it was read) and, for a folder, the folder's own (a file added or renamed
there, a joints.txt say, changes its modification time); it is used again only while
every one is the same. Nothing here reads a model file: the loader does, through its
bounded reader (:mod:`..files`), so a FIFO or a link to /dev/zero named as a model
fails as the commands fail, at once. The least recently used model goes when more than
``size`` are held. A model that fails to load is not kept: the next job tries again and
gets the same one-line error.
"""

from __future__ import annotations

import os
from collections import OrderedDict
from pathlib import Path

MODELS_KEPT = 16


class ModelCache:
    """``load(name_or_path)``: like :func:`loading.load_model`, from memory when the same
    files were loaded before. ``loads`` counts the models really parsed."""

    def __init__(self, size: int = MODELS_KEPT):
        self.size = size
        self.loads = 0
        self._models: OrderedDict = OrderedDict()    # path -> (model, signature)

    def load(self, name_or_path):
        from ..loading import load_model, resolve_model
        from ..people.spec import as_spec, is_human

        if is_human(name_or_path):      # a person: known by its spec, built from no file
            return self._human(as_spec(name_or_path))
        path = resolve_model(name_or_path).resolve()
        key = str(path)
        kept = self._models.get(key)
        if kept is not None and kept[1] == current_signature(path, kept[0].inputs):
            self._models.move_to_end(key)
            return kept[0]
        self._models.pop(key, None)
        folder = folder_signature(path)      # before the load: a change during it shows
        model = load_model(name_or_path)     # as the command would: the same messages
        self.loads += 1
        self._models[key] = (model, (folder, tuple(read_signature(r) for r in model.inputs)))
        while len(self._models) > self.size:
            self._models.popitem(last=False)
        return model


    def _human(self, spec):
        """A person by its spec (its data is loaded once a process, :mod:`..people.data`)."""
        from ..loading import load_model

        kept = self._models.get(spec)
        if kept is None:
            kept = (load_model(spec), None)
            self.loads += 1
        self._models[spec] = kept
        self._models.move_to_end(spec)
        while len(self._models) > self.size:
            self._models.popitem(last=False)
        return kept[0]


def read_signature(read) -> tuple:
    """(path, device, inode, mtime_ns, size) of a file as it was read (a FileRead)."""
    return (read.path, read.device, read.inode, read.mtime_ns, read.size)


def current_signature(path: Path, inputs) -> tuple:
    """What :meth:`ModelCache.load` kept for the model at ``path`` read from ``inputs``,
    as the files are now (a file that is gone counts as None)."""
    return folder_signature(path), tuple(_stat(read.path) for read in inputs)


def folder_signature(path: Path) -> tuple | None:
    """A model folder's (device, inode, mtime_ns); None for a glTF file."""
    if not path.is_dir():
        return None
    try:
        status = os.stat(path)
    except OSError:
        return None
    return status.st_dev, status.st_ino, status.st_mtime_ns


def _stat(path: str) -> tuple | None:
    try:
        status = os.stat(path)
    except OSError:
        return None
    return (path, status.st_dev, status.st_ino, status.st_mtime_ns, status.st_size)
