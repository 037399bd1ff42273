"""Another file's motion on a model: the ``motion``, ``motion_clip``, ``map`` and
``foot_lock`` options of
:func:`skinrender.render`, :func:`skinrender.mesh`, :func:`skinrender.export` and the
commands, resolved into one clip of the model (:mod:`..retarget`: bound by name where
the two files share the rig, else retargeted)."""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from .choices import pick_clip
from .errors import OptionError


@dataclass(frozen=True)
class Motion:
    """A motion resolved for one model: ``clip`` (a clip of the model), ``match`` (how the
    joints paired, a :class:`..retarget.JointMatch`), ``source`` (the Model it came from),
    ``source_clip`` (its clip) and ``model``: the model to play it on where the motion
    reshapes it (an AMASS file's betas and gender on a SMPL-family body), else None."""

    clip: object
    match: object
    source: object
    source_clip: object
    model: object = None

    def model_for(self, model):
        """The model the clip plays on: ``model``, or the one the motion reshaped."""
        return model if self.model is None else self.model

    @property
    def name(self) -> str:
        """The motion's name: the stem of the file it came from (the clip's name for a
        model built in code)."""
        if self.source.source:
            return Path(self.source.source).stem
        return self.source_clip.name or self.source.name

    def read_from(self) -> tuple:
        """(what, files) the motion was read from, for the check that no output writes
        over them (``api.targets.refuse_inputs``): the motion's files, and those of the
        body it picked (an AMASS file's gender chooses one of a folder's bodies)."""
        picked = () if self.model is None else tuple(self.model.inputs)
        return (f"the motion {self.source.source or self.source.name}",
                tuple(self.source.inputs) + picked)

    def key_times(self):
        """(K,) the source clip's key times (a BVH's k x Frame Time)."""
        from ..retarget import key_times

        return key_times(self.source_clip)

    def baked(self, model):
        """The motion as keyframes on the model's nodes, at the source's key times, named
        after the file (what export writes)."""
        from ..retarget import bake

        return bake(self.clip, model, self.key_times(), name=self.name)


def resolve_motion(model, motion, motion_clip=None, mapping=None, loader=None,
                   foot_lock: bool = True) -> Motion:
    """``motion`` (a Model, or a name or path to load, with ``loader`` where given) as a
    clip of ``model``: its clip ``motion_clip`` (a name or an index; the first by default),
    joints matched by name and through ``mapping`` (a MAP.json's path, or a dict
    {source joint: model joint}); ``foot_lock``: hold the model's feet where the source's
    are planted (retargeted motion only; False: the retargeted pose as it is). A loader
    with a ``tell(source, notice)`` method is told the notices of a body the motion
    reshaped (a folder without the motion's gender)."""
    from ..retarget import motion_clip as retargeted, read_map
    from ..retarget.mapfile import check_map

    if isinstance(motion, (str, os.PathLike)):
        from ..loading import resolve_model

        resolve_model(motion, "motion")       # a name that is nothing: said as a motion
        if loader is None:
            from .load import load as loader
        source = loader(motion)
    else:
        source = motion
    if getattr(source, "body", None) is not None and not source.clips:
        from ..errors import SkinrenderError

        raise SkinrenderError(f"{source.source}: a body model, no motion: give it to --model "
                              "(and an AMASS file to --motion)")
    chosen = pick_clip(source, 0 if motion_clip is None else motion_clip, "motion_clip")
    reshaped = None
    if getattr(chosen, "amass", None) is not None and getattr(model, "body", None) is not None:
        from ..people.motion import motion_on_body     # posed as AMASS poses its bodies

        model, source = motion_on_body(model, chosen, source)
        reshaped, chosen = model, source.clips[0]
        tell = getattr(loader, "tell", None)        # the CLI's: a note on stderr
        for notice in reshaped.notices if tell is not None else ():
            tell(model.source, notice)
    if isinstance(mapping, (str, os.PathLike)):
        mapping = read_map(mapping, source, model)
    elif mapping is not None:
        check_map(mapping, source, model)
    clip, match = retargeted(model, source, source.clips.index(chosen), mapping,
                             foot_lock=foot_lock)
    return Motion(clip, match, source, chosen, reshaped)


def options_motion(model, options, loader=None) -> Motion | None:
    """The motion that checked RenderOptions ``options`` ask for, resolved for ``model``
    (None without one)."""
    if options.motion is None:
        return None
    return resolve_motion(model, options.motion, options.motion_clip, options.map, loader,
                          foot_lock=options.foot_lock)


def check_motion_options(motion, motion_clip, mapping, clip, foot_lock=True) -> None:
    """What the motion options need of each other (before anything loads)."""
    if not isinstance(foot_lock, bool):
        raise OptionError("foot_lock", f"{foot_lock!r} is not True or False")
    if motion is None:
        given = [name for name, value in (("motion_clip", motion_clip), ("map", mapping))
                 if value is not None] + ([] if foot_lock else ["foot_lock"])
        if given:
            raise OptionError(tuple(given), "needs motion (another file's motion to play)")
        return
    if clip is not None:
        raise OptionError(("clip", "motion"), "exclude each other: a clip is one of the "
                          "model's own, and the motion file's clip is chosen by "
                          "motion_clip (--motion-clip)")
    if not (isinstance(motion, (str, os.PathLike)) or hasattr(motion, "skeleton")):
        raise OptionError("motion", f"{motion!r} is not a model or a path")
    if mapping is not None and not isinstance(mapping, (str, os.PathLike, dict)):
        raise OptionError("map", f"{mapping!r} is not a MAP.json's path or a dict")
