"""``--light random``: the key light turned, scaled and tinted, drawn once per view.

The key light is the one that casts the floor's shadow, or, in a lighting without one
(the homework's headlight), the first light. Its direction (relative to the camera, as
lights are given: :mod:`..rendering.lights`) is turned by a random rotation of at most
MAX_TURN degrees, uniform on that cap of the sphere; its intensity is scaled by a factor
uniform in SCALES; its colour is a blackbody's at a temperature uniform in KELVIN
(4000 K warm, 9000 K cool, about 6500 K white), as linear sRGB of luminance 1, so that
the tint moves the hue and not the brightness. The other lights stay as they are.

Per view and not per frame: a view is a sequence, and a light that jumped from frame to
frame would flicker through it and break the brightness constancy that flow training
relies on; the views of one frame differ.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..rendering.lights import Light, Lighting
from .seeds import LIGHT, generator

MAX_TURN = 30.0           # degrees
SCALES = (0.8, 1.2)
KELVIN = (4000.0, 9000.0)
# XYZ -> linear sRGB (IEC 61966-2-1)
SRGB_FROM_XYZ = np.array([[3.2406, -1.5372, -0.4986],
                          [-0.9689, 1.8758, 0.0415],
                          [0.0557, -0.2040, 1.0570]])
LUMINANCE = np.array([0.2126, 0.7152, 0.0722])


def planckian_xy(kelvin: float) -> tuple[float, float]:
    """CIE 1931 (x, y) of a blackbody at 1667 K to 25000 K (Kim et al.'s cubic fit of the
    Planckian locus)."""
    t = float(kelvin)
    if not 1667.0 <= t <= 25000.0:
        raise ValueError(f"colour temperature {t} K is outside 1667..25000 K")
    if t <= 4000.0:
        x = -0.2661239e9 / t ** 3 - 0.2343589e6 / t ** 2 + 0.8776956e3 / t + 0.179910
    else:
        x = -3.0258469e9 / t ** 3 + 2.1070379e6 / t ** 2 + 0.2226347e3 / t + 0.240390
    if t <= 2222.0:
        y = -1.1063814 * x ** 3 - 1.34811020 * x ** 2 + 2.18555832 * x - 0.20219683
    elif t <= 4000.0:
        y = -0.9549476 * x ** 3 - 1.37418593 * x ** 2 + 2.09137015 * x - 0.16748867
    else:
        y = 3.0817580 * x ** 3 - 5.87338670 * x ** 2 + 3.75112997 * x - 0.37001483
    return x, y


def colour_temperature(kelvin: float) -> tuple[float, float, float]:
    """Linear sRGB of a blackbody at ``kelvin``, scaled to luminance 1."""
    x, y = planckian_xy(kelvin)
    rgb = SRGB_FROM_XYZ @ np.array([x / y, 1.0, (1.0 - x - y) / y])
    rgb = np.maximum(rgb, 0.0)
    return tuple(float(c) for c in rgb / float(LUMINANCE @ rgb))


def direction_of(azimuth: float, elevation: float) -> np.ndarray:
    """(3,) unit vector (right, up, towards) of a light's azimuth and elevation."""
    a, e = np.radians(azimuth), np.radians(elevation)
    return np.array([np.sin(a) * np.cos(e), np.sin(e), np.cos(a) * np.cos(e)])


def angles_of(direction: np.ndarray) -> tuple[float, float]:
    """(azimuth, elevation) in degrees of a (3,) unit (right, up, towards) vector."""
    azimuth = float(np.degrees(np.arctan2(direction[0], direction[2])))
    return azimuth, float(np.degrees(np.arcsin(np.clip(direction[1], -1.0, 1.0))))


def turned_on_cap(direction: np.ndarray, rng: np.random.Generator,
                  max_degrees: float = MAX_TURN) -> np.ndarray:
    """(3,) unit ``direction`` turned to a point uniform on the cap of the sphere within
    ``max_degrees`` of it (cos of the angle uniform, the turn's own axis uniform)."""
    cos_angle = rng.uniform(np.cos(np.radians(max_degrees)), 1.0)
    spin = rng.uniform(0.0, 2.0 * np.pi)
    helper = np.array([1.0, 0.0, 0.0]) if abs(direction[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    first = np.cross(direction, helper)
    first /= np.linalg.norm(first)
    second = np.cross(direction, first)
    sin_angle = np.sqrt(max(0.0, 1.0 - cos_angle ** 2))
    return cos_angle * direction + sin_angle * (np.cos(spin) * first + np.sin(spin) * second)


def key_of(lighting: Lighting) -> Light:
    """The light that ``--light random`` varies (see the module docstring)."""
    return lighting.key or lighting.lights[0]


def varied(lighting: Lighting, seed: int, view: int) -> Lighting:
    """``lighting`` with its key light varied for view ``view`` of a run with ``seed``."""
    rng = generator(seed, LIGHT, 0, view)
    key = key_of(lighting)
    direction = turned_on_cap(direction_of(key.azimuth, key.elevation), rng)
    azimuth, elevation = angles_of(direction)
    scale = float(rng.uniform(*SCALES))
    kelvin = float(rng.uniform(*KELVIN))
    light = dataclasses.replace(key, azimuth=azimuth, elevation=elevation,
                                intensity=key.intensity * scale,
                                colour=colour_temperature(kelvin))
    lights = tuple(light if other is key else other for other in lighting.lights)
    return dataclasses.replace(lighting, name=f"{lighting.name} (varied)", lights=lights)


def light_record(lighting: Lighting, camera_pose: np.ndarray) -> dict:
    """The key light as the annotations record it: its direction towards the light in
    world coordinates, its azimuth and elevation as given (relative to the camera), its
    intensity and its linear RGB colour."""
    from ..rendering.lights import direction_to

    key = key_of(lighting)
    return {"name": key.name, "direction_world": direction_to(key, camera_pose).tolist(),
            "azimuth": key.azimuth, "elevation": key.elevation,
            "intensity": key.intensity, "colour": list(key.colour)}
