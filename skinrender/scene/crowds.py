"""A crowd drawn from a seed (``--crowd N --models ... --motions DIR --seed S``, or a
scene file's ``crowd``): N characters, each a model and a motion drawn from the lists
(``human``: a different person each, ``--body random``), placed by
:func:`.crowd.place_crowd` so that no two footprints ever meet over the shot (a disc of a
quarter of the standing height, swept along the root's path), headings drawn with them.
The same seed draws the same crowd: every draw comes from one generator, in order.
"""

from __future__ import annotations

import dataclasses
import os
from pathlib import Path

import numpy as np

from ..errors import SkinrenderError
from .spec import CharacterSpec, SceneSpec

MODEL_SUFFIXES = (".glb", ".gltf")
MOTION_SUFFIXES = (".bvh", ".glb", ".gltf")
FOOTPRINT_SHARE = 0.25      # a footprint's radius, in standing heights (BEDLAM's 50 cm)
PATH_FPS = 30.0
# A file with clips whose meshes are all smaller than this is an animation library (its
# mesh, if any, a rig's bone display), not a character.
MIN_CHARACTER_VERTICES = 500


def is_character(model) -> bool:
    """Whether a model file in a --models folder is a character to draw: it has a mesh,
    and is not an animation library (clips, and only a bone display's few vertices)."""
    if not model.parts:
        return False
    return not (model.clips and all(len(p.vertices) < MIN_CHARACTER_VERTICES
                                    for p in model.parts))


def model_choices(names, loader) -> list[str]:
    """The models a crowd draws from: each name as it is, a folder's characters in
    order (its glTF files and model folders that have a mesh; animation-only files
    passed over)."""
    chosen = []
    for name in names:
        path = Path(name)
        if name == "human" or not path.is_dir() or (path / "mesh.obj").is_file():
            chosen.append(name)
            continue
        for entry in sorted(path.iterdir()):
            if entry.suffix.lower() in MODEL_SUFFIXES or (entry / "mesh.obj").is_file():
                try:
                    if is_character(loader.model(str(entry))):
                        chosen.append(str(entry))
                except SkinrenderError:
                    continue          # not a model: passed over as animation-only files are
    if not chosen:
        raise SkinrenderError(f"{', '.join(names)}: no models with a mesh to draw a crowd from")
    return chosen


def motion_choices(folder: str | None) -> list[str | None]:
    """The motion files in ``folder`` (sorted), or [None]: each model's own motion."""
    if folder is None:
        return [None]
    path = Path(folder)
    if not path.is_dir():
        raise SkinrenderError(f"{folder}: no such folder of motions")
    found = [str(p) for p in sorted(path.iterdir()) if p.suffix.lower() in MOTION_SUFFIXES]
    if not found:
        raise SkinrenderError(f"{folder}: no .bvh, .glb or .gltf motions in it")
    return found


def draw_crowd(spec: SceneSpec, loader) -> SceneSpec:
    """``spec`` with its crowd drawn into characters (positions and headings placed)."""
    from .build import _character

    crowd = spec.crowd
    rng = np.random.default_rng(crowd.seed)
    models = model_choices(crowd.models, loader)
    motions = motion_choices(crowd.motions)
    drawn = []
    for k in range(crowd.count):
        model = models[int(rng.integers(len(models)))]
        motion = motions[int(rng.integers(len(motions)))]
        body = seed = None
        if model == "human":          # a different person each, drawn from the seed
            body, seed = crowd.body or "random", int(rng.integers(2 ** 31))
        drawn.append(CharacterSpec(model=model, motion=motion, body=body, seed=seed))
    characters = [_character(c, loader) for c in drawn]
    radii = np.array([FOOTPRINT_SHARE * standing_height(c.model) for c in characters])
    paths = [root_path(c) for c in characters]
    from .crowd import place_crowd

    positions, headings = place_crowd(radii, paths, rng, None)
    placed = tuple(dataclasses.replace(c, position=(float(p[0]), float(p[1])),
                                       heading=float(h))
                   for c, p, h in zip(drawn, np.asarray(positions), np.asarray(headings)))
    return dataclasses.replace(spec, characters=placed, crowd=None)


def standing_height(model) -> float:
    """The model's height at rest (its drawn vertices' extent along y)."""
    from ..animation import LocalPose
    from ..posing import Poser

    poser = Poser(model)
    pose = LocalPose.rest(model.skeleton)
    parts = poser.pose_frame(poser.world(pose), pose, 0)
    points = np.concatenate([p.vertices[part.drawn] for p, part in zip(parts, model.parts)])
    return float(np.ptp(points[:, 1])) if len(points) else 0.0


def root_path(character) -> np.ndarray:
    """(F, 2) the character's hips' xz over its whole clip at PATH_FPS, relative to
    where they start, heading 0 (as :func:`.crowd.place_crowd` takes paths)."""
    from .build import hips_joint

    from ..posing import Poser

    duration = float(getattr(character.clip, "duration", 0.0))
    times = np.arange(max(1, int(np.ceil(duration * PATH_FPS)) + 1)) / PATH_FPS
    poser = Poser(character.model)
    pose = character.clip.sample(character.model.skeleton,
                                 character.clip_times(np.minimum(times, duration)))
    hips = poser.joint_positions(poser.world(pose))[:, hips_joint(character.model)]
    path = character.scale * hips[:, [0, 2]]
    return path - path[0]
