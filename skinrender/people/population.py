"""``--body random``: a person drawn as Anny's population model draws them
(``anny.shape_distribution.SimpleShapeDistribution``, its tables in the wheel's
``data/shape_calibration``), and a skin tone.

A draw: an age in years, uniform over 0 to 90, mapped to Anny's age by its piecewise-
linear table (0 years -> 0, 1 -> 0.05, 4 -> 0.215, 11 -> 0.415, 16 -> 0.67, 18 -> 0.77,
64 -> 0.83, 110 -> 1); a gender uniform over 0 to 1; then height, weight, muscle and
proportions each from a Beta distribution whose two parameters are interpolated over
age anchors from the table of boys (gender <= 0.5) or girls. Every draw comes from a
generator of its own (numpy's SeedSequence of the seed and what is drawn, as
:mod:`..variation.seeds` makes them), so a seed gives the same person in any process.
"""

from __future__ import annotations

import numpy as np

from ..srgb import linear_rgba

# The second word of their SeedSequences, beside variation.seeds' 1 to 3 (fixed forever:
# changing one changes every person a seed has drawn)
BODY, SKIN = 4, 5

AGE_YEARS = (0.0, 90.0)
# The Monk Skin Tone Scale's ten tones (sRGB; Google, Ellis Monk, CC BY 4.0): a drawn
# skin is a uniform point between two neighbours, mixed in linear light.
SKIN_TONES = ("#f6ede4", "#f3e7db", "#f7ead0", "#eadaba", "#d7bd96",
              "#a07e56", "#825c43", "#604134", "#3a312a", "#292420")
DEFAULT_TONE = 4.0      # the scale's fifth tone, the one skin of a body not drawn


def generator(seed: int, what: int) -> np.random.Generator:
    """The generator of one draw, as :func:`..variation.seeds.generator` makes them:
    numpy's SeedSequence of (seed, what, 0, 0)."""
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence([int(seed), what, 0, 0])))


def interpolate(x: float, anchors: np.ndarray, values: np.ndarray, extrapolate: bool) -> float:
    """Piecewise-linear ``values`` over increasing ``anchors`` at ``x`` (clamped to them
    unless ``extrapolate``: then the end segments go on)."""
    a = np.asarray(anchors, dtype=np.float64)
    if not extrapolate:
        x = min(max(x, a[0]), a[-1])
    upper = int(np.clip(np.searchsorted(a, x, side="left"), 1, len(a) - 1))
    alpha = (x - a[upper - 1]) / (a[upper] - a[upper - 1])
    return float((1 - alpha) * values[upper - 1] + alpha * values[upper])


def draw_body(population: dict, seed: int) -> tuple[dict, float]:
    """({phenotype: value}, age in years) of the person ``seed`` draws."""
    rng = generator(seed, BODY)
    years = float(rng.uniform(*AGE_YEARS))
    gender = float(rng.uniform(0.0, 1.0))
    mapping = "boys_morphological_age_mapping_"
    age = interpolate(years, population[mapping + "morphological_age_anchors"],
                      population[mapping + "anny_age_anchors"], extrapolate=True)
    sex = "boys" if gender <= 0.5 else "girls"
    body = {"gender": gender, "age": age}
    for name in ("height", "weight", "muscle", "proportions"):
        table = f"{sex}_conditional_{name}_distribution_"
        anchors = population[table + "age_anchors"]
        a = interpolate(age, anchors, population[table + "alpha_anchors"], extrapolate=False)
        b = interpolate(age, anchors, population[table + "beta_anchors"], extrapolate=False)
        body[name] = float(np.clip(rng.beta(a, b), 0.0, 1.0))
    order = ("gender", "age", "muscle", "weight", "height", "proportions")
    return {k: body[k] for k in order}, years


def draw_tone(seed: int | None) -> float:
    """A point on the skin tone scale, 0 (lightest) to 9 (darkest): uniform for a seed,
    else :data:`DEFAULT_TONE`."""
    if seed is None:
        return DEFAULT_TONE
    return float(generator(seed, SKIN).uniform(0.0, len(SKIN_TONES) - 1))


def skin_color(tone: float) -> tuple[float, float, float, float]:
    """The linear RGBA of a point on the scale (neighbouring tones mixed in linear light)."""
    srgb = np.array([[int(h[i:i + 2], 16) / 255 for i in (1, 3, 5)] for h in SKIN_TONES])
    linear = linear_rgba(srgb)
    low = int(min(max(np.floor(tone), 0), len(SKIN_TONES) - 2))
    t = float(tone) - low
    mixed = (1 - t) * linear[low] + t * linear[low + 1]
    return tuple(float(c) for c in mixed)
