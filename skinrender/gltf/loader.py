"""A glTF 2.0 file to the project's Model: the document read and validated by
:func:`.document.load_document`, then one small loader per concept (nodes, skins,
materials, meshes, animations)."""

from __future__ import annotations

import os
from pathlib import Path

from ..model import Model
from . import plugins  # noqa: F401  (registers the extensions skinrender implements)
from .animations import load_clips
from .document import load_document
from .materials import Materials
from .meshes import Parts
from .nodes import load_skeleton, scene_nodes
from .skins import load_skins


def load_gltf(path: str | os.PathLike) -> Model:
    """Load a .glb or .gltf file: every node, skin and clip; the default scene's primitives."""
    doc = load_document(path)
    skeleton = load_skeleton(doc)
    skins = load_skins(doc)
    materials = Materials(doc)
    parts = Parts(doc, materials, skins)
    drawn = parts.for_nodes(scene_nodes(doc))
    morph_targets = morph_target_counts(doc)
    clips = load_clips(doc, morph_targets)
    return Model(skeleton=skeleton, skins=skins, parts=tuple(drawn), clips=clips,
                 key_poses=None, name=Path(path).stem, source=os.fspath(path), kind="gltf",
                 info=materials.describe(), notices=tuple(parts.notices))


def morph_target_counts(doc) -> dict[int, int]:
    """node -> morph targets of the mesh it instances (the first primitive's count)."""
    counts = {}
    for n, node in enumerate(doc.json.get("nodes", [])):
        if "mesh" in node:
            primitives = doc.json["meshes"][node["mesh"]]["primitives"]
            counts[n] = len(primitives[0].get("targets", [])) if primitives else 0
    return counts
