"""The bundled capsule: a smooth, ringed capsule along y on a 4-joint chain.

Poses: 1 rest, 2 bent 90° about z one way, 3 the other way, 4 a 180° twist about y
spread along the chain (the candy-wrapper test for dual quaternion skinning).
"""

from __future__ import annotations

import numpy as np

from ..quaternions import axis_angle_to_quaternion
from .model_folder import write_model_folder

RADIUS = 0.3
LENGTH = 2.0          # the cylindrical part, from y = 0 to y = LENGTH
JOINTS = 4            # one joint every LENGTH / JOINTS, the root at y = 0
RINGS = 48            # rings along the cylinder (it must bend smoothly)
CAP_RINGS = 8         # rings per hemispherical cap, poles excluded
SEGMENTS = 32         # vertices per ring


def capsule_mesh() -> tuple[np.ndarray, np.ndarray]:
    """(V, 3) vertices ring by ring from the bottom pole up, and (F, 3) outward faces."""
    cap = np.linspace(0.0, np.pi / 2, CAP_RINGS + 1, endpoint=False)[1:]
    # Ring heights and radii: bottom cap, cylinder, top cap.
    heights = np.concatenate([-RADIUS * np.cos(cap),
                              np.linspace(0.0, LENGTH, RINGS + 1),
                              LENGTH + RADIUS * np.sin(cap)])
    radii = np.concatenate([RADIUS * np.sin(cap), np.full(RINGS + 1, RADIUS),
                            RADIUS * np.cos(cap)])
    angle = 2 * np.pi * np.arange(SEGMENTS) / SEGMENTS
    rings = np.stack([np.outer(radii, np.cos(angle)),
                      np.repeat(heights[:, None], SEGMENTS, axis=1),
                      -np.outer(radii, np.sin(angle))], axis=-1).reshape(-1, 3)
    bottom, top = np.array([[0.0, -RADIUS, 0.0]]), np.array([[0.0, LENGTH + RADIUS, 0.0]])
    vertices = np.concatenate([bottom, rings, top])

    ring_count = len(heights)
    ring = lambda r: 1 + r * SEGMENTS + np.arange(SEGMENTS)  # noqa: E731
    nxt = lambda idx: np.roll(idx, -1)                         # noqa: E731
    faces = [np.stack([np.zeros(SEGMENTS, int), nxt(ring(0)), ring(0)], axis=1)]
    for r in range(ring_count - 1):
        a, b = ring(r), ring(r + 1)
        faces.append(np.stack([a, nxt(a), nxt(b)], axis=1))
        faces.append(np.stack([a, nxt(b), b], axis=1))
    last = ring(ring_count - 1)
    faces.append(np.stack([last, nxt(last), np.full(SEGMENTS, len(vertices) - 1)], axis=1))
    return vertices, np.concatenate(faces).astype(np.int64)


def capsule_weights(vertices: np.ndarray) -> np.ndarray:
    """(V, 3) -> (V, JOINTS) smooth weights, a quadratic B-spline along y (<= 3 influences).

    Joint j drives the segment [j, j + 1] * LENGTH / JOINTS; the kernels sum to 1
    everywhere, and the mass beyond the ends goes to the end joints.
    """
    s = np.clip(vertices[:, 1] / (LENGTH / JOINTS), 0.0, JOINTS) - 0.5
    weights = np.zeros((len(vertices), JOINTS + 2))    # one extra kernel beyond each end
    for j in range(-1, JOINTS + 1):
        weights[:, j + 1] = _quadratic_bspline(s - j)
    weights[:, 1] += weights[:, 0]
    weights[:, JOINTS] += weights[:, JOINTS + 1]
    weights = weights[:, 1:JOINTS + 1]
    return weights / weights.sum(axis=1, keepdims=True)


def _quadratic_bspline(x: np.ndarray) -> np.ndarray:
    x = np.abs(x)
    return np.where(x < 0.5, 0.75 - x * x, np.where(x < 1.5, 0.5 * (1.5 - x) ** 2, 0.0))


def capsule_rig() -> tuple[np.ndarray, np.ndarray]:
    """(J,) parents of a simple chain and (J, 3) offsets up the y axis."""
    parents = np.arange(JOINTS) - 1
    offsets = np.zeros((JOINTS, 3))
    offsets[1:, 1] = LENGTH / JOINTS
    return parents, offsets


def capsule_poses() -> np.ndarray:
    """(4, J, 4): rest, bend +90° and -90° about z, twist 180° about y, spread over joints 1..J-1."""
    bent = JOINTS - 1
    identity = np.tile([1.0, 0.0, 0.0, 0.0], (JOINTS, 1))

    def spread(axis, total):
        pose = identity.copy()
        pose[1:] = axis_angle_to_quaternion(np.tile(axis, (bent, 1)), np.full(bent, total / bent))
        return pose

    z, y = np.array([0.0, 0.0, 1.0]), np.array([0.0, 1.0, 0.0])
    return np.stack([identity, spread(z, np.pi / 2), spread(z, -np.pi / 2), spread(y, np.pi)])


def build_capsule(folder) -> None:
    vertices, faces = capsule_mesh()
    parents, offsets = capsule_rig()
    write_model_folder(folder, vertices=vertices, faces=faces, parents=parents,
                       offsets=offsets, weights=capsule_weights(vertices),
                       poses=capsule_poses(),
                       joint_names=[f"segment{j}" for j in range(JOINTS)],
                       header="skinrender capsule, written by skinrender.build.capsule")
