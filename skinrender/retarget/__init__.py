"""Motion from another file: a BVH take or another glTF file's clip played on a model.

Joints are matched by name (:mod:`.matching`, with the conventions of :mod:`.conventions`
and a user's MAP.json, :mod:`.mapfile`). One rig in two files binds the clip by name as it
is (:mod:`.binding`); otherwise the motion is retargeted (:mod:`.plan`, :mod:`.clip`), as a
clip the frame loop samples like any other. :func:`.bake.bake` turns either into keyframes
for export.

Entry points: :func:`motion_clip`, :func:`match_joints`, :func:`read_map`,
:func:`describe`, :func:`bake`, :func:`key_times`.
"""

from __future__ import annotations

import numpy as np

from ..errors import SkinrenderError
from .bake import bake
from .binding import BoundClip, bind_by_name
from .clip import RetargetClip, on_the_ground
from .footlock import plan_foot_lock
from .mapfile import read_map
from .joints import candidate_joints, label
from .matching import JointMatch, Pair, describe, is_descendant, match_joints
from .plan import build_plan, key_times
from .rebase import RebasedClip

__all__ = ["BoundClip", "JointMatch", "Pair", "RebasedClip", "RetargetClip", "bake", "describe",
           "key_times", "match_joints", "motion_clip", "read_map", "source_clip"]


def source_clip(source, clip=None):
    """The clip of Model ``source`` that gives the motion: ``clip`` by name or index (as
    ``info`` lists them), its first clip when None; SkinrenderError when there is none."""
    if not source.clips:
        raise SkinrenderError(f"{label(source)}: no motion (the file has no clips)")
    if clip is None:
        return source.clips[0]
    try:
        return source.clip(clip)
    except KeyError:
        names = ", ".join(f"{i}: {c.name or '(unnamed)'}" for i, c in enumerate(source.clips))
        raise SkinrenderError(f"{label(source)}: no clip {clip!r} (its clips: {names})") from None


def hips_and_below(model, hips: int) -> np.ndarray:
    """(J,) the model's joints that retargeting moves: the hips and the joints below."""
    return np.array([n for n in candidate_joints(model).tolist()
                     if n == hips or is_descendant(model.skeleton.parents, n, hips)],
                    dtype=np.int64)


def motion_clip(model, source, clip=None, mapping: dict | None = None,
                foot_lock: bool = True):
    """The motion of Model ``source`` (its clip ``clip``, a name or an index; the first
    by default) as a clip of Model ``model``, and the JointMatch that says how.

    mapping: {source joint name: model joint name} pairs that override and complete the
    automatic matching (:func:`read_map` reads a MAP.json); foot_lock: hold the model's
    feet where the source's are planted (:mod:`.footlock`; retargeted clips only; False:
    the retargeted pose as it is). Returns (clip, match): a
    :class:`BoundClip` (a KeyframeClip on the model's nodes) when the two files share the
    rig (match.exact), a :class:`RebasedClip` when they share it but for its rest
    orientations (match.rebased: a model's own BVH export), else a :class:`RetargetClip`. Either samples the model's skeleton:
    ``clip.sample(model.skeleton, times)`` for (F,) seconds gives a LocalPose of F frames.
    """
    chosen = source_clip(source, clip)
    match = match_joints(source, model, mapping)
    if match.rebased:
        return RebasedClip.of(source, chosen, model, match.pairs), match
    if match.exact:
        return bind_by_name(source, chosen, model), match
    plan = build_plan(model, source, chosen, match)
    moved = hips_and_below(model, plan.target_hips)
    plan = on_the_ground(plan, model.skeleton, moved)
    if not foot_lock:
        return RetargetClip(plan, len(model.skeleton)), match
    # Locking moves the feet a little: the locked pose is put on the ground again.
    plan, feet = on_the_ground(plan, model.skeleton, moved,
                               plan_foot_lock(plan, model, match))
    return RetargetClip(plan, len(model.skeleton), feet), match
