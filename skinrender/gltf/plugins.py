"""The glTF extensions skinrender implements, each a small plug-in registered with the
document layer (so that files which require them load) and called where it applies.

- KHR_mesh_quantization: attributes stored as integers; the accessor layer decodes every
  component type, so nothing more is needed.
- KHR_texture_transform: offset, rotation and scale of a texture's UVs (and a texCoord
  override), applied to the base-colour texture's UV set when the mesh is loaded.
- KHR_draco_mesh_compression (:mod:`.draco`): a primitive's indices and attributes
  decoded from a Draco stream, in place of their accessors' bufferViews.
- EXT_meshopt_compression and KHR_meshopt_compression (:mod:`.meshopt`): bufferViews
  decoded from meshoptimizer's streams, in place of their bytes.
"""

from __future__ import annotations

import numpy as np

from . import draco, meshopt
from .extensions import register_extension

TEXTURE_TRANSFORM = "KHR_texture_transform"


def check_texture_transform(fields, transform: dict, ptr: str, info: dict) -> None:
    """A KHR_texture_transform object's fields, as the extension's schema has them."""
    fields.numbers(transform, ptr, "offset", length=2)
    fields.number(transform, ptr, "rotation")
    fields.numbers(transform, ptr, "scale", length=2)
    fields.integer(transform, ptr, "texCoord", minimum=0)


register_extension("KHR_mesh_quantization")
register_extension(TEXTURE_TRANSFORM, checks={"textureInfo": check_texture_transform})
register_extension(draco.NAME, checks={"primitive": draco.check_primitive},
                   accessors=draco.accessor_sources)
for name in meshopt.NAMES:
    register_extension(name, **meshopt.plug_ins(name))


def texture_set(info: dict) -> int:
    """The UV set a textureInfo reads: its texCoord, or KHR_texture_transform's override."""
    transform = info.get("extensions", {}).get(TEXTURE_TRANSFORM, {})
    return transform.get("texCoord", info.get("texCoord", 0))


def texture_uv(info: dict, texcoords: tuple[np.ndarray, ...]) -> tuple[int, np.ndarray | None]:
    """For a textureInfo ``info``: (the UV set it reads, that set's (V, 2) UVs after
    KHR_texture_transform, or None when the part lacks the set)."""
    transform = info.get("extensions", {}).get(TEXTURE_TRANSFORM)
    index = texture_set(info)
    if index >= len(texcoords):
        return index, None
    uv = texcoords[index]
    if transform is None:
        return index, uv
    return index, uv @ uv_matrix(transform)[:2, :2].T + uv_matrix(transform)[:2, 2]


def uv_matrix(transform: dict) -> np.ndarray:
    """(3, 3) T · R · S of a KHR_texture_transform, acting on (u, v, 1) columns."""
    ox, oy = transform.get("offset", (0.0, 0.0))
    sx, sy = transform.get("scale", (1.0, 1.0))
    c, s = np.cos(transform.get("rotation", 0.0)), np.sin(transform.get("rotation", 0.0))
    translation = np.array([[1.0, 0, ox], [0, 1, oy], [0, 0, 1]])
    rotation = np.array([[c, s, 0.0], [-s, c, 0], [0, 0, 1]])
    scale = np.diag([sx, sy, 1.0])
    return translation @ rotation @ scale
