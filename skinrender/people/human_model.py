"""A person as a skinrender Model: Anny's rest body (:mod:`.anny`) with a MakeHuman rig.

The mesh is the vertices of MakeHuman's base mesh that its body, eyes and tongue use, in
the base mesh's order (MakeHuman's helper geometry, the proxies' fitting shells and the
joint cubes, is never drawn and is left out, as Anny's own ``anny`` topology leaves it
out); the faces are those, each quad split in two. A vertex on a texture seam has several
texture coordinates: its lowest stays on it, and each other one gets a copy of the
vertex appended after the others (same place, same weights). ``source`` says which
base-mesh vertex each one is (the annotations' ``body`` does not carry it; the tests
compare with Anny through it). The skeleton is
the rig's bones in depth-first order, each node at its head (a translation from its
parent's head, no rotation), one skin over all of them.
"""

from __future__ import annotations

import functools

import numpy as np

from ..model import Material, MeshPart, Model, Skeleton, Skin
from ..rig import compose
from . import anny
from .data import HumanData, RigData, load_data, load_rig
from .population import draw_body, draw_tone, skin_color
from .spec import HumanSpec


@functools.lru_cache(maxsize=1)
def mesh_layout(data: HumanData) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(V', ) the base-mesh vertex each model vertex is (the drawn ones in MakeHuman's
    order, then the seam copies), (V', 2) their glTF texture coordinates (v down) and
    (T, 3) triangles over them."""
    corners = data.faces.reshape(-1)
    uvs = data.face_texcoords.reshape(-1)
    stride = len(data.texcoords) + 1
    pairs = np.unique(corners * stride + uvs)                 # sorted by vertex, then uv
    vertex, uv = pairs // stride, pairs % stride
    first = np.ones(len(pairs), dtype=bool)
    first[1:] = vertex[1:] != vertex[:-1]
    source = np.concatenate([vertex[first], vertex[~first]])
    texcoords = data.texcoords[np.concatenate([uv[first], uv[~first]])] * [1, -1] + [0, 1]
    row_of_pair = np.empty(len(pairs), dtype=np.int64)
    row_of_pair[first] = np.arange(int(first.sum()))
    row_of_pair[~first] = first.sum() + np.arange(int((~first).sum()))
    quads = row_of_pair[np.searchsorted(pairs, corners * stride + uvs)].reshape(-1, 4)
    return source, texcoords, anny.triangles(quads)


def body_values(spec: HumanSpec, data: HumanData) -> tuple[dict, float | None]:
    """The six phenotypes of ``spec`` (drawn with its seed for ``--body random``) and
    the drawn age in years (None when not drawn)."""
    if spec.body is None:
        return draw_body(data.population, spec.seed)
    return dict(spec.body), None


def build_human(spec: HumanSpec) -> Model:
    """The Model of a person (the data loaded once per process, the rest each time)."""
    data, rig = load_data(), load_rig(spec.rig)
    body, years = body_values(spec, data)
    rest = anny.rest_vertices(data, body)
    heads = anny.joint_heads(rig, rest)
    source, texcoords, triangles = mesh_layout(data)
    vertices = rest[source]
    measured = anny.measures(vertices, triangles)
    tone = draw_tone(spec.seed if spec.body is None else None)
    material = Material(name="skin", base_color=skin_color(tone), metallic=0.0,
                        roughness=0.6)
    part = MeshPart(vertices=vertices, faces=triangles, material=material,
                    smooth_normals=True, texcoords=(texcoords,), skin=0,
                    joints=rig.joints[source], weights=rig.weights[source], name="body",
                    source=f"MakeHuman base mesh, rig {rig.name}",
                    attributes=("POSITION", "TEXCOORD_0", "JOINTS_0", "WEIGHTS_0"))
    entry = body_entry(spec, body, years, measured, tone)
    return Model(skeleton=skeleton(rig, heads), skins=(skin(heads),), parts=(part,),
                 name="human", source="human", kind="gltf", info=info_lines(entry),
                 annotations={"body": entry})


def skeleton(rig: RigData, heads: np.ndarray) -> Skeleton:
    """The rig's bones as nodes at their heads, unrotated."""
    parents = np.asarray(rig.parents, dtype=np.int64)
    translations = heads - np.where(parents[:, None] >= 0, heads[np.maximum(parents, 0)], 0.0)
    rotations = np.tile([1.0, 0.0, 0.0, 0.0], (len(parents), 1))
    scales = np.ones((len(parents), 3))
    return Skeleton(names=rig.names, parents=parents, translations=translations,
                    rotations=rotations, scales=scales,
                    rest_local=compose(translations, rotations, scales))


def skin(heads: np.ndarray) -> Skin:
    """One skin over every bone: inverse bind matrices undo each head's translation."""
    inverse = np.tile(np.eye(4), (len(heads), 1, 1))
    inverse[:, :3, 3] = -heads
    return Skin(joints=np.arange(len(heads)), inverse_bind=inverse, name="human")


def body_entry(spec: HumanSpec, body: dict, years, measured: dict, tone: float) -> dict:
    """What the annotations' ``body`` entry and ``info`` say of the person."""
    entry = {name: float(value) for name, value in body.items()}
    entry.update({key: round(float(value), 6) for key, value in measured.items()})
    entry.update({"rig": spec.rig, "skin_tone": round(tone, 6)})
    if spec.body is None:
        entry.update({"drawn": True, "seed": int(spec.seed),
                      "age_years": round(float(years), 6)})
    return entry


def info_lines(entry: dict) -> dict:
    """``info``'s ``body`` section: the phenotypes as --body takes them, the measures."""
    # Every digit a float64 needs (repr's shortest round trip): the line gives this person
    # again exactly.
    values = ",".join(f"{k}={float(entry[k])!r}" for k in anny.PHENOTYPES)
    lines = [f"--body {values}",
             f"stature {entry['stature']:.4f} m, mass {entry['mass']:.2f} kg, bmi "
             f"{entry['bmi']:.2f} kg/m^2 (as Anny measures them)",
             f"rig {entry['rig']}, skin tone {entry['skin_tone']:.3f} (Monk scale, 0 to 9)"]
    if entry.get("drawn"):
        lines.append(f"drawn with seed {entry['seed']} (age {entry['age_years']:.1f} years)")
    return {"body": lines}
