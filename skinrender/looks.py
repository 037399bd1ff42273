"""How a model is drawn: the View (size, backend, skinning method, cameras, diagnostic views,
material, floor, supersampling) and what follows from it for every part (its material,
UVs and colours, culling) and for the lights."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .model import GREY, Model
from .overlays import heat_colours, weight_colours
from .rendering import DrawPart, Renderer, homework_part
from .srgb import linear_rgba
from .rendering.floor import Floor
from .rendering.lights import HEADLIGHT, THREE_POINT, Lighting
from .rendering.parts import WHITE

ALL_JOINTS = "all"
MATERIALS = ("model", "grey")


@dataclass(frozen=True)
class View:
    """How to look at a model.

    size: (width, height); backend: auto, egl or osmesa; method: lbs or dqs; orbit: the
    orbit camera instead of the fixed view; skeleton: draw the joints over the image;
    weights: None, ALL_JOINTS (every joint's colour) or a joint index (its heat map);
    directions: the views, each a unit (x, y, z) from the model's centre towards the
    camera, rendered one after the other for every frame; none: the homework's view;
    material: "model" (its own colours or glTF materials) or "grey" (the homework's);
    floor: a floor under the lowest point of the shot, with the key light's shadow;
    ssaa: supersampling factor (1: off; 2, 3: drawn at that many times the size); up:
    the model's up axis, "y" or "z" (a z-up model is turned upright).
    """

    size: tuple[int, int]
    backend: str = "auto"
    method: str = "lbs"
    orbit: bool = False
    skeleton: bool = False
    weights: str | int | None = None
    directions: tuple[tuple[float, float, float], ...] = ()
    material: str = "model"
    floor: bool = False
    ssaa: int = 1
    up: str = "y"

    @property
    def count(self) -> int:
        """How many views each frame is rendered in."""
        return max(1, len(self.directions))


def part_colours(model: Model, weights) -> list[np.ndarray | None]:
    """Per part, (V, 3) sRGB colours of the weights view, or None without it."""
    if weights is None:
        return [None] * len(model.parts)
    colours = []
    for part in model.parts:
        dense = model.joint_weights(part)
        colours.append(weight_colours(dense) if weights == ALL_JOINTS
                       else heat_colours(dense[:, int(weights)]))
    return colours


def draw_parts(model: Model, view: View) -> list[DrawPart]:
    """How each part is drawn: a folder's mesh in the homework's grey, or white under its
    own vertex colours; a glTF part with its material, UVs and vertex colours (back faces
    culled unless double-sided); in the weights view, white under the weight colours;
    with material "grey", every part in the homework's grey."""
    drawn = []
    grey = view.material == "grey"
    for part, colours in zip(model.parts, part_colours(model, view.weights)):
        if model.kind == "folder":
            own = None if grey else part.colors
            drawn.append(homework_part(part.faces, part.vertices, colours, linear=own))
            continue
        material, texcoords, vertex_colours = part.material, None, part.colors
        if colours is not None:
            material = dataclasses.replace(WHITE, double_sided=part.material.double_sided)
            vertex_colours = linear_rgba(colours)
        elif grey:
            material = dataclasses.replace(GREY, double_sided=part.material.double_sided)
            vertex_colours = None
        elif material.texture is not None:
            texcoords = part.texcoords[material.texcoord]
        drawn.append(DrawPart(faces=part.faces, material=material, texcoords=texcoords,
                              colors=vertex_colours,
                              flat=part.normals is None and not part.smooth_normals,
                              cull=not material.double_sided))
    return drawn


def in_colour(part: DrawPart) -> bool:
    """Whether a part is drawn in colours of its own rather than the homework's grey:
    vertex colours, a texture or another base colour."""
    return (part.colors is not None or part.material.texture is not None
            or tuple(part.material.base_color[:3]) != tuple(GREY.base_color[:3]))


def lighting(parts: list[DrawPart], view: View, shadows: bool = False) -> Lighting:
    """The three-point rig with the floor (or a set) or where a part is drawn in colours
    of its own; the homework's headlight for the homework's grey and the weights view."""
    if view.floor or shadows:
        return THREE_POINT
    if view.weights is not None or not any(in_colour(part) for part in parts):
        return HEADLIGHT
    return THREE_POINT


def make_renderer(models, view: View, floor: Floor | None = None,
                  shadows: bool = False) -> Renderer:
    """The renderer of a view of a model, or of a scene's models (a list, in draw
    order): their parts, lights, floor and supersampling; ``shadows``: the key light's
    shadow on everything drawn (a scene's set), not only on the floor."""
    models = models if isinstance(models, (list, tuple)) else [models]
    parts = [part for model in models for part in draw_parts(model, view)]
    return Renderer(parts, view.size, view.backend, ssaa=view.ssaa,
                    lighting=lighting(parts, view, shadows), floor=floor, shadows=shadows)
