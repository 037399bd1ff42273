"""Seeded variation for datasets: random views, background images and a varied key light,
every draw reproducible from one seed (:mod:`.seeds`), whatever order frames are rendered
in and however ``--jobs`` splits them."""

from .backgrounds import BackgroundImages
from .lights import colour_temperature, varied
from .seeds import BACKGROUND, LIGHT, VIEWS, draw_seed, generator
from .views import random_views, view_angles

__all__ = ["BackgroundImages", "colour_temperature", "varied", "BACKGROUND", "LIGHT",
           "VIEWS", "draw_seed", "generator", "random_views", "view_angles"]
