"""One random generator per choice: numpy's SeedSequence of (seed, what is drawn, frame,
view), so that a draw depends on nothing but those (not on which frames came before, nor
on a worker's share of them) and the same seed gives the same bytes in any process."""

from __future__ import annotations

import secrets

import numpy as np

# What is drawn: the second word of every SeedSequence (fixed forever: changing one
# changes every dataset made with a seed).
VIEWS, BACKGROUND, LIGHT = 1, 2, 3
# 4 and 5 are --model human's (the person, their skin tone: people/population.py, which
# makes its generators as generator() does without importing this package's renderers)
SEED_LIMIT = 2 ** 53       # a drawn seed stays exact in every JSON reader


def draw_seed() -> int:
    """A seed from the operating system's randomness, for a run without ``--seed`` (the
    annotations record it, so the run can be made again)."""
    return secrets.randbelow(SEED_LIMIT)


def check_seed(seed) -> int:
    """A seed is a whole number >= 0 (any size)."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"a seed is a whole number >= 0, not {seed!r}")
    return int(seed)


def generator(seed: int, what: int, frame: int = 0, view: int = 0) -> np.random.Generator:
    """The generator of one choice: ``what`` (VIEWS, BACKGROUND, LIGHT) for ``frame`` and
    ``view`` (0 where the choice is not per frame or per view)."""
    words = [check_seed(seed), int(what), int(frame), int(view)]
    if min(words) < 0:
        raise ValueError(f"frame and view are >= 0, not {frame}, {view}")
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(words)))
