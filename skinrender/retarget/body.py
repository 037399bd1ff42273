"""The geometry retargeting works with: rotations out of world transforms, a rig's body
frame (left, up, forward) and the rotation that turns one bone direction onto another.

Rotations are (..., 3, 3) matrices acting on column vectors.
"""

from __future__ import annotations

import numpy as np

from ..errors import RetargetError


def rotation_part(linear: np.ndarray) -> np.ndarray:
    """(..., 3, 3) linear parts of world transforms -> (..., 3, 3) their rotations: each
    column divided by its length (exact for rotations times any scale of the node's own
    axes, uniform scales above it included)."""
    return linear / np.linalg.norm(linear, axis=-2, keepdims=True)


def unit(v: np.ndarray) -> np.ndarray:
    """(..., 3) -> (..., 3) of unit length (zero vectors stay zero)."""
    length = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(length > 0, length, 1.0)


def body_frame(up: np.ndarray, hip_line: np.ndarray, where: str) -> np.ndarray:
    """(3, 3) columns left, up, forward of a rig at rest.

    up: (3,) hips to head; hip_line: (3,) right thigh to left thigh (or any right joint to
    its left twin). Forward is left x up,
    so that a character standing up +y with its left at +x faces +z (glTF's convention).
    """
    if np.linalg.norm(up) <= 1e-9 * np.linalg.norm(hip_line):
        raise RetargetError(f"{where}: its head is at its hips at rest")
    u = unit(up)
    left = hip_line - np.dot(hip_line, u) * u
    if np.linalg.norm(left) <= 1e-6 * max(np.linalg.norm(hip_line), np.linalg.norm(up)):
        raise RetargetError(f"{where}: its left and right joints lie on the hips-to-head "
                              "line at rest: left and right cannot be told apart")
    left = unit(left)
    return np.stack([left, u, np.cross(left, u)], axis=-1)


def frame_map(a: np.ndarray, b: np.ndarray, axes: np.ndarray) -> np.ndarray:
    """(3, 3) the rotation that turns unit direction ``a`` onto unit direction ``b`` and
    keeps the twist about them fixed by a reference axis: the column of ``axes`` (3, 3)
    farthest from being parallel to either (a limb's forward, a foot's left), which the
    rotation keeps on the same side of the bone. Where a and b are perpendicular to it
    this is the smallest rotation from a to b."""
    reference = axes[:, np.argmax(np.minimum(np.linalg.norm(np.cross(axes.T, a), axis=-1),
                                             np.linalg.norm(np.cross(axes.T, b), axis=-1)))]
    return bone_frame(b, reference) @ bone_frame(a, reference).T


def hinge_map(a: np.ndarray, hinge_a: np.ndarray, b: np.ndarray, hinge_b: np.ndarray):
    """(3, 3) the rotation that turns unit direction ``a`` onto ``b`` and the bending axis
    ``hinge_a`` (made perpendicular to a) onto ``hinge_b`` (made perpendicular to b); None
    where an axis lies too close to its bone (within 12 degrees) to fix the twist."""
    for d, h in ((a, hinge_a), (b, hinge_b)):
        if np.linalg.norm(np.cross(unit(d), unit(h))) < 0.2:
            return None
    return bone_frame(b, hinge_b) @ bone_frame(a, hinge_a).T


def bone_frame(direction: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """(3, 3) an orthonormal frame: the direction, the reference made perpendicular to it,
    and their cross product."""
    d = unit(direction)
    n = unit(reference - np.dot(reference, d) * d)
    return np.stack([d, n, np.cross(d, n)], axis=-1)


def smallest_rotation(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(..., 3, 3) the smallest rotations turning (..., 3) directions a onto b (Rodrigues
    about a x b; identity where they are parallel, a half turn about some perpendicular
    where they are opposite)."""
    a, b = unit(a), unit(b)
    axis = np.cross(a, b)
    sine = np.linalg.norm(axis, axis=-1)
    cosine = np.sum(a * b, axis=-1)
    # Opposite directions: any perpendicular axis; the one from a x (x or y).
    fallback = np.cross(a, np.where(np.abs(a[..., :1]) < 0.9, [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]))
    axis = np.where((sine < 1e-12)[..., None], fallback, axis)
    k = unit(axis)
    cross = np.zeros(k.shape[:-1] + (3, 3))
    cross[..., 0, 1], cross[..., 0, 2], cross[..., 1, 2] = -k[..., 2], k[..., 1], -k[..., 0]
    cross = cross - np.swapaxes(cross, -1, -2)
    angle = np.arctan2(sine, cosine)
    s, c = np.sin(angle)[..., None, None], np.cos(angle)[..., None, None]
    return np.eye(3) + s * cross + (1 - c) * (cross @ cross)
