"""Synthetic SMPL, SMPL-H and SMPL-X body models, with the real files' keys, shapes and
dtypes and made-up numbers, and AMASS-layout motions: for tests, since the real model
files are licence-gated and never committed. numpy only (no torch), deterministic from
a seed, so that tests rebuild the models that scripts/smpl_fixtures.py posed with smplx.

    python scripts/synthetic_smpl.py OUT_DIR    # writes OUT_DIR/smplh/SMPLH_MALE.npz ...,
                                                # OUT_DIR/smpl/SMPL_NEUTRAL.pkl (chumpy-style),
                                                # OUT_DIR/walk_smplh.npz, OUT_DIR/walk_smplx.npz
"""

from __future__ import annotations

import io
import pickle
import sys
from pathlib import Path

import numpy as np

BODY_PARENTS = [-1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19]


def hand_parents(wrist: int, first: int) -> list[int]:
    """Five three-joint fingers from ``wrist``, numbered from ``first``."""
    return [wrist if n == 0 else first + 3 * f + n - 1 for f in range(5) for n in range(3)]


PARENTS = {
    "smpl": BODY_PARENTS + [20, 21],
    "smplh": BODY_PARENTS + hand_parents(20, 22) + hand_parents(21, 37),
    "smplx": BODY_PARENTS + [15, 15, 15] + hand_parents(20, 25) + hand_parents(21, 40),
}
VERTICES = {"smpl": 6890, "smplh": 6890, "smplx": 10475}
FACES = {"smpl": 13776, "smplh": 13776, "smplx": 20908}
SHAPES = {"smpl": 10, "smplh": 16, "smplx": 400}      # SMPL-X: 300 shape + 100 expression
SEEDS = {"smpl": 1, "smplh": 2, "smplx": 3}
ROOT_PARENT = 4294967295          # the files' -1, as an unsigned 32-bit number


def synthetic_body(family: str, seed: int | None = None) -> dict[str, np.ndarray]:
    """A body model's arrays under the real files' keys (v_template, shapedirs, posedirs,
    J_regressor, weights, kintree_table, f; hands_components/mean for SMPL-H and SMPL-X;
    SMPL-X's landmarks), of the real shapes and dtypes, from ``seed``."""
    rng = np.random.default_rng(SEEDS[family] if seed is None else seed)
    parents = PARENTS[family]
    joints, count = len(parents), VERTICES[family]
    rest = np.zeros((joints, 3))
    for j in range(1, joints):
        rest[j] = rest[parents[j]] + rng.normal(0.0, 0.12, 3)
    home = np.arange(count) % joints
    v_template = rest[home] + rng.normal(0.0, 0.04, (count, 3))
    # Four influences a vertex: its joint, that joint's parent and two others.
    chosen = np.stack([home, np.maximum(np.array(parents)[home], 0),
                       rng.integers(0, joints, count), rng.integers(0, joints, count)], axis=1)
    weights = np.zeros((count, joints))
    np.add.at(weights, (np.arange(count)[:, None], chosen), rng.random((count, 4)) + 0.05)
    weights /= weights.sum(axis=1, keepdims=True)
    regressor = np.zeros((joints, count))
    for j in range(joints):       # eight of the joint's own vertices, weights summing to 1
        picked = rng.choice(np.flatnonzero(home == j), 8, replace=False)
        regressor[j, picked] = rng.random(8) + 0.1
    regressor /= regressor.sum(axis=1, keepdims=True)
    first = rng.integers(0, count, FACES[family])            # three distinct corners
    second = (first + rng.integers(1, count // 2, FACES[family])) % count
    third = (second + rng.integers(1, count // 2, FACES[family])) % count
    faces = np.stack([first, second, third], axis=1)
    arrays = {
        "v_template": v_template,
        "shapedirs": (rng.random((count, 3, SHAPES[family])) - 0.5) * 0.03,
        "posedirs": (rng.random((count, 3, 9 * (joints - 1))) - 0.5) * 0.03,
        "J_regressor": regressor,
        "weights": weights,
        "kintree_table": np.array([[ROOT_PARENT] + parents[1:], list(range(joints))],
                                  dtype=np.int64),
        "f": faces.astype(np.uint32 if family == "smplx" else np.int32),
    }
    if family != "smpl":
        for side in "lr":
            arrays[f"hands_components{side}"] = rng.normal(0.0, 0.3, (45, 45))
            arrays[f"hands_mean{side}"] = rng.normal(0.0, 0.2, 45)
    if family == "smplx":
        arrays["lmk_faces_idx"] = rng.integers(0, FACES[family], 51).astype(np.int64)
        arrays["lmk_bary_coords"] = rng.dirichlet(np.ones(3), 51)
        arrays["dynamic_lmk_faces_idx"] = rng.integers(0, FACES[family], (79, 17))
        arrays["dynamic_lmk_bary_coords"] = rng.dirichlet(np.ones(3), (79, 17))
    return arrays


def synthetic_amass(layout: str, frames: int = 4, seed: int = 7, betas: int = 16) -> dict:
    """An AMASS file's arrays in ``layout`` ("smplh": poses (T, 156), mocap_framerate,
    dmpls; "smplx": root_orient, pose_body, pose_hand, pose_jaw, pose_eye, poses (T, 165),
    mocap_frame_rate, surface_model_type), from ``seed``."""
    rng = np.random.default_rng(seed)
    width = 156 if layout == "smplh" else 165
    poses = rng.normal(0.0, 0.35, (frames, width))
    poses[:, :3] = [np.pi / 2, 0.0, 0.0] + rng.normal(0.0, 0.1, (frames, 3))   # z up
    trans = np.cumsum(rng.normal(0.0, 0.02, (frames, 3)), axis=0) + [0.0, 0.0, 0.9]
    common = {"trans": trans, "betas": rng.normal(0.0, 1.0, betas),
              "gender": np.array("female" if layout == "smplh" else "male")}
    if layout == "smplh":
        return {"poses": poses, **common, "mocap_framerate": np.array(120.0),
                "dmpls": rng.normal(0.0, 1.0, (frames, 8))}
    return {**common, "poses": poses, "root_orient": poses[:, :3], "pose_body": poses[:, 3:66],
            "pose_jaw": poses[:, 66:69], "pose_eye": poses[:, 69:75],
            "pose_hand": poses[:, 75:165], "mocap_frame_rate": np.array(60.0),
            "surface_model_type": np.array("smplx")}


def write_npz(path: Path, arrays: dict) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez(path, **arrays)
    return path


# -- A pickle as SMPL's original .pkl files are: written by Python 2, chumpy arrays, a
# scipy.sparse CSC joint regressor. Neither chumpy nor scipy is needed to write one: the
# classes are named by module and name only.

class Py2Str(bytes):
    """Bytes that a Python 2 pickle holds as a str (BINSTRING)."""


class _Named:
    """An object pickled as an instance of ``module.name`` with ``state``."""

    def __init__(self, module: str, name: str, state: dict):
        self.module, self.name, self.state = module, name, state


class _Global:
    """A class or function named by module and name (pickled as GLOBAL)."""

    def __init__(self, module: str, name: str):
        self.module, self.name = module, name

    def __call__(self, *args):      # save_reduce wants a callable
        raise TypeError("a name only")


class Python2Pickler(pickle._Pickler):
    """Protocol 2, as Python 2 wrote it: str as BINSTRING, numpy arrays through
    numpy.core.multiarray._reconstruct with their bytes as a str, classes by name."""

    dispatch = dict(pickle._Pickler.dispatch)

    def save_py2str(self, obj):
        data = bytes(obj)
        self.write(pickle.SHORT_BINSTRING + bytes([len(data)]) + data if len(data) < 256
                   else pickle.BINSTRING + len(data).to_bytes(4, "little") + data)

    dispatch[Py2Str] = save_py2str

    def save_str(self, obj):   # Python 2's str: the keys and every name
        self.save_py2str(Py2Str(obj.encode("latin1")))

    dispatch[str] = save_str

    def save_global_name(self, obj):
        self.write(pickle.GLOBAL + obj.module.encode() + b"\n" + obj.name.encode() + b"\n")

    dispatch[_Global] = save_global_name

    def reducer_override(self, obj):
        if isinstance(obj, np.dtype):
            order = obj.str[0] if obj.itemsize > 1 else "|"
            return (_Global("numpy", "dtype"), (obj.str[1:], False, True),
                    (3, order, None, None, None, -1, -1, 0))
        if isinstance(obj, np.ndarray):
            array = np.ascontiguousarray(obj)
            return (_Global("numpy.core.multiarray", "_reconstruct"),
                    (_Global("numpy", "ndarray"), (0,), Py2Str(b"b")),
                    (1, array.shape, array.dtype, False, Py2Str(array.tobytes())))
        if isinstance(obj, _Named):
            return (_Global("copy_reg", "_reconstructor"),
                    (_Global(obj.module, obj.name), _Global("__builtin__", "object"), None),
                    obj.state)
        return NotImplemented


def chumpy_pickle(arrays: dict[str, np.ndarray]) -> bytes:
    """A body model's arrays as the original SMPL .pkl holds them: v_template, shapedirs,
    posedirs and weights as chumpy arrays, J_regressor as a scipy.sparse CSC matrix, the
    others as numpy arrays; pickled as Python 2 did (protocol 2)."""
    def chumpy(array):
        return _Named("chumpy.ch", "Ch", {"x": array, "_depends_on_deps": {}})

    regressor = arrays["J_regressor"]
    rows, cols = np.nonzero(regressor.T)        # column by column: CSC
    counts = np.bincount(rows, minlength=regressor.shape[1])
    sparse = _Named("scipy.sparse.csc", "csc_matrix", {
        "_shape": regressor.shape, "maxprint": 50, "format": "csc",
        "data": regressor.T[rows, cols], "indices": cols.astype(np.int32),
        "indptr": np.concatenate([[0], np.cumsum(counts)]).astype(np.int32)})
    content = {"J_regressor": sparse, "kintree_table": arrays["kintree_table"],
               "f": arrays["f"], "bs_type": "lrotmin", "bs_style": "lbs"}
    for key in ("v_template", "shapedirs", "posedirs", "weights"):
        content[key] = chumpy(arrays[key])
    out = io.BytesIO()
    Python2Pickler(out, protocol=2).dump(content)
    return out.getvalue()


def write_all(folder: Path) -> list[Path]:
    """Every synthetic file, as the smplx package lays the models out."""
    written = [write_npz(folder / "smplh" / f"SMPLH_{g}.npz", synthetic_body("smplh", s))
               for g, s in (("FEMALE", 2), ("MALE", 12))]
    written += [write_npz(folder / "smplx" / f"SMPLX_{g}.npz", synthetic_body("smplx", s))
                for g, s in (("NEUTRAL", 3), ("MALE", 13))]
    pkl = folder / "smpl" / "SMPL_NEUTRAL.pkl"
    pkl.parent.mkdir(parents=True, exist_ok=True)
    pkl.write_bytes(chumpy_pickle(synthetic_body("smpl")))
    written.append(pkl)
    written += [write_npz(folder / f"walk_{layout}.npz", synthetic_amass(layout))
                for layout in ("smplh", "smplx")]
    return written


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    for path in write_all(Path(sys.argv[1])):
        print(path)
