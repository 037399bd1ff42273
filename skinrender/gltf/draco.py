"""KHR_draco_mesh_compression: a primitive's indices and attributes in a Draco stream.

The stream (in the extension's bufferView) is decoded once per primitive with DracoPy,
the binding of Google's decoder; each attribute is found by the unique id the
extension's ``attributes`` gives it, dequantized by Draco itself when Draco quantized it,
and then read as the primitive's accessor says (its componentType and normalized): the
same values, shapes and checks as a plain accessor. Vertices stay in the decoder's order,
the order three.js and every other tool see. Attributes the extension does not list
(morph targets, which Draco does not compress in glTF) are read from their bufferViews.
A stream that does not decode, or that holds other counts or shapes than the accessors
declare, is one line at the extension's pointer.
"""

from __future__ import annotations

import numpy as np

from .accessors import convert
from .layout import COMPONENT_DTYPES, COMPONENT_NAMES, FLOAT, components

NAME = "KHR_draco_mesh_compression"


def check_primitive(fields, draco: dict, ptr: str, primitive: dict) -> None:
    """The extension's object of one primitive: a bufferView, and an attribute id for
    some of the primitive's attributes (distinct ids)."""
    fields.index(draco, ptr, "bufferView", "bufferViews", required=True)
    ids = fields.object(draco, ptr, "attributes", required=True)
    seen = {}
    for name in ids:
        where = f"{ptr}/attributes/{name.replace('~', '~0').replace('/', '~1')}"
        value = fields.integer(ids, f"{ptr}/attributes", name, minimum=0)
        if name not in primitive.get("attributes", {}):
            raise fields.error(where, f"{name} is not an attribute of the primitive (the "
                               "extension's attributes must be some of the primitive's)")
        if value in seen:
            raise fields.error(where, f"Draco attribute id {value} is also {seen[value]}'s")
        seen[value] = name
    if "indices" not in primitive:
        raise fields.error(ptr, "the primitive has no indices accessor for the Draco "
                           "stream's triangles")


def accessor_sources(doc) -> dict:
    """{accessor index: read()} for the indices and attributes of every Draco primitive."""
    sources = {}
    for m, mesh in enumerate(doc.json.get("meshes", [])):
        for p, primitive in enumerate(mesh["primitives"]):
            draco = primitive.get("extensions", {}).get(NAME)
            if draco is None:
                continue
            stream = _Stream(doc, f"/meshes/{m}/primitives/{p}/extensions/{NAME}", draco)
            sources[primitive["indices"]] = lambda s=stream, a=primitive["indices"]: s.indices(a)
            for name, unique_id in draco["attributes"].items():
                sources[primitive["attributes"][name]] = (
                    lambda s=stream, n=name, u=unique_id, a=primitive["attributes"][name]:
                    s.attribute(n, u, a))
    return sources


class _Stream:
    """One primitive's Draco stream, decoded the first time something of it is read."""

    def __init__(self, doc, where: str, draco: dict):
        self.doc, self.where, self.draco = doc, where, draco
        self._mesh = None

    def mesh(self):
        if self._mesh is None:
            import DracoPy

            data = bytes(self.doc.buffer_view(self.draco["bufferView"]))
            try:
                mesh = DracoPy.decode(data)
            except Exception as e:      # DracoPy raises its own types, and ValueErrors
                raise self.doc.error(self.where, f"the Draco stream (bufferView "
                                     f"{self.draco['bufferView']}, {len(data)} bytes) does "
                                     f"not decode: {_reason(e)}") from None
            if not hasattr(mesh, "faces"):
                raise self.doc.error(self.where, "the Draco stream is a point cloud, not a "
                                     "triangle mesh")
            self._mesh = mesh
        return self._mesh

    def indices(self, accessor: int) -> np.ndarray:
        """The decoder's triangles, flat: the primitive's indices accessor."""
        faces = np.asarray(self.mesh().faces, dtype=np.int64).reshape(-1)
        count = self.doc.json["accessors"][accessor]["count"]
        if len(faces) != count:
            raise self.doc.error(self.where, f"the Draco stream holds {len(faces) // 3} "
                                 f"triangles ({len(faces)} indices), but accessor {accessor} "
                                 f"has count {count}")
        return faces

    def attribute(self, name: str, unique_id: int, accessor: int) -> np.ndarray:
        """Attribute ``name`` (Draco id ``unique_id``) as accessor ``accessor`` reads it."""
        mesh = self.mesh()
        found = [a for a in mesh.attributes if a.get("unique_id") == unique_id]
        if not found:
            held = ", ".join(str(a.get("unique_id")) for a in mesh.attributes) or "none"
            raise self.doc.error(f"{self.where}/attributes/{name}", f"the Draco stream has no "
                                 f"attribute with id {unique_id} (it has {held})")
        data = np.asarray(found[0]["data"])
        acc = self.doc.json["accessors"][accessor]
        width = components(acc["type"])
        if data.ndim == 1:
            data = data.reshape(-1, 1)
        if data.shape != (acc["count"], width):
            raise self.doc.error(f"{self.where}/attributes/{name}", f"the Draco stream holds "
                                 f"{data.shape[0]} values of {data.shape[1]} components, but "
                                 f"accessor {accessor} is {acc['count']} {acc['type']}")
        ctype = acc["componentType"]
        if ctype != FLOAT:
            if data.dtype.kind == "f":
                raise self.doc.error(f"{self.where}/attributes/{name}", "the Draco stream "
                                     f"holds floats, but accessor {accessor} is "
                                     f"{COMPONENT_NAMES[ctype]}")
            info = np.iinfo(COMPONENT_DTYPES[ctype])
            if data.size and (data.min() < info.min or data.max() > info.max):
                raise self.doc.error(f"{self.where}/attributes/{name}", f"Draco values "
                                     f"{data.min()}..{data.max()} do not fit accessor "
                                     f"{accessor}'s {COMPONENT_NAMES[ctype]}")
        raw = data.astype(COMPONENT_DTYPES[ctype])
        values = convert(raw, ctype, bool(acc.get("normalized", False)))
        return values.reshape((acc["count"],) if acc["type"] == "SCALAR" else (acc["count"], width))


def _reason(e: Exception) -> str:
    text = str(e).splitlines()[0] if str(e) else type(e).__name__
    return text if len(text) <= 100 else text[:97] + "..."
