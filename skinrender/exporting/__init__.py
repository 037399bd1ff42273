"""glTF 2.0 out: a Model with its rig and animation as one .glb, or a .gltf with its .bin.

skinrender's one glTF writer: ``skinrender export``, and the bundled fish, whose builder
(:mod:`..build.fish`) describes it as a Model. One module per concept, each adding to
one :class:`.gltf.GltfBuilder`: :mod:`.scene` (nodes and skins), :mod:`.meshes` (parts as
primitives, influences, morph targets), :mod:`.materials` (materials and textures, their
PNG bytes from :mod:`.png`), :mod:`.clips` (the walk and key poses of a folder model, or
a glTF source's own clips), :mod:`.files` (writing atomically).

A folder model becomes one node per joint (the rest TRS), a skin with A(j)^-1 as inverse
bind matrices, the skinned mesh on its own untransformed root node, a clip ``walk`` whose
frame k is frame k of ``skinrender walk``, and one single-key clip per key pose
(``pose1`` ...). A glTF source keeps its nodes, skins, parts and clips. The same model
and options give the same bytes.
"""

from __future__ import annotations

import os

from .. import __version__
from ..animation import KeyframeClip
from ..gltf import GltfBuilder
from ..model import Model
from .clips import Animations, add_key_pose_clips, add_source_clips, add_walk_clip
from .files import gltf_files, write_files
from .meshes import add_meshes
from .scene import add_nodes, add_scene, add_skins

__all__ = ["GENERATOR", "SUFFIXES", "build_gltf", "export_gltf", "gltf_files"]

GENERATOR = f"skinrender {__version__}"
SUFFIXES = (".glb", ".gltf")


def build_gltf(model: Model, frames: int = 60, fps: float = 30.0,
               cycles: float = 1.0, generator: str = GENERATOR) -> GltfBuilder:
    """The model as a glTF document. For a folder model: the walk of ``frames`` frames
    with ``cycles`` cycles, keyed at k / ``fps`` seconds, and its key poses; raises
    SkinrenderError (naming pose.dmat) when it has only its rest pose. A glTF source
    (or a model built in code as one, the bundled fish) keeps its own clips and ignores
    the walk options. ``generator``: the asset's generator (a bundled model's names its
    builder, not skinrender's version, so that it rebuilds byte for byte)."""
    builder = GltfBuilder(generator=generator)
    if model.kind == "folder":
        # Fail on a model with no walk before any other work.
        from ..scene.single import walk_clip

        walk_clip(model)
    add_nodes(builder, model.skeleton)
    add_skins(builder, model)
    meshes = add_meshes(builder, model)
    animations = Animations(builder)
    if model.kind == "folder":
        add_walk_clip(animations, model, frames, fps, cycles)
        add_key_pose_clips(animations, model)
        # Keyframe clips beside the walk: a motion baked onto the folder's joints.
        add_source_clips(animations, model, meshes.morph_nodes,
                         [c for c in model.clips if isinstance(c, KeyframeClip)])
    else:
        add_source_clips(animations, model, meshes.morph_nodes)
    add_scene(builder)
    return builder


def export_gltf(model: Model, path: str | os.PathLike, frames: int = 60, fps: float = 30.0,
                cycles: float = 1.0) -> list[str]:
    """Write the model to ``path`` (.glb, or .gltf with its buffer as a .bin beside it),
    atomically: on any failure nothing is written and existing files stay as they were.
    Returns the paths written."""
    builder = build_gltf(model, frames, fps, cycles)
    files = gltf_files(builder, path)
    write_files(files)
    return [os.fspath(p) for p, _ in files]
