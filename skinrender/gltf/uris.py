"""The bytes behind a buffer's or image's ``uri``: a base64 data URI or a file beside the model.

Files from strangers must never make skinrender read anything outside their own folder, so a
URI is accepted only as a relative path (percent-encoded, RFC 3986) that stays inside the
glTF file's folder once ``..`` and symbolic links are resolved; absolute paths and every
scheme but ``data:`` (``file:``, ``http:`` ...) are refused.
"""

from __future__ import annotations

import base64
import binascii
import os
import re
from pathlib import Path
from urllib.parse import unquote

from ..errors import FormatError
from ..files import read_bytes

BUFFER_MEDIA_TYPES = ("application/octet-stream", "application/gltf-buffer")
_SCHEME = re.compile(r"^[A-Za-z][A-Za-z0-9+.\-]*:")


def read_uri(path: str, folder: Path, uri: str, where: str, media: str,
             size: int | None = None) -> bytes:
    """The bytes of ``uri`` (found at JSON pointer ``where`` of file ``path``).

    ``media`` is "buffer" (a data URI must be application/octet-stream or
    application/gltf-buffer) or "image" (image/...). ``size``, when given, is the exact
    length the data must have; a file of another size is refused before it is read.
    """
    if uri[:5].lower() == "data:":
        data = _data_uri(path, uri, where, media)
    else:
        data = _read_file(path, _resolve(path, folder, uri, where), uri, where, size)
    if size is not None and len(data) != size:
        raise FormatError(path, f"{_name(uri)} holds {len(data)} bytes, but byteLength says "
                          f"{size}", field=where)
    return data


def _data_uri(path, uri: str, where: str, media: str) -> bytes:
    header, comma, payload = uri[5:].partition(",")
    if not comma:
        raise FormatError(path, "data URI without a ',' before its data", field=where)
    params = header.split(";")
    mime = params[0].strip().lower()
    if media == "buffer" and mime not in BUFFER_MEDIA_TYPES:
        raise FormatError(path, f"a data URI of type '{mime}' is not a buffer (expected "
                          f"{' or '.join(BUFFER_MEDIA_TYPES)})", field=where)
    if media == "image" and not mime.startswith("image/"):
        raise FormatError(path, f"a data URI of type '{mime}' is not an image", field=where)
    if params[-1].strip().lower() != "base64":
        raise FormatError(path, "data URI is not base64 (';base64,' is missing)", field=where)
    try:
        return base64.b64decode(payload, validate=True)
    except (binascii.Error, ValueError) as e:
        raise FormatError(path, f"data URI: invalid base64 ({e})", field=where) from None


def _resolve(path, folder: Path, uri: str, where: str) -> Path:
    """The file a relative URI names, checked to lie inside ``folder``."""
    shown = _name(uri)
    if not uri:
        raise FormatError(path, "empty uri", field=where)
    if _SCHEME.match(uri):
        scheme = uri.split(":", 1)[0]
        raise FormatError(path, f"{shown}: only relative paths and data: URIs are allowed, "
                          f"not {scheme}:", field=where)
    if "?" in uri or "#" in uri:
        raise FormatError(path, f"{shown}: a URI with a query or fragment is not a file name",
                          field=where)
    try:
        relative = unquote(uri, errors="strict")
    except UnicodeDecodeError:
        raise FormatError(path, f"{shown}: percent-escapes that are not UTF-8",
                          field=where) from None
    if "\0" in relative:
        raise FormatError(path, f"{shown}: a NUL character in a file name", field=where)
    if relative.startswith(("/", "\\")) or os.path.isabs(relative):
        raise FormatError(path, f"{shown} is an absolute path; only paths relative to the "
                          "file's folder are allowed", field=where)
    base = folder.resolve()
    lexical = os.path.normpath(relative)
    if lexical == ".." or lexical.startswith(".." + os.sep):
        raise FormatError(path, f"{shown} leaves the file's folder", field=where)
    try:
        target = (base / relative).resolve()
    except (OSError, RuntimeError, ValueError) as e:  # a link loop, a name too long, a surrogate
        raise FormatError(path, f"{shown}: cannot resolve ({e})", field=where) from None
    if target != base and base not in target.parents:
        raise FormatError(path, f"{shown} leads out of the file's folder (through a "
                          "symbolic link)", field=where)
    return target


def _read_file(path, target: Path, uri: str, where: str, size: int | None) -> bytes:
    """The file's bytes through files.read_bytes (regular files of a bounded size), its
    problems told at the URI's pointer."""
    shown = _name(uri)
    try:
        data = read_bytes(target)
    except FormatError as e:
        raise FormatError(path, f"{shown}: {e.problem}", field=where) from None
    if size is not None and len(data) != size:
        raise FormatError(path, f"{shown} is {len(data)} bytes, but byteLength says {size}",
                          field=where)
    return data


def _name(uri: str) -> str:
    return repr(uri if len(uri) <= 60 else uri[:57] + "...")
