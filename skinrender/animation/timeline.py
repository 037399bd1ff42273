"""Which instant of a clip each rendered frame shows."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# Frames are sampled this many at a time: a batch is one vectorized step of sampling and
# forward kinematics, while memory stays flat for any number of frames.
CHUNK_FRAMES = 64

# The most frames a clip played from its start to its end makes (55 minutes at 30 fps):
# a longer one is refused before anything is planned (a BVH of 24 rows at `Frame Time:
# 86400` would be 62 million frames).
MAX_PLAY_FRAMES = 100_000
# A still of a clip is framed on the instants its play would show, at most this many
# (evenly over a clip longer than 100 s at 30 fps): its camera costs a second or two.
MAX_STILL_FRAMING = 3_000


@dataclass(frozen=True)
class Timeline:
    """Frame k (0 <= k < frames) shows clip time start + k · step seconds; ``fps`` is the
    output's frame rate (frame k is shown at k / fps), ``duration`` the clip's length
    (for the orbit camera: one turn per clip)."""

    frames: int
    step: float
    duration: float
    fps: float = 30.0
    start: float = 0.0

    @classmethod
    def walk(cls, clip, frames: int, cycles: float = 1.0, fps: float = 30.0) -> "Timeline":
        """``cycles`` times through the clip in ``frames`` frames (the walk's timing)."""
        return cls(frames, clip.duration * cycles / frames, clip.duration, fps)

    @classmethod
    def play(cls, clip, fps: float = 30.0, frames: int | None = None) -> "Timeline":
        """From the clip's start to its end: round(duration · fps) frames at steps of
        1 / fps, or ``frames`` frames evenly over the clip. The end itself is not a frame,
        so a clip whose end equals its start loops seamlessly."""
        if frames is None:
            return cls(cls.play_frames(clip, fps), 1.0 / fps, clip.duration, fps)
        return cls(frames, clip.duration / frames, clip.duration, fps)

    @staticmethod
    def play_frames(clip, fps: float) -> int:
        """How many frames :meth:`play` makes of ``clip`` at ``fps`` without ``frames``."""
        return max(1, round(clip.duration * fps))

    @classmethod
    def still(cls, time: float = 0.0, duration: float = 0.0) -> "Timeline":
        return cls(1, 0.0, duration, 30.0, time)

    def times(self, numbers=None) -> np.ndarray:
        """(n,) clip times of the given frame numbers (all frames by default)."""
        k = np.arange(self.frames) if numbers is None else np.asarray(numbers)
        return self.start + k * self.step

    def phases(self, numbers=None) -> np.ndarray:
        """(n,) 2π · time / duration: the orbit camera's turn (0 for a clip of no length)."""
        if self.duration <= 0:
            return np.zeros(len(self.times(numbers)))
        return 2.0 * np.pi * self.times(numbers) / self.duration

    def chunks(self, numbers=None):
        """The frame numbers in batches of at most CHUNK_FRAMES, in order."""
        numbers = range(self.frames) if numbers is None else numbers
        for begin in range(0, len(numbers), CHUNK_FRAMES):
            yield np.asarray(numbers[begin:begin + CHUNK_FRAMES])
