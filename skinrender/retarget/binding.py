"""One rig in two files: the source clip's channels bound to the model's nodes by name, as
three.js's AnimationMixer binds a clip to a scene.

A channel whose node the model lacks is dropped (three.js ignores the track); the model's
other nodes keep their rest transforms; keys, values and interpolation stay as they are,
and the clip keeps the source clip's duration. A morph weights channel is kept where the
model's node of that name draws morph targets of the same count.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..animation import Channel, KeyframeClip


@dataclass(frozen=True)
class BoundClip(KeyframeClip):
    """A KeyframeClip whose duration is the source clip's (``length``), whichever of its
    channels the model kept."""

    length: float = 0.0

    @property
    def duration(self) -> float:
        return self.length


def bind_by_name(source, clip, target) -> BoundClip:
    """``clip`` (of Model ``source``) rebound to Model ``target``'s nodes of the same
    names (the first node of a name, in node order)."""
    nodes: dict[str, int] = {}
    for node, name in enumerate(target.skeleton.names):
        nodes.setdefault(name, node)
    morphs = {part.node: part.morph_target_count for part in target.parts
              if part.node is not None and part.morph_target_count}
    channels = []
    for channel in clip.channels:
        node = nodes.get(source.skeleton.names[channel.node])
        if node is None:
            continue
        if channel.path == "weights" and morphs.get(node) != np.shape(channel.values)[-1]:
            continue
        channels.append(Channel(node, channel.path, channel.times, channel.values,
                                channel.interpolation))
    return BoundClip(clip.name, tuple(channels), float(clip.duration))
