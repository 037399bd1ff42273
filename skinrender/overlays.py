"""Diagnostic views: vertex colours from the skinning weights, and the skeleton drawn
over a rendered image.

Weights view: joint j gets colour JOINT_PALETTE[j mod 7], the Okabe-Ito colour-blind safe
palette without its black (Okabe and Ito, "Color Universal Design", 2008); a vertex's
colour is the weighted mean Σ_j w_j colour(j) in sRGB, so a blend of two joints shows as
the mix of their colours. (The homework added 0.4 of red, green or blue by j mod 3 to a
0.4 grey, which repeats every third joint and makes blends of joints hard to tell apart.)
One joint's weights show as a heat map: viridis (van der Walt and Smith, matplotlib 2.0's
default), dark purple at weight 0 to yellow at weight 1, linear between its 9 stops.

Skeleton overlay, as the homework's S key: bones as lines coloured by the parent joint's
index mod 3 (red, green, blue), joints as magenta dots, drawn over the mesh with no depth
test.
"""

from __future__ import annotations

import numpy as np

from .annotations import project, to_camera, world_to_camera
from .rendering import YFOV


def _hex_colours(*codes: str) -> np.ndarray:
    return np.array([[int(c[i:i + 2], 16) / 255 for i in (1, 3, 5)] for c in codes])


# Okabe-Ito, ordered so that consecutive joints (often parent and child) contrast: blue,
# orange, bluish green, vermillion, sky blue, yellow, reddish purple.
JOINT_PALETTE = _hex_colours("#0072B2", "#E69F00", "#009E73", "#D55E00", "#56B4E9",
                             "#F0E442", "#CC79A7")
# viridis at 0, 1/8, ..., 1 (the values of R's viridis(9)).
VIRIDIS = _hex_colours("#440154", "#472D7B", "#3B528B", "#2C728E", "#21908C", "#27AD81",
                       "#5DC863", "#AADC32", "#FDE725")

JOINT_COLOUR = (255, 0, 255)                                  # magenta
BONE_COLOURS = ((255, 0, 0), (0, 255, 0), (0, 0, 255))       # by parent index mod 3


# --- weights ------------------------------------------------------------------------------

def joint_colours(joint_count: int) -> np.ndarray:
    """(J, 3) in [0, 1]: each joint's colour in the weights view."""
    return JOINT_PALETTE[np.arange(joint_count) % len(JOINT_PALETTE)]


def weight_colours(weights: np.ndarray) -> np.ndarray:
    """(V, J) weights -> (V, 3) colours in [0, 1], Σ_j w_j joint_colours(J)[j]."""
    weights = np.asarray(weights, dtype=np.float64)
    return np.clip(weights @ joint_colours(weights.shape[1]), 0.0, 1.0)


def heat_colours(values: np.ndarray) -> np.ndarray:
    """(V,) values in [0, 1] (one joint's weights) -> (V, 3) viridis colours in [0, 1]."""
    stops = np.linspace(0.0, 1.0, len(VIRIDIS))
    values = np.clip(np.asarray(values, dtype=np.float64), 0.0, 1.0)
    return np.stack([np.interp(values, stops, VIRIDIS[:, c]) for c in range(3)], axis=-1)


# --- skeleton -----------------------------------------------------------------------------

def project_points(points: np.ndarray, camera_pose: np.ndarray, size: tuple[int, int],
                   yfov: float = YFOV) -> tuple[np.ndarray, np.ndarray]:
    """World points to pixel coordinates through the renderer's perspective camera.

    points: (N, 3); camera_pose: (4, 4) camera-to-world (looking down -z); size: (width,
    height). Returns (N, 2) pixel coordinates (x right, y down, pixel centres at integers)
    and (N,) bool, True for points in front of the camera.
    """
    camera = to_camera(points, world_to_camera(camera_pose))
    in_front = camera[:, 2] > 0
    camera[~in_front, 2] = 1.0          # finite pixels for every point; in_front tells
    return project(camera, size, yfov) - 0.5, in_front     # OpenCV's centres are at 0.5


def draw_skeleton(image: np.ndarray, joint_positions: np.ndarray, parents: np.ndarray,
                  camera_pose: np.ndarray, yfov: float = YFOV) -> np.ndarray:
    """The skeleton drawn over an (H, W, 3) uint8 image; returns a new image.

    joint_positions: (J, 3) world positions; parents: (J,), -1 for roots; camera_pose:
    (4, 4) the pose the image was rendered from. Joints behind the camera are left out.
    """
    from PIL import Image, ImageDraw

    height, width = image.shape[:2]
    pixels, in_front = project_points(joint_positions, camera_pose, (width, height), yfov)
    line_width = max(1, round(min(width, height) / 150))
    radius = max(2, round(min(width, height) / 80))
    canvas = Image.fromarray(image)
    draw = ImageDraw.Draw(canvas)
    for child, parent in enumerate(parents):
        if parent >= 0 and in_front[child] and in_front[parent]:
            draw.line([tuple(pixels[parent]), tuple(pixels[child])],
                      fill=BONE_COLOURS[parent % 3], width=line_width)
    for (x, y), visible in zip(pixels, in_front):
        if visible:
            draw.ellipse([x - radius, y - radius, x + radius, y + radius], fill=JOINT_COLOUR)
    return np.asarray(canvas)
