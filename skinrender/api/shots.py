"""The Shot that a render's options describe for one model (a still, a clip, the motion or
the walk), the View it is seen as and the part labels it asks for: what
``skinrender.render`` of a model hands to the frame loop (a scene's Shot comes from
:mod:`..scene.build`)."""

from __future__ import annotations

import os

from ..errors import SkinrenderError
from .choices import check_playable, joint_index, pick_clip
from .motion import options_motion
from .options import REST, OptionError, RenderOptions

WALK_FRAMES = 60        # the walk's frames when none are asked for


def shot_for(model, options: RenderOptions, motion=None):
    """The Shot that ``options`` describe for ``model``: a still (a key pose, a point of
    the walk, an instant of a clip or of the motion, the rest pose), a clip or the motion
    from its start to its end, or, with neither, the walk of a model with key poses (else
    its first clip). ``motion``: the options' motion resolved for the model (a
    :class:`.motion.Motion`)."""
    from ..scene import single

    if options.motion is not None and motion is None:
        motion = options_motion(model, options)
    if motion is not None:
        model = motion.model_for(model)
    view = view_for(model, options)
    if options.pose == REST:
        return single.bind_pose_shot(model, view)
    if options.pose is not None:
        if options.pose > model.pose_count:
            have = f"poses 1..{model.pose_count}" if model.pose_count else "no key poses"
            raise OptionError("pose", f"{model.name} has {have}, not {options.pose}")
        return single.key_pose_shot(model, options.pose, view)
    if options.t is not None:
        return single.walk_point_shot(model, options.t, view)
    clip = motion.clip if motion is not None else \
        None if options.clip is None else pick_clip(model, options.clip)
    if options.at is not None:       # a still of the clip, the motion, or the first clip
        clip = clip or pick_clip(model, 0)
        return single.clip_instant_shot(model, clip, options.at, view, float(options.fps))
    if clip is not None:
        _no_cycles(options)
        check_playable(clip, options)
        return single.play_shot(model, clip, view, float(options.fps), options.frames)
    if single.key_pose_walk(model) is not None:
        return single.walk_shot(model, options.frames or WALK_FRAMES, options.cycles, view,
                                  float(options.fps))
    if not model.clips:
        raise OptionError("clip", f"{model.name} has no key poses to walk between and no "
                          "animation clips")
    _no_cycles(options)
    check_playable(model.clips[0], options)
    return single.play_shot(model, model.clips[0], view, float(options.fps), options.frames)


def _no_cycles(options: RenderOptions) -> None:
    if options.cycles != RenderOptions.cycles:
        raise OptionError("cycles", "applies to the walk between key poses; a clip plays "
                          "from its start to its end (frames and fps set how many frames)")


def view_for(model, options: RenderOptions):
    """The ``..looks.View`` of the options, checked against the model."""
    from ..looks import ALL_JOINTS, View

    weights = options.weights
    if weights is True:
        weights = ALL_JOINTS
    elif weights is not None:
        weights = joint_index(model, weights)
    return View(size=options.size, backend=options.backend, method=options.method,
                orbit=options.camera == "orbit", skeleton=options.skeleton, weights=weights,
                directions=view_directions(options.view, options.views, options.seed),
                material=options.material, floor=options.floor, ssaa=options.ssaa,
                up=options.up)


def view_directions(view, views: int | str | None, seed: int | None = None) -> tuple:
    """The unit directions of ``view`` and ``views`` (K evenly around, or ``"random:K"``
    drawn with ``seed``): () for the homework's one view."""
    if view is None and views is None:
        return ()
    if isinstance(views, str):
        from ..variation.views import directions, random_views

        return directions(random_views(seed, int(views.split(":")[1])))
    from ..rendering.camera import VIEW_DIRECTION, view_direction, views_around

    base = VIEW_DIRECTION if view is None else view_direction(*view)
    return tuple(tuple(float(c) for c in d) for d in views_around(base, views or 1))


def part_labels(model, parts):
    """The PartLabels that ``parts`` asks for (True: a part per joint; a parts map's path
    or a dict), or None; a map that names a joint the model lacks, or one twice, is an
    OptionError."""
    if parts is None or parts is False:
        return None
    from ..groundtruth.parts import default_parts, mapped_parts, read_parts_map

    try:
        if parts is True:
            return default_parts(model)
        if isinstance(parts, dict):
            return mapped_parts(model, parts)
        return mapped_parts(model, read_parts_map(parts), source=os.fspath(parts))
    except SkinrenderError as e:
        raise OptionError("parts", str(e)) from None
