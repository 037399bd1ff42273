"""A scene's set: a static glTF or OBJ environment (a room, a street), loaded as a model
that never moves: a glTF file's meshes at their rest pose, an OBJ file's mesh as one
rigid part in grey, smooth-shaded, its back faces culled (faces counter-clockwise seen
from the side that shows)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..errors import SkinrenderError


def load_set(path: str | os.PathLike):
    """The set at ``path`` (.gltf, .glb or .obj) as a Model with at least one part."""
    path = Path(path)
    if path.suffix.lower() == ".obj":
        model = obj_set(path)
    else:
        from ..loading import load_model

        model = load_model(path)
    if not model.parts:
        raise SkinrenderError(f"{path}: a set needs a mesh; this file has none")
    return model


def obj_set(path: Path):
    """An OBJ file's mesh as a Model: one node, one rigid part."""
    from ..files import recording
    from ..formats.obj import read_obj
    from ..model import GREY, MeshPart, Model, Skeleton
    from ..rig import compose
    from ..skinning import vertex_normals

    with recording() as reads:
        vertices, faces = read_obj(path)
    one, zero = np.ones((1, 3)), np.zeros((1, 3))
    rotation = np.array([[1.0, 0.0, 0.0, 0.0]])
    skeleton = Skeleton(names=("set",), parents=np.array([-1]), translations=zero,
                        rotations=rotation, scales=one,
                        rest_local=compose(zero, rotation, one))
    # One-sided, as glTF's default: the key light's shadow map then holds the set's
    # sides away from the light (see ..rendering.shadows), so it casts without shadowing
    # its own lit faces.
    # Vertex normals of its own (a part without them is drawn flat, as glTF says).
    part = MeshPart(vertices=vertices, faces=faces, material=GREY,
                    normals=vertex_normals(vertices, faces), smooth_normals=True, node=0,
                    name="set", source=path.name)
    return Model(skeleton=skeleton, skins=(), parts=(part,), name=path.stem,
                 source=str(path), kind="gltf", inputs=tuple(reads))
