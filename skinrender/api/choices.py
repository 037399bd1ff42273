"""A model's clip and joint chosen by name or by index (as ``info`` lists them), with an
error that lists the choices; what a clip played whole allows of the options."""

from __future__ import annotations

from ..errors import SkinrenderError
from .errors import OptionError


def pick_clip(model, key, name: str = "clip"):
    """The clip ``key`` names (a name, or an index as ``info`` lists them)."""
    if not model.clips:
        raise OptionError(name, f"{model.name} has no animation clips")
    try:
        return model.clip(key)
    except KeyError:
        listed = ", ".join(f"{i}: {c.name or '(unnamed)'}" for i, c in enumerate(model.clips))
        raise OptionError(name, f"{key!r} is not a clip of {model.name}; its clips are "
                          f"{listed}") from None


def joint_index(model, key, name: str = "weights") -> int:
    """A joint by name or index, else an error that lists the choices."""
    names = model.joint_names
    if isinstance(key, str) and key in names:
        return names.index(key)
    text = str(key)
    if text.isdigit() and int(text) < model.joint_count:
        return int(text)
    if not model.joint_count:
        raise SkinrenderError(f"{model.name} has no joints")
    raise OptionError(name, f"{text!r} is not a joint of {model.name}; give a name or an "
                      f"index 0..{model.joint_count - 1}: {', '.join(names)}")


def check_playable(clip, options) -> None:
    """Refuse a clip too long to play from its start to its end (MAX_PLAY_FRAMES)."""
    from ..animation.timeline import MAX_PLAY_FRAMES, Timeline
    from .values import fps_text

    frames = Timeline.play_frames(clip, float(options.fps))
    if options.frames is None and frames > MAX_PLAY_FRAMES:
        raise OptionError("frames", f"the clip {clip.name!r} lasts {clip.duration:g} s: "
                          f"{frames} frames at {fps_text(options.fps)} fps, more than the "
                          f"{MAX_PLAY_FRAMES} a render plays; give the frames to spread over "
                          "it (--frames N) or a lower --fps")

