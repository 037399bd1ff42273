"""``--model human``'s options: which person (``--body``), which rig (``--rig``), which
seed (``--seed``), as one hashable :class:`HumanSpec` that loading builds the model from.

Light on purpose (no numpy): the CLI's options import it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import SkinrenderError

HUMAN = "human"
PHENOTYPES = ("gender", "age", "muscle", "weight", "height", "proportions")
MEANINGS = {"gender": "0 male, 1 female", "age": "0 a baby, 1/3 a child, 2/3 a young "
            "adult, 1 old", "muscle": "0 least, 1 most", "weight": "0 least, 1 most",
            "height": "0 shortest, 1 tallest", "proportions": "0 ideal, 1 uncommon"}
RIGS = ("default", "default_no_toes", "game_engine", "cmu_mb", "mixamo")
DEFAULT_RIG = "cmu_mb"
RANDOM = "random"
KEYS_HELP = ", ".join(PHENOTYPES) + " (each 0 to 1, default 0.5)"


class OptionError(SkinrenderError):
    """A value --body, --rig or --seed does not take: ``names`` (the options at fault)
    and ``problem``, as :class:`..api.errors.OptionError` has them (the API raises that
    one with them, the CLI a usage error)."""

    def __init__(self, names: str, problem: str):
        self.names, self.problem = (names,), problem
        super().__init__(f"{names}: {problem}")


@dataclass(frozen=True)
class HumanSpec:
    """A person: ``body`` ((name, value) for the six phenotypes, or None to draw them
    with ``seed``), ``rig`` (a MakeHuman rig), ``seed`` (the draw's, None when nothing is
    drawn). ``str()`` is ``human``, as messages name the model."""

    body: tuple[tuple[str, float], ...] | None = tuple((k, 0.5) for k in PHENOTYPES)
    rig: str = DEFAULT_RIG
    seed: int | None = None

    def __str__(self) -> str:
        return HUMAN

    def __fspath__(self) -> str:      # where a path is wanted (messages, a batch's keys)
        return HUMAN


def is_human(name_or_path) -> bool:
    """Whether a --model value means the human body (``human``: a folder of that name is
    ``./human``)."""
    return isinstance(name_or_path, HumanSpec) or name_or_path == HUMAN


def as_spec(name_or_path) -> HumanSpec:
    return name_or_path if isinstance(name_or_path, HumanSpec) else HumanSpec()


def parse_body(value) -> dict | str:
    """``--body``: ``"random"``, or ``"gender=0.2,age=0.7"`` (or a dict) -> {name: value}
    for the six phenotypes (the ones not given at 0.5); OptionError naming the keys and
    their range for an unknown key or a value outside 0 to 1."""
    if value == RANDOM:
        return RANDOM
    if isinstance(value, dict):
        pairs = list(value.items())
    else:
        pairs = []
        for item in str(value).split(","):
            key, sep, number = item.partition("=")
            if not sep:
                raise OptionError("body", f"{item.strip()!r} is not KEY=VALUE (keys: "
                                  f"{KEYS_HELP}; or 'random')")
            pairs.append((key.strip(), number.strip()))
    body = dict.fromkeys(PHENOTYPES, 0.5)
    seen = set()
    for key, number in pairs:
        if key not in body:
            raise OptionError("body", f"unknown key {key!r} (keys: {KEYS_HELP}; or 'random')")
        if key in seen:
            raise OptionError("body", f"{key} is given twice")
        seen.add(key)
        try:
            x = float(number)
        except (TypeError, ValueError):
            x = math.nan
        if isinstance(number, bool) or not 0.0 <= x <= 1.0:
            raise OptionError("body", f"{key}={number} is not a number from 0 to 1 (keys: "
                              f"{KEYS_HELP})")
        body[key] = x
    return body


def parse_rig(value) -> str:
    if value not in RIGS:
        raise OptionError("rig", f"{value!r} is not a rig ({', '.join(RIGS)})")
    return value


def human_spec(body=None, rig=None, seed=None) -> HumanSpec:
    """The spec of ``--body``/``--rig``/``--seed`` (parsed here), a drawn body's seed
    drawn now when none is given (and recorded with the body)."""
    parsed = parse_body("" if body is None else body) if body not in (None, "") else \
        dict.fromkeys(PHENOTYPES, 0.5)
    rig = DEFAULT_RIG if rig is None else parse_rig(rig)
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int) or seed < 0):
        raise OptionError("seed", f"a seed is a whole number >= 0, not {seed!r}")
    if parsed == RANDOM:
        if seed is None:        # as variation.seeds.draw_seed: exact in every JSON reader
            import secrets

            seed = secrets.randbelow(2 ** 53)
        return HumanSpec(body=None, rig=rig, seed=seed)
    return HumanSpec(body=tuple(parsed.items()), rig=rig, seed=seed)
