"""The fish's base-colour texture: an atlas baked from its surfaces.

Each texel's colour comes from the point of the fish it maps to (through the mapping in
:mod:`.fish_shape`): white bands edged in black across an orange body, eyes with pupils
looking forward, a mouth line at the nose, scales; the fins orange with rays, a black
band and a white rim. One sample per texel: edges are smoothed over about a texel
(:func:`inside`) instead of by supersampling, which would take seconds.
"""

from __future__ import annotations

import numpy as np

from . import fish_shape as shape
from .fish_shape import smoothstep

SIZE = 512
SOFT = 0.004        # half the width of a smoothed edge on the body (about a texel)
FIN_SOFT = 0.012    # the same in fractions of a fin's outline
# sRGB colours.
DEEP, ORANGE, BELLY = np.array([0.84, 0.27, 0.02]), np.array([1.0, 0.45, 0.05]), \
    np.array([1.0, 0.68, 0.32])
WHITE, BLACK = np.array([0.99, 0.98, 0.95]), np.array([0.05, 0.04, 0.06])
MOUTH, IRIS = np.array([0.32, 0.04, 0.07]), np.array([0.95, 0.55, 0.1])
# The white bands: (z at the body's middle line, half width, how far back they curve
# above and below it).
BANDS = [(0.5, 0.055, 1.1), (0.03, 0.075, 0.5), (-0.55, 0.04, 0.2)]
BAND_EDGE = 0.028
# Per fin region: where the black band and the white rim start, in fractions of the
# outline (the pectoral fins have no rim).
FIN_BANDS = {"caudal": (0.72, 0.86), "dorsal": (0.7, 0.86), "anal": (0.68, 0.84),
             "pectoral_l": (0.84, 2.0)}


def inside(distance, radius, soft=SOFT):
    """(...,) how much of a texel at ``distance`` lies within ``radius``: 1 well inside,
    0 well outside, a smooth ramp over 2 · soft."""
    return 1.0 - smoothstep(radius - soft, radius + soft, distance)


def mix(a, b, t):
    """Blend colours a (..., 3) and b (..., 3) by t (...,)."""
    t = np.asarray(t)[..., None]
    return a * (1.0 - t) + b * t


def body_colour(sigma: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """(...,) σ, φ -> (..., 3) sRGB colour of the body there."""
    p = shape.body_point(sigma, phi)
    y, z = p[..., 1], p[..., 2]
    colour = mix(BELLY, ORANGE, smoothstep(-0.4, 0.0, y))
    colour = mix(colour, DEEP, smoothstep(0.05, 0.5, y))
    colour = colour * (1.0 - 0.07 * _scales(z, phi))[..., None]
    for middle, half, bend in BANDS:
        d = np.abs(z - (middle - bend * (y - 0.02) ** 2))
        colour = mix(colour, BLACK, inside(d, half + BAND_EDGE))
        colour = mix(colour, WHITE, inside(d, half))
    for centre in (shape.body_point(shape.EYE_SIGMA, shape.EYE_PHI),
                   shape.body_point(shape.EYE_SIGMA, -shape.EYE_PHI)):
        colour = _eye(colour, p, centre)
    folded = np.where(phi <= np.pi, phi, 2.0 * np.pi - phi)
    step = 2.0 * np.pi / shape.BODY_SEGMENTS
    lips = inside(np.abs(folded - np.pi / 2), 0.75 * step * smoothstep(0.8, 0.92, sigma),
                  0.2 * step)
    return mix(colour, MOUTH, lips * smoothstep(0.8, 0.84, sigma))


def _scales(z: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """(...,) 0..1, highest on the rims of overlapping scales in staggered rows."""
    column = z / 0.07
    row = phi / (2.0 * np.pi / 44.0) + 0.5 * np.floor(column)
    fx, fy = column - np.floor(column), row - np.floor(row)
    r = np.hypot(fx - 0.1, (fy - 0.5) * 1.1)
    return smoothstep(0.7, 0.95, r) * (1.0 - smoothstep(0.95, 1.1, r))


def _eye(colour: np.ndarray, p: np.ndarray, centre: np.ndarray) -> np.ndarray:
    d = lambda c: np.linalg.norm(p - c, axis=-1)               # noqa: E731
    gaze = centre + np.array([0.0, 0.0, 0.03])
    sparkle = centre + np.array([0.0, 0.03, 0.052])
    radius = shape.EYE_RADIUS
    colour = mix(colour, BLACK, inside(d(centre), radius * 1.02))
    colour = mix(colour, WHITE, inside(d(centre), radius * 0.9))
    colour = mix(colour, IRIS, inside(d(gaze), radius * 0.62))
    colour = mix(colour, BLACK, inside(d(gaze), radius * 0.46))
    return mix(colour, WHITE, inside(d(sparkle), radius * 0.17))


def fin_colour(fin: shape.Fin, plane: np.ndarray) -> np.ndarray:
    """(..., 2) points in a fin's plane -> (..., 3) sRGB colours."""
    rho, alpha = fin.rho(plane)
    black, white = FIN_BANDS[fin.name]
    rays = 0.5 + 0.5 * np.cos(alpha * 22.0)
    colour = mix(ORANGE, DEEP, 0.35 * rays ** 6 * smoothstep(0.15, 0.4, rho))
    colour = mix(colour, BELLY, 0.25 * (1.0 - smoothstep(0.0, 0.6, rho)))
    colour = mix(colour, BLACK, 1.0 - inside(rho, black, FIN_SOFT))
    return mix(colour, WHITE, 1.0 - inside(rho, white, FIN_SOFT))


def _samples(rows: np.ndarray, columns: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(n, m) texture coordinates u, v of the centres of texels rows x columns."""
    return np.meshgrid((columns + 0.5) / SIZE, (rows + 0.5) / SIZE)


def bake() -> np.ndarray:
    """The (SIZE, SIZE, 3) uint8 sRGB atlas. Texels between regions take the colour of
    the nearer one's (clamped) mapping, so filtering never mixes in a foreign colour."""
    image = np.zeros((SIZE, SIZE, 3))
    split = int(round((shape.BODY_V + shape.FIN_ROW) / 2 * SIZE))
    rows, columns = np.arange(split), np.arange(SIZE)
    u, v = _samples(rows, columns)
    phi = 2.0 * np.pi * np.clip(v / shape.BODY_V, 0.0, 1.0)
    image[:split] = body_colour(1.0 - u, phi)
    regions = [fin for fin in shape.fins() if fin.name != "pectoral_r"]
    centres = np.array([(f.region[0] + f.region[2]) / 2 for f in regions])
    nearest = np.argmin(np.abs((columns[:, None] + 0.5) / SIZE - centres[None, :]), axis=1)
    for k, fin in enumerate(regions):
        cols = columns[nearest == k]
        u, v = _samples(np.arange(split, SIZE), cols)
        plane = fin.from_texcoords(np.stack([u, v], axis=-1))
        image[split:, cols] = fin_colour(fin, plane)
    return np.round(np.clip(image, 0.0, 1.0) * 255.0).astype(np.uint8)
