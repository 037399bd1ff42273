"""The ogre's vertex colours, painted from the implicit primitives that made its surface.

Each vertex lies on the primitive nearest to it (as for the weights): the skin is a
greenish olive, lighter and yellower on the belly; the brows and lips are darker, the eyes
nearly black, the tusks and claws ivory. Where a paint is a region of a primitive (a
claw on the back of a finger's tip, a tusk where it stands out of the jaw, a lip along
the seam of muzzle and jaw), the primitives' own distances and coordinates say where.
Value noise at two scales mottles the skin's brightness and tone a little, so that it
does not read as plastic, and a few rounds of averaging over the surface soften the
borders between paints.

Only +, -, *, /, sqrt and integer hashing touch the data (no transcendental functions, no
BLAS), and the colours are rounded, so that a build writes the same bytes everywhere.
"""

from __future__ import annotations

import numpy as np

from .implicit import averaging_operator, segment_parameter

DECIMALS = 3          # written colours are rounded (1/1000 is finer than an 8-bit step)
SMOOTHING = 3         # rounds of averaging over the mesh's edges

# sRGB colours in [0, 1].
SKIN = (0.46, 0.58, 0.29)
OLIVE = (0.52, 0.54, 0.27)   # the mottle's second tone
BELLY = (0.64, 0.66, 0.38)
BROW = (0.30, 0.38, 0.18)
LIP = (0.33, 0.29, 0.18)
EYE = (0.06, 0.05, 0.04)
IVORY = (0.93, 0.89, 0.76)
CLAW = (0.84, 0.79, 0.64)

MOTTLE = 0.1          # skin brightness varies by about this share
LIP_WIDTH = 0.045     # how far from the mouth's seam the lips reach (model units)
CLAW_START = 0.5      # share of a fingertip's bone from its knuckle where the claw begins


def smoothstep(edge0: float, edge1: float, x: np.ndarray) -> np.ndarray:
    """0 below edge0, 1 above edge1, a cubic in between ((N,) -> (N,))."""
    t = np.clip((x - edge0) / (edge1 - edge0), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def lattice_hash(ix: np.ndarray, iy: np.ndarray, iz: np.ndarray) -> np.ndarray:
    """(N,) int64 lattice coordinates -> (N,) pseudo-random values in [0, 1)."""
    h = (ix.astype(np.uint32) * np.uint32(0x8DA6B343)) ^ \
        (iy.astype(np.uint32) * np.uint32(0xD8163841)) ^ \
        (iz.astype(np.uint32) * np.uint32(0xCB1AB31F))
    h ^= h >> np.uint32(15)
    h *= np.uint32(0x2C1B3C6D)
    h ^= h >> np.uint32(12)
    h *= np.uint32(0x297A2D39)
    h ^= h >> np.uint32(15)
    return (h >> np.uint32(8)).astype(np.float64) / float(1 << 24)


def value_noise(points: np.ndarray, cell: float) -> np.ndarray:
    """(N, 3) points -> (N,) smooth noise in [0, 1): lattice values every ``cell``,
    blended with smoothstep weights along each axis."""
    scaled = points / cell
    base = np.floor(scaled).astype(np.int64)
    f = scaled - base
    w = f * f * (3.0 - 2.0 * f)
    total = np.zeros(len(points))
    for corner in range(8):
        offset = np.array([(corner >> axis) & 1 for axis in range(3)])
        factors = np.where(offset == 1, w, 1.0 - w)
        weight = factors[:, 0] * factors[:, 1] * factors[:, 2]      # in this order, always
        total += weight * lattice_hash(*(base + offset).T)
    return total


def mix(colours: np.ndarray, paint, amount: np.ndarray) -> np.ndarray:
    """(N, 3) colours moved towards ``paint`` (3,) by (N,) amounts in [0, 1]."""
    return colours + amount[:, None] * (np.asarray(paint, dtype=np.float64) - colours)


def primitive_mask(nearest: np.ndarray, rows, shapes) -> np.ndarray:
    """(N,) bool: the vertices whose nearest primitive is one of ``shapes``."""
    indices = [i for i, (_part, shape, _k) in enumerate(rows) if shape in shapes]
    return np.isin(nearest, indices)


def skin(vertices: np.ndarray, nearest: np.ndarray, rows) -> np.ndarray:
    """(V, 3) the mottled skin, lighter on the belly."""
    belly = np.array([part == "belly" for part, _shape, _k in rows])[nearest]
    front = smoothstep(0.15, 0.42, vertices[:, 2]) * smoothstep(0.55, 0.85, vertices[:, 1])
    tone = smoothstep(0.3, 0.7, value_noise(vertices + 7.0, 0.17))
    colours = mix(np.tile(SKIN, (len(vertices), 1)), OLIVE, 0.6 * tone)
    colours = mix(colours, BELLY, 0.8 * belly * front)
    mottle = 0.65 * value_noise(vertices, 0.09) + 0.35 * value_noise(vertices, 0.031)
    return colours * (1.0 + MOTTLE * 2.0 * (mottle[:, None] - 0.5))


def lips(vertices: np.ndarray, muzzle, jaw_shapes) -> np.ndarray:
    """(V,) how much lip: near both the muzzle and the jaw (their seam is the mouth),
    at the front of the face."""
    to_muzzle = np.abs(muzzle.distance(vertices))
    to_jaw = np.min([np.abs(shape.distance(vertices)) for shape in jaw_shapes], axis=0)
    seam = np.maximum(to_muzzle, to_jaw)
    return (1.0 - smoothstep(0.4 * LIP_WIDTH, LIP_WIDTH, seam)) * \
        smoothstep(0.36, 0.42, vertices[:, 2])


def claws(vertices: np.ndarray, tips) -> np.ndarray:
    """(V,) how much claw: the far part of each fingertip, on the back of the finger
    (away from the body, the side of the tip's x) and over its end."""
    amount = np.zeros(len(vertices))
    for tip in tips:
        a, b = np.asarray(tip.a, float), np.asarray(tip.b, float)
        t = segment_parameter(vertices, a, b)
        near = tip.distance(vertices) < 0.012
        axis = a + t[:, None] * (b - a)
        outward = (vertices[:, 0] - axis[:, 0]) * np.sign(b[0]) / tip.rb
        back = np.maximum(smoothstep(-0.1, 0.35, outward), smoothstep(0.9, 1.0, t))
        amount = np.maximum(amount, near * back * smoothstep(CLAW_START, CLAW_START + 0.12, t))
    return amount


def tusks(vertices: np.ndarray, nearest: np.ndarray, rows, tusk_shapes, jaw_shapes):
    """(V,) how much tusk: vertices on a tusk, where it stands out of the jaw (its
    blended base is skin)."""
    on = primitive_mask(nearest, rows, tusk_shapes)
    out = np.min([shape.distance(vertices) for shape in jaw_shapes], axis=0)
    return on * smoothstep(0.025, 0.05, out)


def ogre_colors(vertices: np.ndarray, faces: np.ndarray, rows, nearest: np.ndarray,
                named: dict) -> np.ndarray:
    """(V, 3) sRGB vertex colours in [0, 1], rounded.

    rows: the body's (part, primitive, blend) rows; nearest: (V,) each vertex's nearest
    primitive (index into rows); named: the primitives the paints refer to, left side
    (muzzle, jaw, chin, brow, eyeball, tusk, fingertips, thumb_tip) with
    ``mirror`` the function that gives the right side's.
    """
    mirror = named["mirror"]
    both = lambda shape: [shape, mirror(shape)]          # noqa: E731
    colours = skin(vertices, nearest, rows)
    brow = primitive_mask(nearest, rows, both(named["brow"]))
    colours = mix(colours, BROW, 1.0 * brow)
    colours = mix(colours, LIP, lips(vertices, named["muzzle"], [named["jaw"], named["chin"]]))
    colours = mix(colours, EYE, primitive_mask(nearest, rows, both(named["eyeball"])) * 1.0)
    jaw = [named["jaw"], named["chin"], named["muzzle"]]
    colours = mix(colours, IVORY, tusks(vertices, nearest, rows, both(named["tusk"]), jaw))
    tips = [*named["fingertips"], named["thumb_tip"]]
    colours = mix(colours, CLAW, claws(vertices, tips + [mirror(t) for t in tips]))
    average = averaging_operator(faces, len(vertices))
    for _ in range(SMOOTHING):
        colours = average @ colours
    return np.round(np.clip(colours, 0.0, 1.0), DECIMALS)
