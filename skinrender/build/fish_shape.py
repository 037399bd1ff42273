"""The bundled fish's surfaces at rest: the body and its fins, with their texture mapping.

The fish swims along +z (its nose at z = NOSE_Z) with y up, its left side towards +x.
The body is a grid of rings from the tail (σ = 0) to the nose (σ = 1), φ running around
each ring from the back (φ = 0) down the left flank (π/2), under the belly (π) and up
the right flank (3π/2). Its texture coordinates are (1 - σ, BODY_V · φ / 2π): the upper
band of the atlas is the body unrolled, nose at the left; the fins' regions lie below.

Each fin is a thin lens: a star-shaped outline r(α) in its plane, filled by rings ρ r(α)
(ρ = 0 .. 1) on one face and back on the other, its thickness t √(1 - ρ²) closing at the
rim; its texture is a planar projection into its atlas region.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

NOSE_Z, TAIL_Z = 0.92, -0.8     # the body's ends
HEIGHT, WIDTH = 0.5, 0.2        # its largest half height and half width
BODY_RINGS, BODY_SEGMENTS = 46, 48
BODY_V = 0.74                   # the body's share of the atlas, from its top
EYE_SIGMA, EYE_PHI = 0.8, 1.05  # the left eye's centre on the body (the right mirrors it)
EYE_RADIUS, EYE_BULGE = 0.095, 0.035


def smoothstep(edge0, edge1, x):
    t = np.clip((np.asarray(x, dtype=np.float64) - edge0) / (edge1 - edge0), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def body_profile(sigma):
    """(...,) -> z, half height, half width and the centre line's height along the body."""
    sigma = np.asarray(sigma, dtype=np.float64)
    z = TAIL_Z + (NOSE_Z - TAIL_Z) * (1.0 - np.cos(np.pi * sigma)) / 2.0
    envelope = np.sin(np.pi * np.clip(sigma, 0.0, 1.0))
    height = HEIGHT * envelope ** 0.75 * (0.28 + 0.72 * smoothstep(0.02, 0.62, sigma))
    width = WIDTH * envelope ** 0.7 * (0.35 + 0.65 * smoothstep(0.0, 0.55, sigma))
    centre = 0.03 - 0.06 * smoothstep(0.7, 1.0, sigma)
    return z, height, width, centre


def _plain_body(sigma, phi):
    z, height, width, centre = body_profile(sigma)
    cos_phi = np.cos(phi)
    # A rounder belly than back.
    height = height * np.where(cos_phi < 0, 1.04, 1.0)
    return np.stack([width * np.sin(phi), centre + height * cos_phi, z], axis=-1)


def sigma_at(z):
    """(...,) z along the body -> σ there (the inverse of body_profile's z)."""
    t = np.clip((np.asarray(z) - TAIL_Z) / (NOSE_Z - TAIL_Z), 0.0, 1.0)
    return np.arccos(1.0 - 2.0 * t) / np.pi


def back_line(z):
    """(...,) -> the height of the body's back (φ = 0) at z."""
    return _plain_body(sigma_at(z), 0.0)[..., 1]


def belly_line(z):
    """(...,) -> the height of the body's belly (φ = π) at z."""
    return _plain_body(sigma_at(z), np.pi)[..., 1]


def eye_centres() -> np.ndarray:
    """(2, 3) the eyes' centres on the plain body, left (+x) then right."""
    return np.stack([_plain_body(EYE_SIGMA, EYE_PHI), _plain_body(EYE_SIGMA, -EYE_PHI)])


def body_point(sigma, phi) -> np.ndarray:
    """(...,) σ, φ -> (..., 3) points of the body at rest, the eyes bulging out sideways."""
    plain = _plain_body(sigma, phi)
    out = np.zeros_like(plain)
    for centre in eye_centres():
        d = np.linalg.norm(plain - centre, axis=-1) / EYE_RADIUS
        bump = (1.0 - np.minimum(d / 1.25, 1.0) ** 2) ** 2        # 0 from 1.25 radii out
        own_side = np.sign(plain[..., 0]) == np.sign(centre[0])
        out[..., 0] += np.sign(centre[0]) * EYE_BULGE * bump * own_side
    return plain + out


def body_rings() -> tuple[np.ndarray, np.ndarray]:
    """(R,) σ of the rings, and (S,) φ of the points around each."""
    return (np.arange(1, BODY_RINGS + 1) / (BODY_RINGS + 1),
            2.0 * np.pi * np.arange(BODY_SEGMENTS) / BODY_SEGMENTS)


@dataclass(frozen=True)
class Fin:
    """A lens-shaped fin: ``centre`` (3,) of its outline, unit ``across`` and ``along``
    (3,) spanning its plane, the outline's radius as a function of α (angle from
    ``across`` towards ``along``), its half ``thickness`` at the middle, its atlas
    ``region`` (u0, v0, u1, v1), which :attr:`box` maps onto; ``hug``: None, or a
    function of z added to every point's height, so that a fin's root follows the body's
    curve; ``rings`` per face (the last is the rim) and ``segments`` (points per ring)."""

    name: str
    centre: tuple[float, float, float]
    across: tuple[float, float, float]
    along: tuple[float, float, float]
    outline: object
    thickness: float
    region: tuple[float, float, float, float]
    hug: object = None
    rings: int = 8
    segments: int = 40

    @property
    def box(self) -> tuple[float, float, float, float]:
        """(a0, b0, a1, b1): the outline's extent in (across, along) coordinates, and a
        margin of 4 %."""
        outline = self.plane_point(1.0, np.linspace(0.0, 2.0 * np.pi, 721))
        low, high = outline.min(axis=0), outline.max(axis=0)
        margin = 0.04 * (high - low)
        return (*(low - margin), *(high + margin))

    def plane_point(self, rho, alpha) -> np.ndarray:
        """(...,) ρ, α -> (..., 2) (across, along) coordinates in the fin's plane."""
        r = np.asarray(rho) * self.outline(alpha)
        return np.stack([r * np.cos(alpha), r * np.sin(alpha)], axis=-1)

    def texcoords(self, plane: np.ndarray) -> np.ndarray:
        """(..., 2) plane coordinates -> (..., 2) texture coordinates in the region."""
        u0, v0, u1, v1 = self.region
        a0, b0, a1, b1 = self.box
        return np.stack([u0 + (plane[..., 0] - a0) / (a1 - a0) * (u1 - u0),
                         v0 + (plane[..., 1] - b0) / (b1 - b0) * (v1 - v0)], axis=-1)

    def from_texcoords(self, uv: np.ndarray) -> np.ndarray:
        """The inverse of :meth:`texcoords`."""
        u0, v0, u1, v1 = self.region
        a0, b0, a1, b1 = self.box
        return np.stack([a0 + (uv[..., 0] - u0) / (u1 - u0) * (a1 - a0),
                         b0 + (uv[..., 1] - v0) / (v1 - v0) * (b1 - b0)], axis=-1)

    def rho(self, plane: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(..., 2) plane coordinates -> (...,) ρ (1 on the outline) and (...,) α."""
        alpha = np.arctan2(plane[..., 1], plane[..., 0])
        return np.hypot(plane[..., 0], plane[..., 1]) / self.outline(alpha), alpha

    def surface(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(R, S, 3) ring points (one face out to the rim, then back on the other), the
        (2, 3) poles (the faces' middles), and (R, S, 2) their plane coordinates."""
        rho = np.arange(1, self.rings + 1) / self.rings
        side = np.concatenate([np.ones(self.rings), -np.ones(self.rings - 1)])
        rho = np.concatenate([rho, rho[-2::-1]])
        alpha = 2.0 * np.pi * np.arange(self.segments) / self.segments
        plane = self.plane_point(rho[:, None], alpha[None, :])
        lift = side * self.thickness * np.sqrt(np.clip(1.0 - rho ** 2, 0.0, 1.0))
        normal = np.cross(self.across, self.along)
        points = (np.asarray(self.centre) + plane[..., :1] * np.asarray(self.across)
                  + plane[..., 1:] * np.asarray(self.along)
                  + lift[:, None, None] * normal)
        poles = np.asarray(self.centre) + np.outer([self.thickness, -self.thickness], normal)
        if self.hug is not None:
            points[..., 1] += self.hug(points[..., 2])
            poles[:, 1] += self.hug(poles[:, 2])
        return points, poles, plane

    def mirrored(self, name: str) -> "Fin":
        """The same fin on the other side (x -> -x), sharing its atlas region."""
        flip = lambda v: (-v[0], v[1], v[2])      # noqa: E731
        return dataclasses.replace(self, name=name, centre=flip(self.centre),
                                   across=flip(self.across), along=flip(self.along))


def _unit(*v) -> tuple[float, float, float]:
    v = np.asarray(v, dtype=np.float64)
    return tuple(v / np.linalg.norm(v))


def _caudal(alpha):
    # A rounded fan behind the tail, narrow where it is buried in the body.
    c = np.cos(alpha)
    return 0.07 + 0.4 * ((1.0 + c) / 2.0) ** 1.6 * (1.0 + 0.45 * np.sin(alpha) ** 2)


def _ellipse(a, b):
    return lambda alpha: 1.0 / np.sqrt((np.cos(alpha) / a) ** 2 + (np.sin(alpha) / b) ** 2)


def _dorsal(alpha):
    # A long sail with a dip between its spiny front and its soft back.
    return _ellipse(0.3, 0.5)(alpha) * (1.0 - 0.22 * np.exp(-((alpha - 0.25) / 0.28) ** 2))


def _pectoral(alpha):
    # A paddle whose root (towards -across) is narrow.
    return _ellipse(0.2, 0.09)(alpha) * (1.0 - 0.35 * np.cos(alpha - np.pi) ** 8)


FIN_ROW = 0.76      # the fins' regions: one strip below the body's
CAUDAL = Fin("caudal", (0.0, 0.02, -0.74), (0.0, 0.0, -1.0), (0.0, 1.0, 0.0), _caudal, 0.018,
             (0.005, FIN_ROW, 0.335, 0.995))
# The dorsal and anal fins' middle lines run under the back and over the belly.
DORSAL = Fin("dorsal", (0.0, 0.0, -0.05), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0), _dorsal, 0.016,
             (0.345, FIN_ROW, 0.665, 0.995),
             hug=lambda z: back_line(z) - 0.1)
ANAL = Fin("anal", (0.0, 0.0, -0.34), (0.0, -1.0, 0.0), (0.0, 0.0, 1.0), _ellipse(0.24, 0.24),
           0.014, (0.675, FIN_ROW, 0.835, 0.995),
           hug=lambda z: belly_line(z) + 0.08)
PECTORAL_ROOT = (0.165, -0.1, 0.36)     # where the left pectoral fin's joint sits
_ACROSS = _unit(0.45, -0.35, -0.82)     # back, out and down from its root
_ALONG = _unit(*np.cross(np.cross(_ACROSS, (0.0, 1.0, 0.0)), _ACROSS))
PECTORAL = Fin("pectoral_l", tuple(np.asarray(PECTORAL_ROOT) + 0.17 * np.asarray(_ACROSS)),
               _ACROSS, _ALONG, _pectoral, 0.012,
               (0.845, FIN_ROW, 0.995, 0.995), rings=6, segments=28)  # small and rigid


def fins() -> tuple[Fin, ...]:
    return (CAUDAL, DORSAL, ANAL, PECTORAL, PECTORAL.mirrored("pectoral_r"))
