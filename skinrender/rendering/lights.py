"""The lights: the homework's headlight, or a three-point rig (key, fill, rim) that turns
with the camera, so that a model is lit alike from every view.

A light is given by where it is seen from the model: an azimuth around the vertical axis
(0 is the camera's side, positive towards the camera's right, 180 behind the model) and an
elevation above the horizon, in degrees. Only the key light casts a shadow. pyrender
draws a shadow map for every directional light once directional shadows are on, so the
fill and rim are point lights far away instead (1000 times the frame's depth: across the
model they differ from parallel light by about a tenth of a degree and their falloff by
0.2 %), which cast none.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

FAR = 1000.0     # point lights' distance, in draw units (about the farthest model depth)


@dataclass(frozen=True)
class Light:
    """One light. kind: "headlight" (shines along the view), "directional" or "point";
    azimuth, elevation: degrees (see the module docstring); intensity: pyrender's
    (lux for directional light; a point light's is scaled by FAR² so that it lights the
    model as much); shadow: whether it casts the floor's shadow; colour: linear RGB that
    the intensity is given in (white: 1, 1, 1).

    A headlight's azimuth and elevation turn it away from the view direction in the
    camera's own axes (towards its right, towards its up): 0, 0 shines along the view.
    """

    name: str
    kind: str
    intensity: float
    azimuth: float = 0.0
    elevation: float = 0.0
    shadow: bool = False
    colour: tuple[float, float, float] = (1.0, 1.0, 1.0)


@dataclass(frozen=True)
class Lighting:
    """The lights of a render and pyrender's ambient light (grey level, linear)."""

    name: str
    lights: tuple[Light, ...]
    ambient: float

    @property
    def key(self) -> Light | None:
        """The light that casts shadows, if any."""
        return next((light for light in self.lights if light.shadow), None)


# The homework viewer's look: a light from the eye plus ambient light.
HEADLIGHT = Lighting("headlight", (Light("head", "headlight", 2.0),), ambient=0.3)
# Key high on the camera's left, so that its shadow falls behind the model to the right
# where the floor shows; a dimmer fill low on the right opens up the key's shade; the
# rim, from behind and above, draws a bright edge along the silhouette.
THREE_POINT = Lighting("three-point", (
    Light("key", "directional", 2.6, azimuth=-40.0, elevation=50.0, shadow=True),
    Light("fill", "point", 0.9, azimuth=55.0, elevation=10.0),
    Light("rim", "point", 1.6, azimuth=160.0, elevation=35.0),
), ambient=0.22)


def check_relightable(current: Lighting, new: Lighting) -> None:
    """A ValueError unless ``new`` has ``current``'s lights, by name and kind, and the
    same key light: what a renderer made with ``current`` can take without rebuilding."""
    kinds = {light.name: light.kind for light in current.lights}
    if kinds != {light.name: light.kind for light in new.lights} \
            or len(new.lights) != len(current.lights):
        raise ValueError(f"lighting {new.name!r} has other lights than {current.name!r}")
    if (current.key and current.key.name) != (new.key and new.key.name):
        raise ValueError(f"lighting {new.name!r} has another key light than {current.name!r}")


def rig_axes(camera_pose: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The rig's (3,) axes for a (4, 4) camera pose: right and towards the camera, both
    horizontal, and up (world y). A camera looking straight up or down uses its own."""
    back = np.asarray(camera_pose, dtype=np.float64)[:3, 2]
    up = np.array([0.0, 1.0, 0.0])
    towards = back - up * back[1]
    if np.linalg.norm(towards) < 1e-6:
        return camera_pose[:3, 0].copy(), camera_pose[:3, 1].copy(), back.copy()
    towards /= np.linalg.norm(towards)
    return np.cross(up, towards), up, towards


def direction_to(light: Light, camera_pose: np.ndarray) -> np.ndarray:
    """(3,) unit vector from the model towards the light."""
    if light.kind == "headlight":
        if light.azimuth == 0.0 and light.elevation == 0.0:
            return np.asarray(camera_pose, dtype=np.float64)[:3, 2].copy()
        pose = np.asarray(camera_pose, dtype=np.float64)
        right, up, towards = pose[:3, 0], pose[:3, 1], pose[:3, 2]
    else:
        right, up, towards = rig_axes(camera_pose)
    azimuth, elevation = np.radians(light.azimuth), np.radians(light.elevation)
    flat = np.sin(azimuth) * right + np.cos(azimuth) * towards
    return np.cos(elevation) * flat + np.sin(elevation) * up


def facing_pose(direction: np.ndarray, position=(0.0, 0.0, 0.0)) -> np.ndarray:
    """(4, 4) pose whose +z is ``direction`` (pyrender's lights shine along -z)."""
    z = np.asarray(direction, dtype=np.float64)
    z = z / np.linalg.norm(z)
    helper = np.array([0.0, 1.0, 0.0]) if abs(z[1]) < 0.9 else np.array([1.0, 0.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    pose = np.eye(4)
    pose[:3, 0], pose[:3, 1], pose[:3, 2], pose[:3, 3] = x, np.cross(z, x), z, position
    return pose


def light_pose(light: Light, camera_pose: np.ndarray) -> np.ndarray:
    """(4, 4) pose of the light's node in draw coordinates (the eye at the origin) for a
    (4, 4) camera pose."""
    if light.kind == "headlight" and light.azimuth == 0.0 and light.elevation == 0.0:
        pose = np.array(camera_pose, dtype=np.float64)
        pose[:3, 3] = 0.0
        return pose
    direction = direction_to(light, camera_pose)
    position = FAR * direction if light.kind == "point" else (0.0, 0.0, 0.0)
    return facing_pose(direction, position)


def pyrender_intensity(light: Light) -> float:
    """The intensity pyrender is given for ``light`` (see :class:`Light`)."""
    return light.intensity * FAR ** 2 if light.kind == "point" else light.intensity


def pyrender_light(pyrender, light: Light):
    """The pyrender light object for ``light``."""
    colour = np.asarray(light.colour, dtype=np.float64)
    if light.kind == "point":
        return pyrender.PointLight(color=colour, intensity=pyrender_intensity(light))
    return pyrender.DirectionalLight(color=colour, intensity=pyrender_intensity(light))


def relight(node_light, light: Light) -> None:
    """Give a pyrender light object made by :func:`pyrender_light` the colour and
    intensity of ``light`` (of the same kind): the next render uses them."""
    node_light.color = np.asarray(light.colour, dtype=np.float64)
    node_light.intensity = pyrender_intensity(light)
