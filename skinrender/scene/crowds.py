"""A crowd drawn from a seed (``--crowd N --models ... --motions DIR --seed S``, or a
scene file's ``crowd``): N characters, each a model and a motion drawn from the lists
(``human``: a different person each, ``--body random``), placed by
:func:`.crowd.place_crowd` so that no two footprints ever meet over the shot (a disc of a
quarter of the standing height, swept along the root's path), headings drawn with them.
The same seed draws the same crowd: every draw comes from one generator, in order.
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np

from ..errors import RetargetError, SkinrenderError
from .spec import CharacterSpec, SceneSpec

MODEL_SUFFIXES = (".glb", ".gltf")
MOTION_SUFFIXES = (".bvh", ".glb", ".gltf")
FOOTPRINT_SHARE = 0.25      # a footprint's radius, in standing heights (BEDLAM's 50 cm)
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


def draw_crowd(spec: SceneSpec, loader, fps=None, frames: int | None = None) -> SceneSpec:
    """``spec`` with its crowd drawn into characters (positions and headings placed so
    that no footprints meet in any frame of the shot that ``fps`` and ``frames`` make,
    see :func:`.build.scene_timeline`)."""
    from .build import ResolvedScene, scene_timeline

    crowd = spec.crowd
    rng = np.random.default_rng(crowd.seed)
    models = model_choices(crowd.models, loader)
    picked = [models[int(rng.integers(len(models)))] for _ in range(crowd.count)]
    bodies = [(crowd.body or "random", int(rng.integers(2 ** 31))) if model == "human"
              else (None, None) for model in picked]       # a different person each
    for model, (body, seed) in zip(picked, bodies):        # loaded before any motion is read
        loader.model(model, body=body, seed=seed)
    motions = motion_choices(crowd.motions)
    drawn = [CharacterSpec(model=model, motion=motions[int(rng.integers(len(motions)))],
                           body=body, seed=seed)
             for model, (body, seed) in zip(picked, bodies)]
    told: set = set()
    fitted = [fitted_character(c, motions, crowd.motions, loader, rng, told) for c in drawn]
    drawn = [spec for spec, _ in fitted]
    characters = [character for _, character in fitted]
    radii = np.array([FOOTPRINT_SHARE * standing_height(c.model) for c in characters])
    timeline = scene_timeline(ResolvedScene(tuple(characters), duration=spec.duration,
                                            fps=spec.fps), fps, frames)
    tracks = [hips_track(c, timeline.times()) for c in characters]
    from .crowd import place_crowd

    positions, headings = place_crowd(radii, [t - t[0] for t in tracks], rng, None)
    placed = tuple(dataclasses.replace(c, position=origin_for(p, h, t[0]), heading=float(h))
                   for c, p, h, t in zip(drawn, np.asarray(positions), np.asarray(headings),
                                         tracks))
    return dataclasses.replace(spec, characters=placed, crowd=None)


def fitted_character(spec: CharacterSpec, motions: list, folder, loader, rng, told: set):
    """(``spec``, its Character), or where the motion drawn cannot be retargeted onto the
    model (a take of another kind of skeleton among the folder's), the same with another
    of the folder's motions, tried in an order drawn from ``rng``, with a note on stderr
    (each note once: ``told`` holds those given); none fitting is one error naming the
    folder and the model."""
    from .build import _character

    try:
        return spec, _character(spec, loader)
    except RetargetError as e:
        failure = e
    if spec.motion is None:
        raise failure
    reason = str(failure).split(";")[0]       # the hint to pass --map is not for a crowd
    for i in rng.permutation(len(motions)):
        motion = motions[int(i)]
        if motion == spec.motion:
            continue
        other = dataclasses.replace(spec, motion=motion)
        try:
            character = _character(other, loader)
        except RetargetError:
            continue
        note = (f"{reason}; a character drawn to play it plays {Path(motion).name} "
                "instead")
        if note not in told:                      # once, however many draw it
            told.add(note)
            print(f"skinrender: note: {note}", file=sys.stderr)
        return other, character
    raise SkinrenderError(f"{folder}: none of its {len(motions)} motions can be retargeted "
                          f"onto {spec.model} (the first drawn: {reason})")


def standing_height(model) -> float:
    """The model's height at rest (its drawn vertices' extent along y)."""
    from ..animation import LocalPose
    from ..posing import Poser

    poser = Poser(model)
    pose = LocalPose.rest(model.skeleton)
    parts = poser.pose_frame(poser.world(pose), pose, 0)
    points = np.concatenate([p.vertices[part.drawn] for p, part in zip(parts, model.parts)])
    return float(np.ptp(points[:, 1])) if len(points) else 0.0


def origin_for(start: np.ndarray, heading: float, hips: np.ndarray) -> tuple[float, float]:
    """Where the model's origin goes so that its hips, at ``hips`` (2,) xz in its own
    frame at the first frame, start at ``start`` (2,) turned by ``heading`` degrees."""
    from .cast import placement_matrix

    turned = placement_matrix((0.0, 0.0), heading, 1.0)[:3, :3] @ [hips[0], 0.0, hips[1]]
    return float(start[0] - turned[0]), float(start[1] - turned[2])


def hips_track(character, times: np.ndarray) -> np.ndarray:
    """(F, 2) the character's hips' xz at the shot's (F,) ``times`` in its own frame,
    heading 0 (less its first row: the path :func:`.crowd.place_crowd` takes)."""
    from .build import hips_joint

    from ..posing import Poser

    poser = Poser(character.model)
    pose = character.clip.sample(character.model.skeleton, character.clip_times(times))
    node = character.model.joints[hips_joint(character.model)]
    return character.scale * poser.world(pose)[:, node, :, 3][:, [0, 2]]     # (F, 2)


def resolve(spec: SceneSpec, loader, fps=None, frames: int | None = None):
    """The ResolvedScene of ``spec``: its crowd, if it has one, drawn first, placed over
    the frames of the shot that ``fps`` and ``frames`` (the options', None: the file's)
    make; then every character loaded and its clip resolved
    (:func:`.build.resolve_characters`)."""
    from .build import resolve_characters

    if spec.crowd is not None and not spec.characters:
        spec = draw_crowd(spec, loader, fps, frames)
    return resolve_characters(spec, loader)
