"""Anny's rest body from its six phenotype parameters, in numpy.

Anny (NAVER, arXiv:2511.03589) blends MakeHuman's macro targets: the rest mesh is the
base mesh plus each target times a coefficient, the product of one piecewise-linear
("hat") weight per variable the target is a corner of. Each parameter runs over [0, 1]
and is clamped to its anchors:

- gender: 0 male, 1 female (anchors male 0, female 1);
- age: anchors baby 0, child 1/3, young 2/3, old 1 (Anny's newborn anchor, -1/3, lies
  outside the range and so weighs nothing);
- muscle and weight: anchors min 0, average 0.5, max 1;
- height: min 0, max 1; proportions: ideal 0, uncommon 1;

and Anny's three race targets weigh a third each (its default), its cup size and
firmness sit at their average (no breast target weighs). The joints (each bone's head)
are the mean of the rest vertices that the rig names. The frame is MakeHuman's, in
metres: y up, facing +z (Anny's is z up, facing -y: Anny's (x, y, z) is ours (x, -z, y)).
"""

from __future__ import annotations

import functools

import numpy as np

from .data import HumanData, RigData

PHENOTYPES = ("gender", "age", "muscle", "weight", "height", "proportions")
DEFAULT = 0.5
# Each variable's anchors: (names as the targets' labels write them, positions)
ANCHORS = {
    "gender": (("male", "female"), (0.0, 1.0)),
    "age": (("newborn", "baby", "child", "young", "old"), (-1 / 3, 0.0, 1 / 3, 2 / 3, 1.0)),
    "muscle": (("minmuscle", "averagemuscle", "maxmuscle"), (0.0, 0.5, 1.0)),
    "weight": (("minweight", "averageweight", "maxweight"), (0.0, 0.5, 1.0)),
    "height": (("minheight", "maxheight"), (0.0, 1.0)),
    "proportions": (("idealproportions", "uncommonproportions"), (0.0, 1.0)),
}
RACE_SHARE = 1 / 3      # african, asian, caucasian: Anny's default mix
DENSITY = 980.0         # kg/m^3, as Anny's anthropometry assumes


def hat_weights(value: float, anchors) -> np.ndarray:
    """(A,) the piecewise-linear interpolation weights of ``value`` (clamped to the
    anchors) over the increasing ``anchors``: two neighbours share it, the rest 0."""
    a = np.asarray(anchors, dtype=np.float64)
    v = min(max(float(value), a[0]), a[-1])
    upper = int(np.clip(np.searchsorted(a, v, side="left"), 1, len(a) - 1))
    alpha = (v - a[upper - 1]) / (a[upper] - a[upper - 1])
    weights = np.zeros(len(a))
    weights[upper - 1], weights[upper] = 1.0 - alpha, alpha
    return weights


@functools.lru_cache(maxsize=4)
def _component_table(labels: tuple[str, ...]) -> tuple[np.ndarray, tuple[str, ...]]:
    """(K, C) for each target the indices of its corners into the flat list of anchor
    names (padded with the index of a constant 1.0 entry), and that list (the last two
    entries: 'race' for a race's share, '1' for padding)."""
    names = [n for variable in PHENOTYPES for n in ANCHORS[variable][0]] + ["race", "1"]
    index = {n: i for i, n in enumerate(names)}
    races = ("african", "asian", "caucasian")
    rows = []
    for label in labels:
        corners = label.split(":", 1)[1].split("-")
        rows.append([index["race"] if c in races else index[c] for c in corners])
    width = max(len(r) for r in rows)
    table = np.full((len(rows), width), index["1"], dtype=np.int64)
    for k, row in enumerate(rows):
        table[k, :len(row)] = row
    return table, tuple(names)


def coefficients(data: HumanData, body: dict) -> np.ndarray:
    """(K,) each target's coefficient for ``body`` ({phenotype: value})."""
    table, names = _component_table(data.target_labels)
    flat = np.concatenate([hat_weights(body.get(v, DEFAULT), ANCHORS[v][1])
                           for v in PHENOTYPES] + [np.array([RACE_SHARE, 1.0])])
    return np.prod(flat[table], axis=1)


def rest_vertices(data: HumanData, body: dict) -> np.ndarray:
    """(V, 3) the rest mesh: template + sum_k c_k T_k over the targets that weigh (at
    most 92 of the 348: two anchors a variable). One target at a time, straight from the
    memory-mapped rows (a loop over targets, not vertices: gathering the rows into one
    array first would copy 40 MB a body)."""
    c = coefficients(data, body)
    vertices = data.template.copy()
    scaled = np.empty_like(vertices)
    for k in np.flatnonzero(c):
        np.multiply(data.targets[k], c[k], out=scaled)
        vertices += scaled
    return vertices


def joint_heads(rig: RigData, vertices: np.ndarray) -> np.ndarray:
    """(B, 3) each bone's head: the mean of the vertices its rig names."""
    flat, starts = _head_index(rig)
    sums = np.add.reduceat(vertices[flat], starts, axis=0)
    return sums / np.diff(np.append(starts, len(flat)))[:, None]


@functools.lru_cache(maxsize=8)
def _head_index(rig: RigData) -> tuple[np.ndarray, np.ndarray]:
    lengths = [len(h) for h in rig.heads]
    return np.concatenate(rig.heads).astype(np.int64), np.cumsum([0] + lengths[:-1])


def triangles(quads: np.ndarray) -> np.ndarray:
    """(F, 4) quads (a triangle repeats its last corner) -> (T, 3) triangles, each quad
    split along its first diagonal, degenerate halves dropped."""
    first, second = quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]
    keep = quads[:, 2] != quads[:, 3]
    return np.concatenate([first, second[keep]])


def measures(vertices: np.ndarray, faces: np.ndarray) -> dict:
    """Anny's anthropometry of a rest body, (V, 3) vertices that (T, 3) triangles all use:
    ``stature`` (m, the height of their bounding box), ``mass`` (kg: the closed
    surface's volume times 980 kg/m^3, eyes and tongue included as Anny counts them) and
    ``bmi`` (kg/m^2)."""
    stature = float(vertices[:, 1].max() - vertices[:, 1].min())
    v0, v1, v2 = (vertices[faces[:, i]] for i in range(3))
    volume = abs(float(np.einsum("ij,ij->", np.cross(v0, v1), v2)) / 6.0)
    mass = volume * DENSITY
    return {"stature": stature, "mass": mass, "bmi": mass / stature ** 2}
