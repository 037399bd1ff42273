"""Keyframe clips, as glTF stores them: channels of keyed values, sampled at any times.

Each channel targets one node's translation, rotation, scale or morph weights. Sampling
follows the glTF 2.0 specification (section 3.11): STEP holds the previous key; LINEAR
interpolates (rotations by slerp along the shorter arc); CUBICSPLINE is a cubic Hermite
spline with the in- and out-tangents scaled by the key interval, rotations normalized
afterwards. Times before the first key hold the first value, times after the last the
last. Every channel is sampled for all frames at once.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..quaternions import normalize_quaternions, slerp
from .pose import LocalPose

PATHS = ("translation", "rotation", "scale", "weights")
INTERPOLATIONS = ("LINEAR", "STEP", "CUBICSPLINE")


@dataclass(frozen=True)
class Channel:
    """One animated property of one node.

    node: the target node; path: one of PATHS; times: (K,) strictly increasing seconds;
    values: (K, C), or (K, 3, C) for CUBICSPLINE (in-tangent, value, out-tangent per key);
    C is 3 (translation, scale), 4 (rotation, w x y z) or T (morph weights).
    """

    node: int
    path: str
    times: np.ndarray
    values: np.ndarray
    interpolation: str = "LINEAR"

    def sample(self, times: np.ndarray) -> np.ndarray:
        """(F,) seconds -> (F, C) values."""
        return sample_channel(self.times, self.values, self.interpolation, times,
                              rotation=self.path == "rotation")


def sample_channel(keys: np.ndarray, values: np.ndarray, interpolation: str,
                   times: np.ndarray, rotation: bool = False) -> np.ndarray:
    """Keyed values at (F,) times -> (F, C); see the module docstring for the rules.

    keys: (K,); values: (K, C), or (K, 3, C) for CUBICSPLINE.
    """
    times = np.asarray(times, dtype=np.float64)
    points = values[:, 1] if interpolation == "CUBICSPLINE" else values
    if len(keys) == 1:
        return np.broadcast_to(points[0], (len(times),) + points.shape[1:]).copy()
    if interpolation == "STEP":
        return points[np.clip(np.searchsorted(keys, times, side="right") - 1, 0, len(keys) - 1)]
    i = np.clip(np.searchsorted(keys, times, side="right") - 1, 0, len(keys) - 2)
    interval = keys[i + 1] - keys[i]
    u = np.clip((times - keys[i]) / interval, 0.0, 1.0)
    if interpolation == "LINEAR":
        if rotation:
            return slerp(points[i], points[i + 1], u)
        u = u[:, None]
        return (1.0 - u) * points[i] + u * points[i + 1]
    return _hermite(values, i, u, interval, rotation)


def _hermite(values: np.ndarray, i: np.ndarray, u: np.ndarray, interval: np.ndarray,
             rotation: bool) -> np.ndarray:
    """glTF's cubic spline between keys i and i + 1 at fractions u: (F, C)."""
    u2, u3 = u * u, u * u * u
    h00 = (2 * u3 - 3 * u2 + 1)[:, None]
    h10 = (interval * (u3 - 2 * u2 + u))[:, None]
    h01 = (-2 * u3 + 3 * u2)[:, None]
    h11 = (interval * (u3 - u2))[:, None]
    result = (h00 * values[i, 1] + h10 * values[i, 2]
              + h01 * values[i + 1, 1] + h11 * values[i + 1, 0])
    return normalize_quaternions(result) if rotation else result


@dataclass(frozen=True)
class KeyframeClip:
    """A named set of channels: a glTF animation.

    The clip runs from time 0 to its last key (``duration``), as three.js and Blender play
    it: before a channel's first key it holds its first value.
    """

    name: str
    channels: tuple[Channel, ...]

    @property
    def duration(self) -> float:
        return max((float(c.times[-1]) for c in self.channels), default=0.0)

    @property
    def interpolations(self) -> tuple[str, ...]:
        return tuple(sorted({c.interpolation for c in self.channels}))

    def sample(self, skeleton, times: np.ndarray) -> LocalPose:
        """The local pose at (F,) seconds: rest TRS, overwritten by every channel."""
        times = np.asarray(times, dtype=np.float64)
        frames, n = len(times), len(skeleton)
        trs = {"translation": np.broadcast_to(skeleton.translations, (frames, n, 3)).copy(),
               "rotation": np.broadcast_to(skeleton.rotations, (frames, n, 4)).copy(),
               "scale": np.broadcast_to(skeleton.scales, (frames, n, 3)).copy()}
        animated = np.zeros(n, dtype=bool)
        weights = {}
        for channel in self.channels:
            values = channel.sample(times)
            if channel.path == "weights":
                weights[channel.node] = values
            else:
                trs[channel.path][:, channel.node] = values
                animated[channel.node] = True
        return LocalPose(trs["translation"], trs["rotation"], trs["scale"], animated, weights)

    def framing(self, skeleton, timeline):
        """Yield the poses the camera must keep in view: every frame that is shown, in
        batches."""
        for numbers in timeline.chunks():
            yield self.sample(skeleton, timeline.times(numbers))
