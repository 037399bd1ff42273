"""The validation pass: the parsed JSON checked on its own, before any buffer is read.

After :func:`validate` returns, code may index the JSON without re-checking what it
covers (the first problem found is raised as a FormatError at its JSON pointer):
- ``asset.version`` is "2.x" and ``asset.minVersion``, if any, at most "2.0";
- extensionsUsed/extensionsRequired are string arrays; every required extension is used
  and supported (extensions.py);
- every top-level array is an array of objects; every field listed in the check_*
  modules has its JSON type (integers are ints, never floats or booleans), its range
  and its enum value; numbers are finite;
- every index points at an existing object: accessor.bufferView, bufferView.buffer,
  sparse bufferViews, image.bufferView, texture.source/sampler, material textures,
  primitive attributes/indices/material/targets, node children/mesh/skin/camera, skin
  joints/skeleton/inverseBindMatrices, animation channel sampler/target node, sampler
  input/output, scene nodes and the top-level ``scene``;
- accessor data lies inside its bufferView and buffer, aligned (check_data.py);
- accessors have the types their uses need (usage.py, check_meshes.py,
  check_animations.py); the node hierarchy is a forest (check_graph.py);
- the implemented extensions' objects (their plug-ins' checks: extensions.py).
Not checked here, because they need the data: sparse indices' order and range, NaN or
infinite floats (both in accessors.py), buffers' real lengths, keyframe times' order
and index values against vertex counts (the loader's); compressed streams (decoded
when first read). What engines tolerate is no error here either: a skin's skeleton that
is not its joints' common root, keyframe times out of order (the loader's notices).
"""

from __future__ import annotations

import os
import re

from .check_animations import check_animations
from .check_assets import (check_cameras, check_images, check_materials, check_samplers,
                           check_textures)
from .check_data import check_accessors, check_buffer_views, check_buffers
from .check_graph import check_nodes, check_scenes
from .check_meshes import check_meshes, check_skins
from .extensions import check_extensions
from .fields import SINGULAR, Fields

_VERSION = re.compile(r"(0|[1-9][0-9]*)\.(0|[1-9][0-9]*)")


def validate(path: str | os.PathLike, root: dict) -> None:
    """Raise a FormatError for the first problem in glTF JSON ``root`` (from file ``path``)."""
    fields = Fields(path, root)
    _check_asset(fields)
    check_extensions(fields)
    for key in SINGULAR:
        for _, obj, ptr in fields.objects(root, "", key):
            fields.string(obj, ptr, "name")
    check_buffers(fields)
    check_buffer_views(fields)
    check_accessors(fields)
    check_images(fields)
    check_samplers(fields)
    check_textures(fields)
    check_materials(fields)
    check_cameras(fields)
    check_meshes(fields)
    check_skins(fields)
    parents = check_nodes(fields)
    check_scenes(fields, parents)
    check_animations(fields)


def _check_asset(fields) -> None:
    asset = fields.object(fields.root, "", "asset", required=True)
    version = fields.string(asset, "/asset", "version", required=True)
    match = _VERSION.fullmatch(version)
    if match is None:
        raise fields.error("/asset/version", f"{version!r} is not a version 'major.minor'")
    if match.group(1) != "2":
        raise fields.error("/asset/version", f"glTF {version} is not supported (only 2.x)")
    minimum = fields.string(asset, "/asset", "minVersion")
    if minimum is not None:
        low = _VERSION.fullmatch(minimum)
        if low is None:
            raise fields.error("/asset/minVersion", f"{minimum!r} is not a version 'major.minor'")
        if (int(low.group(1)), int(low.group(2))) > (int(match.group(1)), int(match.group(2))):
            raise fields.error("/asset/minVersion", f"{minimum} is newer than the version, "
                               f"{version}")
        if (int(low.group(1)), int(low.group(2))) > (2, 0):
            raise fields.error("/asset/minVersion", f"the file needs glTF {minimum}; this "
                               "loader implements 2.0")
