"""Which glTF extensions the loader implements.

A file may only be loaded when every name in its ``extensionsRequired`` is implemented
(glTF 2.0, 3.12); extensions it merely uses are ignored. The layer above declares what it
implements with :func:`register_extension`; this layer implements none by itself.

A plug-in may hook three places: ``checks`` (the validation pass: its JSON objects, by
the kind of object they extend), ``buffer_view`` (the bytes of a bufferView that carries
its object: decompression) and ``accessors`` (accessors whose values it supplies itself,
such as the attributes of a Draco-compressed primitive). The document layer calls the
data hooks; the hooks never see more than the Document.
"""

from __future__ import annotations

SUPPORTED_EXTENSIONS: set[str] = set()

# Extensions whose presence changes what the validation pass accepts (see validate.py).
MESH_QUANTIZATION = "KHR_mesh_quantization"
ANIMATION_POINTER = "KHR_animation_pointer"


# What the implemented extensions check of their objects, by the kind of glTF object
# they extend ("textureInfo", "buffer", "bufferView", "primitive"):
# {kind: {name: check(fields, object, pointer, owner)}}, owner: the object extended.
EXTENSION_CHECKS: dict[str, dict] = {}
# name -> decode(doc, view index, its extension object) -> the view's bytes.
VIEW_DECODERS: dict[str, object] = {}
# name -> sources(doc) -> {accessor index: read() -> the accessor's values}.
ACCESSOR_SOURCES: dict[str, object] = {}


def register_extension(name: str, checks: dict | None = None, buffer_view=None,
                       accessors=None) -> None:
    """Declare extension ``name`` implemented, so that files requiring it load; ``checks``:
    {kind of object it extends: check(fields, its object, its pointer, owner)}, run by the
    validation pass wherever it sits (owner: the object it extends); ``buffer_view``: decode(doc, i, object), the bytes
    of bufferView ``i`` when it carries the extension's ``object``; ``accessors``:
    sources(doc) -> {accessor index: read()}, the accessors whose values the extension
    gives (read() returns them as the accessor layer would: float64 or int64)."""
    SUPPORTED_EXTENSIONS.add(name)
    for kind, check in (checks or {}).items():
        EXTENSION_CHECKS.setdefault(kind, {})[name] = check
    if buffer_view is not None:
        VIEW_DECODERS[name] = buffer_view
    if accessors is not None:
        ACCESSOR_SOURCES[name] = accessors


def check_extension_objects(fields, owner, ptr, kind: str) -> None:
    """The implemented extensions' objects in ``owner``'s ``extensions``, each checked by
    its plug-in (an unimplemented extension's object is not looked at)."""
    checks = EXTENSION_CHECKS.get(kind)
    extensions = fields.object(owner, ptr, "extensions") if checks else None
    for name, check in (checks or {}).items() if extensions is not None else ():
        obj = fields.object(extensions, f"{ptr}/extensions", name)
        if obj is not None:
            check(fields, obj, f"{ptr}/extensions/{name}", owner)


def check_extensions(fields) -> None:
    """extensionsUsed/extensionsRequired are arrays of distinct strings, every required one is
    also used and is supported."""
    root = fields.root
    used = _names(fields, root, "extensionsUsed")
    required = _names(fields, root, "extensionsRequired")
    for i, name in enumerate(required):
        where = f"/extensionsRequired/{i}"
        if name not in used:
            raise fields.error(where, f"{name} is required but not listed in extensionsUsed")
        if name not in SUPPORTED_EXTENSIONS:
            raise fields.error(where, f"{name} is required but not supported")


def _names(fields, root, key) -> list[str]:
    names = fields.array(root, "", key) or []
    for i, name in enumerate(names):
        if not isinstance(name, str):
            raise fields.error(f"/{key}/{i}", "must be an extension name (a string)")
        if name in names[:i]:
            raise fields.error(f"/{key}/{i}", f"{name} is listed twice")
    return names
