"""When a source foot is planted, and how much a planted foot is locked at any instant.

A foot is planted where its ankle is nearly still and near the source's floor, both
measured in the source's leg lengths (thigh plus shin at rest), so that any take, in any
unit, at any scale, reads alike:

- it plants where its speed is below PLANT_SPEED legs a second and its height above the
  floor (the lowest either ankle gets over the clip) below PLANT_HEIGHT legs, and stays
  planted while they are below LIFT_SPEED and LIFT_HEIGHT (hysteresis: a foot hovering
  about one threshold does not flicker);
- gaps shorter than MIN_GAP seconds are filled, then contacts shorter than MIN_CONTACT
  seconds dropped (but at the clip's start or end, where they go on beyond it).

A contact holds from its first planted instant to its last; its weight w_c rises from 0
to 1 over the BLEND seconds before it and falls back over the BLEND seconds after it,
along the quintic smootherstep, whose first and second derivatives are 0 at both ends:
the foot eases in and out, and no joint jumps. Where two contacts of a foot are nearer
than 2 BLEND their ramps overlap, and the foot goes from one's target to the next's
without being wholly let go: the lock's weight is 1 - prod(1 - w_c) and its target the
w_c weighted mean of the contacts' targets (both smooth).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

PLANT_SPEED = 0.5       # legs a second: below it (and low enough) a foot plants
LIFT_SPEED = 1.0        # legs a second: above it a planted foot lifts
PLANT_HEIGHT = 0.1      # legs above the floor
LIFT_HEIGHT = 0.15
MIN_GAP = 0.05          # seconds: a shorter lift is filled
MIN_CONTACT = 0.08      # seconds: a shorter contact is dropped
BLEND = 0.15            # seconds to lock a foot, and to let it go


@dataclass(frozen=True)
class Contacts:
    """One foot's contacts, C of them in time order: starts, ends (C,) seconds (the first
    and last planted instants); targets (C, 3): where the character's foot is held."""

    starts: np.ndarray
    ends: np.ndarray
    targets: np.ndarray

    def __len__(self) -> int:
        return len(self.starts)


def speeds(positions: np.ndarray, times: np.ndarray) -> np.ndarray:
    """(T, 3) positions at (T,) increasing times -> (T,) their speeds (central
    differences, one-sided at the ends)."""
    if len(times) < 2:
        return np.zeros(len(times))
    with np.errstate(all="ignore"):
        speed = np.linalg.norm(np.gradient(positions, times, axis=0), axis=-1)
        if np.isfinite(speed).all():
            return speed
        # Instants too close for float64 (a BVH at Frame Time 1e-300): differences over
        # the clip's span, then per second, so that a still foot is 0 and a moving one
        # beyond every threshold (inf), never NaN.
        span = times[-1] - times[0]
        return np.linalg.norm(np.gradient(positions, (times - times[0]) / span, axis=0),
                              axis=-1) / span


def hysteresis(enter: np.ndarray, stay: np.ndarray) -> np.ndarray:
    """(T,) bool: on from an instant where ``enter`` holds for as long as ``stay`` does
    (``enter`` implies ``stay``). Vectorized: within each run of ``stay``, on from the
    run's first ``enter`` on."""
    run = np.cumsum(~stay)                                   # a new run after each break
    entered = np.maximum.accumulate(np.where(enter & stay, run, -1))
    return stay & (entered == run)


def runs(mask: np.ndarray) -> np.ndarray:
    """(T,) bool -> (R, 2) the [first, last] indices of its runs of True."""
    edges = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return np.stack([np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1], axis=-1)


def cleaned(mask: np.ndarray, times: np.ndarray) -> np.ndarray:
    """(T,) bool planted instants with gaps under MIN_GAP filled and contacts under
    MIN_CONTACT dropped."""
    mask = mask.copy()
    gaps = runs(~mask)
    inner = (gaps[:, 0] > 0) & (gaps[:, 1] < len(mask) - 1)
    short = inner & (times[np.minimum(gaps[:, 1] + 1, len(times) - 1)]
                     - times[np.maximum(gaps[:, 0] - 1, 0)] < MIN_GAP)
    mask[fill_index(gaps[short], len(mask))] = True
    held = runs(mask)
    # A contact at either end of the clip goes on beyond it: kept however brief.
    brief = (times[held[:, 1]] - times[held[:, 0]] < MIN_CONTACT) & (held[:, 0] > 0) \
        & (held[:, 1] < len(mask) - 1)
    mask[fill_index(held[brief], len(mask))] = False
    return mask


def fill_index(spans: np.ndarray, size: int) -> np.ndarray:
    """(S, 2) [first, last] index spans -> (size,) bool, True inside them."""
    marks = np.zeros(size + 1, dtype=np.int64)
    np.add.at(marks, spans[:, 0], 1)
    np.add.at(marks, spans[:, 1] + 1, -1)
    return np.cumsum(marks[:-1]) > 0


def planted(positions: np.ndarray, times: np.ndarray, legs: float, floor: float) -> np.ndarray:
    """(T,) bool: where a source foot is planted (see the module docstring). positions:
    (T, 3) its ankle at (T,) times, +y up; legs: the source's leg length; floor: the
    lowest height the source's ankles reach."""
    speed = speeds(positions, times) / legs
    height = (positions[:, 1] - floor) / legs
    enter = (speed < PLANT_SPEED) & (height < PLANT_HEIGHT)
    stay = (speed < LIFT_SPEED) & (height < LIFT_HEIGHT)
    return cleaned(hysteresis(enter, stay), times)


def contacts(mask: np.ndarray, times: np.ndarray, held: np.ndarray) -> Contacts:
    """The Contacts of (T,) planted instants at (T,) times; held: (T, 3) the character's
    foot at those instants, whose mean over each contact is where it is held."""
    spans = runs(mask)
    total = np.concatenate([np.zeros((1, 3)), np.cumsum(held, axis=0)])
    targets = (total[spans[:, 1] + 1] - total[spans[:, 0]]) \
        / (spans[:, 1] - spans[:, 0] + 1)[:, None]
    return Contacts(times[spans[:, 0]], times[spans[:, 1]], targets.reshape(-1, 3))


def smootherstep(x: np.ndarray) -> np.ndarray:
    """x clipped to [0, 1] -> 6x^5 - 15x^4 + 10x^3 (0 and 1 with flat first and second
    derivatives at both ends)."""
    x = np.clip(x, 0.0, 1.0)
    return x * x * x * (x * (6.0 * x - 15.0) + 10.0)


def lock_weights(feet: Contacts, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """How much the foot is locked at (F,) seconds and where to: (F,) weights in [0, 1]
    and (F, 3) targets (any where the weight is 0); see the module docstring."""
    if not len(feet):
        return np.zeros(len(times)), np.zeros((len(times), 3))
    t = times[:, None]
    rise = smootherstep((t - (feet.starts - BLEND)) / BLEND)                 # (F, C)
    fall = smootherstep(((feet.ends + BLEND) - t) / BLEND)
    each = np.minimum(rise, fall)
    weight = 1.0 - np.prod(1.0 - each, axis=1)
    total = each.sum(axis=1)
    target = (each @ feet.targets) / np.where(total > 0, total, 1.0)[:, None]
    return weight, target
