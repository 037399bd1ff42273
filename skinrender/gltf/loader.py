"""A glTF 2.0 file to the project's Model: the document read and validated by
:func:`.document.load_document`, then one small loader per concept (nodes, skins,
materials, meshes, animations); single-key clips pose1, pose2, ... (as ``skinrender
export`` writes them) become the model's key poses."""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np

from ..model import Model, Skeleton
from . import plugins  # noqa: F401  (registers the extensions skinrender implements)
from .animations import load_clips
from .document import load_document
from .materials import Materials
from .meshes import Parts
from .nodes import load_skeleton, scene_nodes
from .skins import load_skins, skeleton_hints


def load_gltf(path: str | os.PathLike) -> Model:
    """Load a .glb or .gltf file: every node, skin and clip; the default scene's primitives.

    A file with nothing to draw (no triangles in the default scene: an empty scene, points
    or lines only, an animation-only file) is a Model without parts, its nodes, skins and
    clips intact; what cannot use it says so (:meth:`Model.nothing_to_draw`)."""
    doc = load_document(path)
    skeleton = load_skeleton(doc)
    skins = load_skins(doc)
    materials = Materials(doc)
    parts = Parts(doc, materials, skins)
    in_scene = scene_nodes(doc)
    drawn = parts.for_nodes(in_scene)
    morph_targets = morph_target_counts(doc)
    notices = skeleton_hints(doc, skeleton.parents)
    clips = load_clips(doc, morph_targets, notices)
    notices = parts.notices + notices + outside_scene(skins, in_scene, skeleton)
    if not drawn and (skins or clips) and (skeleton.parents >= 0).any():
        # An animation-only file: its skeleton (a hierarchy, at least one bone) as bones.
        # A lone node, or points and lines alone, is nothing to draw.
        from ..bones import skeleton_bones

        skins, bones = skeleton_bones(skeleton, skins, source="bones")
        drawn, notices = [bones], notices + [BONES_NOTICE]
    return Model(skeleton=skeleton, skins=skins, parts=tuple(drawn), clips=clips,
                 key_poses=key_poses(skeleton, clips), name=Path(path).stem,
                 source=os.fspath(path), kind="gltf", info=materials.describe(),
                 notices=tuple(notices))


def morph_target_counts(doc) -> dict[int, int]:
    """node -> morph targets of the mesh it instances (the first primitive's count)."""
    counts = {}
    for n, node in enumerate(doc.json.get("nodes", [])):
        if "mesh" in node:
            primitives = doc.json["meshes"][node["mesh"]]["primitives"]
            counts[n] = len(primitives[0].get("targets", [])) if primitives else 0
    return counts


BONES_NOTICE = "no mesh to draw; its skeleton is drawn as bones"
POSE_CLIP = re.compile(r"pose([1-9][0-9]*)")


def key_poses(skeleton: Skeleton, clips) -> np.ndarray | None:
    """(P, N, 4) key poses from clips named pose1 .. poseP (as ``skinrender export``
    writes them): each clip one key of rotations only; a node without a channel keeps its
    rest rotation. P counts up from pose1 to the first number missing; None without pose1.
    """
    poses = {}
    for clip in clips:
        match = POSE_CLIP.fullmatch(clip.name)
        if match and clip.channels and int(match[1]) not in poses and all(
                c.path == "rotation" and len(c.times) == 1 for c in clip.channels):
            poses[int(match[1])] = clip
    count = 0
    while count + 1 in poses:
        count += 1
    if not count:
        return None
    rotations = np.broadcast_to(skeleton.rotations, (count,) + skeleton.rotations.shape).copy()
    for p in range(count):
        for channel in poses[p + 1].channels:
            rotations[p, channel.node] = channel.values[0]
    return rotations


def outside_scene(skins, in_scene: list[int], skeleton) -> list[str]:
    """A notice per skin with joints the drawn scene does not hold (the specification
    wants them in it; engines differ: skinrender poses them as the file's nodes say)."""
    notices, drawn = [], set(in_scene)
    for i, skin in enumerate(skins):
        outside = [int(j) for j in skin.joints if int(j) not in drawn]
        if outside:
            names = ", ".join(repr(skeleton.names[j]) for j in outside[:3])
            more = f" and {len(outside) - 3} more" if len(outside) > 3 else ""
            notices.append(f"skin {i} has {len(outside)} joint{'s' * (len(outside) > 1)} "
                           f"outside the scene ({names}{more}); posed as the file's nodes "
                           "say (the glTF specification wants them in the scene)")
    return notices
