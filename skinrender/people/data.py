"""The human body's data, loaded once per process (a batch of many people reads it once):
the base mesh and the macro targets (:class:`HumanData`), and each rig (:class:`RigData`)
when first asked for."""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from ..errors import SkinrenderError
from .paths import ANNY_SHA256, DATA_FORMAT, RIG_FILES, data_file, wheel_file


@dataclass(frozen=True, eq=False)
class HumanData:
    """template: (V, 3) the base mesh in metres (MakeHuman's frame: y up, facing +z);
    texcoords (T, 2); faces, face_texcoords: (F, 4) quads (a triangle repeats its last
    corner) of the body, the eyes and the tongue; targets: (K, V, 3) the macro targets'
    offsets in metres (memory-mapped: a body reads only the rows it weighs);
    target_labels: (K,) ``family:anchor-anchor-...``;
    cubes: {joint cube group: (n,) its vertices}; population: Anny's tables by name."""

    template: np.ndarray
    texcoords: np.ndarray
    faces: np.ndarray
    face_texcoords: np.ndarray
    target_labels: tuple[str, ...]
    targets: np.ndarray
    cubes: dict
    population: dict
    source: str

    @property
    def vertex_count(self) -> int:
        return len(self.template)


@dataclass(frozen=True, eq=False)
class RigData:
    """A MakeHuman rig: names, (B,) parents (depth first from the root), ``heads``: for
    each bone the vertices whose mean is its head (B lists); and its weights as (V, K)
    bone indices and weights, the K <= 8 largest of each vertex, normalized."""

    name: str
    names: tuple[str, ...]
    parents: np.ndarray
    heads: tuple[np.ndarray, ...]
    joints: np.ndarray
    weights: np.ndarray


MAX_INFLUENCES = 8


def read_text(path) -> str:
    """A string saved as a one-element .npy array."""
    return str(np.load(path, allow_pickle=False).reshape(-1)[0])


class _Folder:
    """The data folder's arrays by name, memory-mapped (only what a body uses is read)."""

    def __init__(self, path):
        self.path = path

    def __getitem__(self, key: str) -> np.ndarray:
        try:
            return np.load(self.path / f"{key}.npy", mmap_mode="r", allow_pickle=False)
        except FileNotFoundError:
            raise ValueError(f"{key}.npy is missing") from None
        except (OSError, ValueError, EOFError) as e:     # cut short, not an array, ...
            problem = "not an array of numbers or text" if "pickle" in str(e) else e
            raise ValueError(f"{key}.npy: {problem}") from None

    def text(self, key: str) -> str:
        return str(self[key].reshape(-1)[0])

    def names(self) -> list[str]:
        return sorted(p.stem for p in self.path.glob("*.npy"))


@functools.lru_cache(maxsize=1)
def load_data() -> HumanData:
    """The data made by ``python -m skinrender.people.fetch`` (``make setup``); a one-line
    SkinrenderError when it is missing or from another version."""
    path = data_file()
    if not path.is_dir():
        raise SkinrenderError(f"{path}: the human body's data is not set up (run `make setup`"
                              f" or `python -m skinrender.people.fetch`; it fetches "
                              f"{wheel_file().name} from PyPI)")
    z = _Folder(path)
    try:
        if z.text("format") != DATA_FORMAT or z.text("wheel_sha256") != ANNY_SHA256:
            raise ValueError("made from another version")
        names = [str(n) for n in z["cube_names"]]
        offsets, members = np.asarray(z["cube_offsets"]), np.asarray(z["cube_vertices"])
        check_offsets("cube_offsets", offsets, len(names), len(members))
        cubes = {n: members[offsets[i]:offsets[i + 1]] for i, n in enumerate(names)}
        population = {k[len("population_"):]: np.asarray(z[k]) for k in z.names()
                      if k.startswith("population_")}
        data = HumanData(template=np.asarray(z["template"]),
                         texcoords=np.asarray(z["texcoords"]),
                         faces=np.asarray(z["faces"]),
                         face_texcoords=np.asarray(z["face_texcoords"]),
                         target_labels=tuple(str(s) for s in z["target_labels"]),
                         targets=np.asarray(z["targets"]),   # a plain view of the map
                         cubes=cubes, population=population, source=str(path))
        check_human(data, offsets, members)
    except (OSError, KeyError, ValueError, IndexError, TypeError) as e:
        raise SkinrenderError(f"{path}: unreadable human body data ({e}); run "
                              "`make setup` or `python -m skinrender.people.fetch` to remake "
                              "it") from None
    _RIG_ARRAYS[0] = z
    return data


_RIG_ARRAYS: list = [None]      # the data folder, whose rigs load on demand


@functools.lru_cache(maxsize=None)
def load_rig(name: str) -> RigData:
    """One of :data:`.paths.RIG_FILES`' rigs, with its weights (up to 8 a vertex)."""
    data = load_data()
    z, p = _RIG_ARRAYS[0], f"rig_{name}_"
    if name not in RIG_FILES:
        raise SkinrenderError(f"no rig {name!r} (rigs: {', '.join(RIG_FILES)})")
    try:
        names = tuple(str(n) for n in z[p + "names"])
        kind, cube = z[p + "head_kind"], z[p + "head_cube"]
        offsets, listed = np.asarray(z[p + "head_offsets"]), np.asarray(z[p + "head_vertices"])
        parents = np.array(z[p + "parents"])
        triples = z[p + "weight_vertex"], z[p + "weight_bone"], z[p + "weight"]
        check_rig(data, names, parents, kind, cube, offsets, listed, triples)
        heads = tuple(data.cubes[str(cube[b])] if kind[b] == 2
                      else listed[offsets[b]:offsets[b + 1]] for b in range(len(names)))
        joints, weights = top_influences(*triples, data.vertex_count, len(names))
    except (OSError, KeyError, ValueError, IndexError, TypeError) as e:
        raise SkinrenderError(f"{data.source}: unreadable rig {name} ({e}); run "
                              "`make setup` or `python -m skinrender.people.fetch` to remake "
                              "it") from None
    return RigData(name=name, names=names, parents=parents, heads=heads,
                   joints=joints, weights=weights)


def dense_weights(vertex: np.ndarray, bone: np.ndarray, weight: np.ndarray, vertices: int,
                  bones: int) -> np.ndarray:
    """(V, B) the sum of each (vertex, bone) pair's weights."""
    dense = np.zeros((vertices, bones))
    np.add.at(dense, (vertex, bone), weight)
    return dense


def top_influences(vertex, bone, weight, vertices: int, bones: int, keep: int = MAX_INFLUENCES):
    """Sparse (vertex, bone, weight) triples -> (V, K) joints and weights: each vertex's
    ``keep`` largest (ties to the lower bone), normalized; a vertex with none goes
    wholly to bone 0, the root."""
    dense = dense_weights(vertex, bone, weight, vertices, bones)
    k = min(keep, bones, max(1, int((dense > 0).sum(axis=1).max())))
    order = np.argsort(-dense, axis=1, kind="stable")[:, :k]
    chosen = np.take_along_axis(dense, order, axis=1)
    total = chosen.sum(axis=1, keepdims=True)
    empty = total[:, 0] <= 0
    chosen[empty, 0], total[empty] = 1.0, 1.0
    order[empty, 0] = 0
    return order.astype(np.int64), chosen / total


def _indices(what: str, a: np.ndarray, below: int, low: int = 0) -> None:
    """A ValueError unless ``a`` holds integers from ``low`` to ``below - 1``."""
    a = np.asarray(a)
    if a.dtype.kind not in "iu" or a.size and (a.min() < low or a.max() >= below):
        raise ValueError(f"{what}: not indices from {low} to {below - 1}")


def _shape(what: str, a: np.ndarray, *shape) -> None:
    """A ValueError unless ``a`` has ``shape`` (None: any length on that axis)."""
    a = np.asarray(a)
    if a.ndim != len(shape) or any(n is not None and m != n for m, n in zip(a.shape, shape)):
        raise ValueError(f"{what}: shape {a.shape}, not {shape}")


def check_offsets(what: str, offsets: np.ndarray, lists: int, members: int) -> None:
    """A ValueError unless ``offsets`` (lists + 1,) cut ``members`` items into ``lists``."""
    _shape(what, offsets, lists + 1)
    _indices(what, offsets, members + 1)
    if np.any(np.diff(offsets) < 0):
        raise ValueError(f"{what}: not in order")


def check_human(data: HumanData, offsets: np.ndarray, members: np.ndarray) -> None:
    """A ValueError naming the first array of the data folder whose shape or indices do
    not fit the rest (a folder edited or half-written by hand, not by fetch)."""
    v = data.vertex_count
    _shape("template", data.template, v, 3)
    if data.template.dtype.kind != "f" or not np.isfinite(data.template).all():
        raise ValueError("template: not finite coordinates")
    _shape("texcoords", data.texcoords, None, 2)
    _shape("faces", data.faces, None, 4)
    _indices("faces", data.faces, v)
    _shape("face_texcoords", data.face_texcoords, len(data.faces), 4)
    _indices("face_texcoords", data.face_texcoords, len(data.texcoords))
    _shape("targets", data.targets, len(data.target_labels), v, 3)
    _indices("cube_vertices", members, v)


def check_rig(data: HumanData, names, parents, kind, cube, offsets, listed, triples) -> None:
    """A ValueError naming the first of a rig's arrays that does not fit the others."""
    b = len(names)
    _shape("parents", parents, b)
    _indices("parents", parents, b, low=-1)
    _shape("head_kind", kind, b)
    _shape("head_cube", cube, b)
    check_offsets("head_offsets", offsets, b, len(listed))
    _indices("head_vertices", listed, data.vertex_count)
    missing = {str(c) for k, c in zip(np.asarray(kind), np.asarray(cube)) if k == 2} \
        - set(data.cubes)
    if missing:
        raise ValueError(f"head_cube: no joint cube {sorted(missing)[0]!r}")
    for what, a in zip(("weight_vertex", "weight_bone", "weight"), triples):
        _shape(what, a, len(triples[0]))
    _indices("weight_vertex", triples[0], data.vertex_count)
    _indices("weight_bone", triples[1], b)
    if not np.isfinite(triples[2]).all():
        raise ValueError("weight: not finite")
