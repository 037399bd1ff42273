"""The bundled fish: a little clownfish built in code as a Model, written as one .glb by
skinrender's glTF writer (:mod:`..exporting`), as ``skinrender export`` writes a glTF model.

Its surfaces are in :mod:`.fish_shape`, its texture in :mod:`.fish_texture`. Here: the
rig (a spine of six joints from the head to the tail fin, plus a joint per pectoral fin),
the weights (quadratic B-splines along the spine, so that the body bends smoothly; the
pectoral fins are rigid), the "mouth_open" morph target and the two clips: "swim"
(LINEAR keys) and "idle" (CUBICSPLINE keys with exact tangents), both looping.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..animation import KeyframeClip
from ..model import Material, MeshPart, Model, Skeleton, Skin, Texture
from ..rig import compose, rest_world
from ..skinning import vertex_normals
from . import fish_shape as shape
from .fish_texture import bake
from .surfaces import seamed_grid, signed_volume, sphere_grid
from .waves import channel, wave

DECIMALS = 6          # positions and texture coordinates are rounded: the same build everywhere
GENERATOR = "skinrender.build (fish)"     # not skinrender's version: the file stays the same
LINEAR_FILTER, TRILINEAR_FILTER, CLAMP_TO_EDGE = 9729, 9987, 33071
ROUGHNESS = 0.6

# name, parent, rest position (world). The spine runs from the head to the tail fin.
JOINT_POSITIONS = [
    ("root", None, (0.0, 0.02, 0.15)),
    ("head", "root", (0.0, 0.0, 0.45)),
    ("tail1", "root", (0.0, 0.02, -0.1)),
    ("tail2", "tail1", (0.0, 0.02, -0.35)),
    ("tail3", "tail2", (0.0, 0.02, -0.58)),
    ("tail_fin", "tail3", (0.0, 0.02, -0.76)),
    ("fin_l", "root", shape.PECTORAL_ROOT),
    ("fin_r", "root", (-shape.PECTORAL_ROOT[0],) + tuple(shape.PECTORAL_ROOT[1:])),
]
# The spine's bones from the nose back, and where each one's stretch of body ends.
SPINE = ["head", "root", "tail1", "tail2", "tail3", "tail_fin"]
SPINE_KNOTS = np.array([shape.NOSE_Z + 0.05, 0.45, -0.1, -0.35, -0.58, -0.76, -1.25])
MOUTH_HINGE = (-0.02, 0.66)      # (y, z): the jaw turns about the x axis through here
MOUTH_ANGLE = 0.6                # radians, the lower jaw at weight 1 (the upper lip: a third)


# The nodes: the joints in JOINT_POSITIONS' order, then the mesh's (the target of the
# morph weights channels), at the root without a transform as glTF wants a skinned mesh.
NODES = {**{name: i for i, (name, _, _) in enumerate(JOINT_POSITIONS)},
         "mesh": len(JOINT_POSITIONS)}


def skeleton() -> Skeleton:
    """The joints at their rest offsets from their parents (no rest rotation), then the
    mesh's node "fish"."""
    names = [name for name, _, _ in JOINT_POSITIONS]
    world = {name: np.asarray(p, dtype=np.float64) for name, _, p in JOINT_POSITIONS}
    offsets = [np.round(world[name] - (world[parent] if parent else 0.0), DECIMALS)
               for name, parent, _ in JOINT_POSITIONS]
    parents = [names.index(parent) if parent else -1 for _, parent, _ in JOINT_POSITIONS]
    count = len(names) + 1
    translations = np.concatenate([np.array(offsets), np.zeros((1, 3))])
    rotations = np.tile([1.0, 0.0, 0.0, 0.0], (count, 1))
    scales = np.ones((count, 3))
    return Skeleton(names=(*names, "fish"), parents=np.array(parents + [-1]),
                    translations=translations, rotations=rotations, scales=scales,
                    rest_local=compose(translations, rotations, scales))


def skin(nodes: Skeleton) -> Skin:
    """Every joint, with the inverse of its rest world transform."""
    joints = np.arange(len(JOINT_POSITIONS))
    return Skin(joints=joints, inverse_bind=np.linalg.inv(rest_world(nodes)[joints]),
                name="fish")


def spine_weights(z: np.ndarray) -> np.ndarray:
    """(V,) heights along the body -> (V, 6) weights of SPINE's bones, quadratic B-splines
    of the position along the spine (at most 3 influences, summing to 1)."""
    c = np.interp(-z, -SPINE_KNOTS, np.arange(len(SPINE_KNOTS), dtype=np.float64))
    bones = len(SPINE)
    s = np.clip(c, 0.0, bones) - 0.5
    weights = np.stack([_quadratic_bspline(s - j) for j in range(-1, bones + 1)], axis=1)
    weights[:, 1] += weights[:, 0]             # the kernels beyond the ends fold back
    weights[:, bones] += weights[:, bones + 1]
    weights = weights[:, 1:bones + 1]
    return weights / weights.sum(axis=1, keepdims=True)


def _quadratic_bspline(x: np.ndarray) -> np.ndarray:
    x = np.abs(x)
    return np.where(x < 0.5, 0.75 - x * x, np.where(x < 1.5, 0.5 * (1.5 - x) ** 2, 0.0))


def dense_weights(points: np.ndarray, rigid: str | None) -> np.ndarray:
    """(V, 3) -> (V, J) weights over every joint: the spine's, or all on joint ``rigid``."""
    names = [name for name, _, _ in JOINT_POSITIONS]
    dense = np.zeros((len(points), len(names)))
    if rigid is not None:
        dense[:, names.index(rigid)] = 1.0
    else:
        dense[:, [names.index(b) for b in SPINE]] = spine_weights(points[:, 2])
    return dense


def mouth_offsets(points: np.ndarray, sigma: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """(V, 3) body points at (V,) σ, φ -> (V, 3) offsets that open the mouth: below the
    lips' line (φ past π/2 on the left, before 3π/2 on the right) the jaw turns down, above
    it the upper lip turns up (less and less towards the back), at the front of the head."""
    folded = np.where(phi <= np.pi, phi, 2.0 * np.pi - phi)
    step = 2.0 * np.pi / shape.BODY_SEGMENTS
    lower = shape.smoothstep(np.pi / 2 - step, np.pi / 2 + step, folded)
    lower = np.where(sigma >= 1.0, 0.5, lower)            # the nose's tip: halfway
    front = shape.smoothstep(MOUTH_HINGE[1] - 0.14, MOUTH_HINGE[1] + 0.08, points[:, 2])
    lip = np.exp(-((folded - np.pi / 2) / 0.6) ** 2)
    angle = MOUTH_ANGLE * (lower - (1.0 - lower) * lip / 3.0)
    y, z = points[:, 1] - MOUTH_HINGE[0], points[:, 2] - MOUTH_HINGE[1]
    turned_y = y * np.cos(angle) - z * np.sin(angle)
    turned_z = y * np.sin(angle) + z * np.cos(angle)
    offsets = np.zeros_like(points)
    offsets[:, 1] = front * (turned_y - y)
    offsets[:, 2] = front * (turned_z - z)
    return offsets


def _turns_outward(vertices: np.ndarray, faces: np.ndarray) -> bool:
    return signed_volume(vertices, faces) > 0


def body_part() -> dict:
    """The body: vertices (V, ·) of the seamed grid, faces, and its morph target.

    Positions, normals and the mouth's offsets are computed on the welded grid, so the
    copies along the seam and at the poles get the same ones (the seam cannot show)."""
    sigmas, phis = shape.body_rings()
    rings, segments = len(sigmas), len(phis)
    welded_sigma = np.concatenate([[0.0], np.repeat(sigmas, segments), [1.0]])
    welded_phi = np.concatenate([[0.0], np.tile(phis, rings), [0.0]])
    welded = shape.body_point(welded_sigma, welded_phi)
    welded_faces = sphere_grid(rings, segments)
    grid = seamed_grid(rings, segments)
    faces = grid.faces
    if not _turns_outward(welded, welded_faces):
        welded_faces, faces = welded_faces[:, ::-1], faces[:, ::-1]
    normals = vertex_normals(welded, welded_faces)
    opened = welded + mouth_offsets(welded, welded_sigma, welded_phi)
    opened_normals = vertex_normals(opened, welded_faces)
    sigma = (grid.ring + 1.0) / (rings + 1.0)
    phi = 2.0 * np.pi * grid.around / segments
    texcoords = np.stack([1.0 - sigma, shape.BODY_V * phi / (2.0 * np.pi)], axis=1)
    copy = grid.welded
    return dict(positions=welded[copy], normals=normals[copy], texcoords=texcoords,
                faces=np.ascontiguousarray(faces), morph_positions=(opened - welded)[copy],
                morph_normals=(opened_normals - normals)[copy], rigid=None)


def fin_part(fin: shape.Fin) -> dict:
    """A fin as :func:`body_part` gives the body (no seams: its texture is projected)."""
    points, poles, plane = fin.surface()
    rings, segments = points.shape[:2]
    welded = np.concatenate([poles[:1], points.reshape(-1, 3), poles[1:]])
    faces = sphere_grid(rings, segments)
    if not _turns_outward(welded, faces):
        faces = np.ascontiguousarray(faces[:, ::-1])
    uv_plane = np.concatenate([np.zeros((1, 2)), plane.reshape(-1, 2), np.zeros((1, 2))])
    rigid = {"pectoral_l": "fin_l", "pectoral_r": "fin_r"}.get(fin.name)
    zeros = np.zeros_like(welded)
    return dict(positions=welded, normals=vertex_normals(welded, faces),
                texcoords=fin.texcoords(uv_plane), faces=faces, morph_positions=zeros,
                morph_normals=zeros, rigid=rigid)


def material() -> Material:
    """The atlas (clamped: its regions must not wrap into each other), not metallic."""
    rgb = bake()
    rgba = np.concatenate([rgb, np.full(rgb.shape[:2] + (1,), 255, np.uint8)], axis=2)
    texture = Texture(source=rgba, mag_filter=LINEAR_FILTER, min_filter=TRILINEAR_FILTER,
                      wrap_s=CLAMP_TO_EDGE, wrap_t=CLAMP_TO_EDGE, name="fish_base_colour")
    return Material(name="fish", texture=texture, metallic=0.0, roughness=ROUGHNESS)


def fish_mesh() -> MeshPart:
    """Every part in one primitive (one material, one atlas), the body first, skinned by
    skin 0, on the mesh's node."""
    parts = [body_part()] + [fin_part(fin) for fin in shape.fins()]
    joints_, weights_ = [], []
    for part in parts:
        j, w = strongest_four(dense_weights(part["positions"], part["rigid"]))
        joints_.append(j)
        weights_.append(w)
    base = np.cumsum([0] + [len(p["positions"]) for p in parts[:-1]])
    cat = lambda key: np.concatenate([p[key] for p in parts])   # noqa: E731
    return MeshPart(
        vertices=np.round(cat("positions"), DECIMALS),
        faces=np.concatenate([p["faces"] + b for p, b in zip(parts, base)]),
        material=material(), normals=_unit_rows(cat("normals")),
        texcoords=(np.round(cat("texcoords"), DECIMALS),), skin=0,
        joints=np.concatenate(joints_), weights=np.concatenate(weights_), node=NODES["mesh"],
        morph_positions=np.round(cat("morph_positions"), DECIMALS)[None],
        morph_normals=np.round(cat("morph_normals"), DECIMALS)[None],
        morph_weights=np.zeros(1), morph_names=("mouth_open",), name="fish")


def _unit_rows(v: np.ndarray) -> np.ndarray:
    """Rows of unit length, components under 1e-9 made exactly 0: they are rounding
    noise, whose sign numpy's vectorized kernels change from release to release (a
    1e-19 came out either way), and the asset must rebuild byte for byte."""
    unit = v / np.linalg.norm(v, axis=1, keepdims=True)
    unit[np.abs(unit) < 1e-9] = 0.0
    return unit / np.linalg.norm(unit, axis=1, keepdims=True)


def strongest_four(dense: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(V, J) weights -> (V, 4) joints, strongest first, and their weights summing to 1
    (unused slots: joint 0, weight 0). The writer stores them as float32 that sum to 1."""
    order = np.argsort(-dense, axis=1, kind="stable")[:, :4]
    weights = np.take_along_axis(dense, order, axis=1)
    weights = weights / weights.sum(axis=1, keepdims=True)
    return np.where(weights > 0, order, 0), weights


# --- the clips ------------------------------------------------------------------------

SWIM_PERIOD, SWIM_KEYS = 1.2, 24
IDLE_PERIOD, IDLE_KEYS = 3.0, 24
Y, X, Z = (0.0, 1.0, 0.0), (1.0, 0.0, 0.0), (0.0, 0.0, 1.0)
# The left pectoral fin swings out (negative angles) about FIN_HINGE; the right one mirrors
# it: a mirrored rotation turns the other way about the mirrored axis.
FIN_HINGE, MIRRORED_HINGE = (0.1, 1.0, 0.25), (-0.1, 1.0, 0.25)


def _translation(name: str, *waves_):
    rest = dict((n, p) for n, _, p in JOINT_POSITIONS)
    parent = dict((n, q) for n, q, _ in JOINT_POSITIONS)[name]
    offset = np.asarray(rest[name]) - (np.asarray(rest[parent]) if parent else 0.0)
    return [wave(*w.terms, offset=w.offset + o) for w, o in zip(waves_, offset)]


def swim() -> KeyframeClip:
    """A tail beat travelling down the spine, the pectoral fins paddling twice per beat,
    a bob, and the mouth gulping once per beat."""
    lin = lambda target, path, spec: channel(NODES[target], path, "LINEAR",  # noqa: E731
                                             SWIM_PERIOD, SWIM_KEYS, spec)
    lag = 0.9
    spine = [lin("head", "rotation", [(Y, wave((0.07, 1, np.pi)))])]
    for k, (name, amplitude) in enumerate([("root", 0.08), ("tail1", 0.16), ("tail2", 0.22),
                                           ("tail3", 0.26), ("tail_fin", 0.3)]):
        spine.append(lin(name, "rotation", [(Y, wave((amplitude, 1, -k * lag)))]))
    fins = [lin("fin_l", "rotation", [(FIN_HINGE, wave((-0.3, 2, 0.0), offset=-0.3))]),
            lin("fin_r", "rotation", [(MIRRORED_HINGE, wave((0.3, 2, 0.0), offset=0.3))])]
    bob = lin("root", "translation", _translation("root", wave((0.02, 1, 0.5)),
                                                  wave((0.03, 2, 0.0)), wave()))
    mouth = lin("mesh", "weights", [wave((-0.4, 1, np.pi / 2), offset=0.4)])
    return KeyframeClip("swim", tuple(spine + fins + [bob, mouth]))


def idle() -> KeyframeClip:
    """Hovering: the fish looks around and tilts, its tail sways, its fins paddle fast,
    it rises and sinks, and opens its mouth wide once, in the middle."""
    cub = lambda target, path, spec: channel(NODES[target], path, "CUBICSPLINE",  # noqa: E731
                                             IDLE_PERIOD, IDLE_KEYS, spec)
    look = cub("root", "rotation", [(Y, wave((0.3, 1, 0.0))), (X, wave((0.06, 2, 0.0))),
                                    (Z, wave((0.05, 1, 1.0)))])
    head = cub("head", "rotation", [(Y, wave((0.06, 1, 0.0)))])
    tail = [cub(name, "rotation", [(Y, wave((a, 2, -k * 0.8)))])
            for k, (name, a) in enumerate([("tail1", 0.05), ("tail2", 0.08), ("tail3", 0.1),
                                           ("tail_fin", 0.14)])]
    fins = [cub("fin_l", "rotation", [(FIN_HINGE, wave((-0.3, 4, 0.0), offset=-0.35))]),
            cub("fin_r", "rotation", [(MIRRORED_HINGE, wave((0.3, 4, 0.6), offset=0.35))])]
    rise = cub("root", "translation", _translation("root", wave(), wave((0.05, 1, 0.0)),
                                                   wave()))
    # (1 - cos)^2 / 4, written as sines: open at T/2, shut (with a flat start) at 0.
    mouth = cub("mesh", "weights", [wave((-0.5, 1, np.pi / 2), (0.125, 2, np.pi / 2),
                                         offset=0.375)])
    return KeyframeClip("idle", tuple([look, head] + tail + fins + [rise, mouth]))


def fish_model() -> Model:
    """The fish as skinrender models a glTF file: what assets/fish.glb loads as."""
    nodes = skeleton()
    return Model(skeleton=nodes, skins=(skin(nodes),), parts=(fish_mesh(),),
                 clips=(swim(), idle()), name="fish", source=__name__, kind="gltf")


def build_fish(path) -> None:
    """Write the fish to ``path`` (a .glb)."""
    from ..exporting import build_gltf

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(build_gltf(fish_model(), generator=GENERATOR).to_glb())
