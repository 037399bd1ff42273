"""A run's variation as the frame loop applies it: the seed, the background images and
whether the key light is varied, each draw by frame and view (:mod:`.seeds`)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from .backgrounds import BackgroundImages
from .lights import varied


@dataclass(frozen=True)
class RunVariation:
    """seed: the run's (given, or drawn from the OS); backgrounds: the images behind the
    model, or None; light: vary the key light (``--light random``); record: write each
    frame's view, background and light into the annotations."""

    seed: int
    backgrounds: BackgroundImages | None = None
    light: bool = False
    record: bool = True

    def lighting(self, base, view: int):
        """The Lighting of view ``view``: ``base`` with its key light varied, or as it is."""
        return varied(base, self.seed, view) if self.light else base

    def background(self, frame: int, view: int) -> Path | None:
        """The image behind frame ``frame`` in view ``view``, or None."""
        if self.backgrounds is None:
            return None
        return self.backgrounds.choose(self.seed, frame, view)
