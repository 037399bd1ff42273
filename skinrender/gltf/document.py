"""A glTF file opened and validated: its JSON, and its buffers, accessors and images on demand.

:func:`load_document` reads a .glb or .gltf (told apart by content), runs the validation
pass and returns a :class:`Document`. Buffers, bufferViews, accessors and images are read
the first time they are asked for and cached by index, one small reader per concept.
Every problem is a FormatError naming the file and the JSON pointer.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..errors import FormatError
from ..files import read_bytes
from .accessors import check_finite, decode_accessor
from .container import parse_container
from .extensions import ACCESSOR_SOURCES, VIEW_DECODERS
from ..formats._text import printable
from .images import decode_image, image_size
from .uris import read_uri
from .validate import validate


def load_document(path: str | os.PathLike) -> Document:
    """Read, parse and validate the glTF file at ``path``."""
    data = read_bytes(path)       # a regular file, of a bounded size
    root, binary = parse_container(path, data)
    validate(path, root)
    return Document(path, root, binary)


class Document:
    """A validated glTF document.

    ``path`` (Path) and ``folder`` (where relative URIs resolve), ``json`` (the parsed,
    validated dict: index it freely where validate.py's checks cover), ``bin`` (a GLB's BIN
    chunk or None).
    """

    def __init__(self, path: str | os.PathLike, root: dict, binary: memoryview | None = None):
        self._name = os.fspath(path)
        self.path = Path(path)
        self.folder = self.path.parent
        self.json = root
        self.bin = binary
        self._buffers: dict[int, memoryview] = {}
        self._views: dict[int, memoryview] = {}
        self._accessors: dict[int, np.ndarray] = {}
        self._sources: dict | None = None
        self._images: dict[int, np.ndarray] = {}

    @property
    def extensions_used(self) -> list[str]:
        return list(self.json.get("extensionsUsed", []))

    @property
    def extensions_required(self) -> list[str]:
        return list(self.json.get("extensionsRequired", []))

    def error(self, pointer: str, problem: str) -> FormatError:
        """The project's one-line error for a problem at JSON ``pointer`` of this file."""
        return FormatError(self._name, printable(problem), field=printable(pointer or "/"))

    def buffer(self, i: int) -> memoryview:
        """Buffer ``i``'s bytes: the GLB BIN chunk, a data URI or a file beside this one."""
        if i not in self._buffers:
            self._buffers[i] = self._read_buffer(_check(self, "buffers", i))
        return self._buffers[i]

    def _read_buffer(self, i: int) -> memoryview:
        buf, where = self.json["buffers"][i], f"/buffers/{i}"
        size = buf["byteLength"]
        if "uri" in buf:
            data = read_uri(self._name, self.folder, buf["uri"], f"{where}/uri", "buffer", size)
            return memoryview(data)
        if i != 0 or self.bin is None:
            raise self.error(where, "has no uri; only the first buffer of a .glb with a BIN "
                             "chunk may leave it out" + (" (this file has none)"
                                                         if i == 0 else ""))
        # The BIN chunk is padded to 4 bytes, so it may exceed byteLength by up to 3.
        if not size <= len(self.bin) <= size + 3:
            raise self.error(f"{where}/byteLength", f"{size}, but the GLB BIN chunk holds "
                             f"{len(self.bin)} bytes")
        return self.bin[:size]

    def buffer_view(self, i: int) -> memoryview:
        """The bytes of bufferView ``i``: a view into its buffer, not a copy, or (for a
        view an implemented extension compresses) its bytes decoded once."""
        view = self.json["bufferViews"][_check(self, "bufferViews", i)]
        if i in self._views:
            return self._views[i]
        for name, obj in view.get("extensions", {}).items():
            if name in VIEW_DECODERS:
                data = memoryview(VIEW_DECODERS[name](self, i, obj))
                self._views[i] = data
                return data
        start = view.get("byteOffset", 0)
        return self.buffer(view["buffer"])[start:start + view["byteLength"]]

    def accessor(self, i: int) -> np.ndarray:
        """Accessor ``i`` decoded (read-only; shapes and types in accessors.py): SCALAR
        (count,), VECn (count, n), MATn (count, n, n) with m[k] @ column_vector; float64
        for FLOAT and normalized integers, int64 for other integers."""
        if i not in self._accessors:
            i = _check(self, "accessors", i)
            if self._sources is None:
                self._sources = {}
                for sources in ACCESSOR_SOURCES.values():
                    self._sources.update(sources(self))
            if i in self._sources:
                values = self._sources[i]()
                if values.dtype.kind == "f":
                    check_finite(self, i, values)
                values.flags.writeable = False
            else:
                values = decode_accessor(self, i)
            self._accessors[i] = values
        return self._accessors[i]

    def image(self, i: int, factor: int = 1) -> np.ndarray:
        """Image ``i`` decoded to (H, W, 4) uint8 RGBA (read-only); with ``factor``, each
        side divided by it (block means) and not kept here (images.LazyImage keeps it)."""
        if factor != 1:
            return self._read_image(_check(self, "images", i), factor)
        if i not in self._images:
            self._images[i] = self._read_image(_check(self, "images", i))
        return self._images[i]

    def image_size(self, i: int) -> tuple[int, int]:
        """(width, height) of image ``i``, from its header (nothing decoded)."""
        i = _check(self, "images", i)
        if i in self._images:
            return self._images[i].shape[1], self._images[i].shape[0]
        try:
            return image_size(self.image_bytes(i))
        except ValueError as e:
            raise self.error(f"/images/{i}", f"does not decode as an image: {e}") from None

    def _read_image(self, i: int, factor: int = 1) -> np.ndarray:
        try:
            pixels = decode_image(self.image_bytes(i), factor)
        except ValueError as e:
            raise self.error(f"/images/{i}", f"does not decode as an image: {e}") from None
        pixels.flags.writeable = False
        return pixels

    def image_bytes(self, i: int) -> bytes:
        """Image ``i``'s encoded bytes, from its bufferView or its URI."""
        image, where = self.json["images"][i], f"/images/{i}"
        if "bufferView" in image:
            return bytes(self.buffer_view(image["bufferView"]))
        return read_uri(self._name, self.folder, image["uri"], f"{where}/uri", "image")


def _check(doc: Document, collection: str, i: int) -> int:
    size = len(doc.json.get(collection, ()))
    if not (isinstance(i, (int, np.integer)) and 0 <= i < size):
        raise IndexError(f"{collection}[{i}] does not exist in {doc.path} (it has {size})")
    return int(i)
