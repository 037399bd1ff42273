"""A skinned model: mesh, skeleton, weights and poses, loaded from a model folder."""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import FormatError, SkinrenderError
from .formats import read_bf, read_dmat, read_names, read_obj
from .quaternions import normalize_quaternions

WEIGHT_SUM_TOLERANCE = 1e-3
NEGATIVE_WEIGHT_TOLERANCE = 1e-9


@dataclass(frozen=True)
class Model:
    """Everything skinning needs, validated against each other.

    Attributes:
        vertices: (V, 3) rest-pose positions, in mesh.obj order.
        faces: (F, 3) zero-based triangles.
        parents: (J,) parent joint of each joint, -1 for roots, parents[j] < j.
        offsets: (J, 3) joint offsets from the parent (absolute for roots).
        weights: (V, J) non-negative, each row summing to 1.
        poses: (P, J, 4) unit quaternions (w, x, y, z); poses[0] is the rest pose.
        joint_names: J names (``joint0``, ... when the folder has no joints.txt).
        name: the model's name (its folder's name).
    """

    vertices: np.ndarray
    faces: np.ndarray
    parents: np.ndarray
    offsets: np.ndarray
    weights: np.ndarray
    poses: np.ndarray
    joint_names: tuple[str, ...]
    name: str = "model"

    @property
    def joint_count(self) -> int:
        return len(self.parents)

    @property
    def pose_count(self) -> int:
        return len(self.poses)

    @property
    def rest_rotations(self) -> np.ndarray:
        """(J, 4) the rest pose's local rotations."""
        return self.poses[0]


def bundled_models_dir() -> Path:
    """The folder of bundled models: inside the installed package, else the checkout's."""
    here = Path(__file__).resolve().parent
    for candidate in (here / "assets", here.parent / "assets"):
        if candidate.is_dir():
            return candidate
    raise SkinrenderError("the bundled models are missing (no skinrender/assets folder)")


def bundled_model_names() -> list[str]:
    try:
        root = bundled_models_dir()
    except SkinrenderError:
        return []
    return sorted(p.name for p in root.iterdir() if (p / "mesh.obj").is_file())


def resolve_model(name_or_path: str | os.PathLike) -> Path:
    """A model folder from a bundled model's name or a folder path.

    A bare bundled name (``ogre``) means the bundled model even when the current folder
    holds a folder of that name; write ``./ogre`` for that one.
    """
    text = os.fspath(name_or_path)
    path = Path(text)
    if os.sep not in text and "/" not in text and text in bundled_model_names():
        return bundled_models_dir() / text
    if path.is_dir():
        return path
    if path.exists():
        raise SkinrenderError(f"{text}: not a model folder (expected a directory)")
    names = ", ".join(bundled_model_names()) or "none"
    raise SkinrenderError(f"{text}: no such model folder or bundled model (bundled: {names})")


def load_model(name_or_path: str | os.PathLike) -> Model:
    """Load and cross-check a model folder (or a bundled model by name)."""
    folder = resolve_model(name_or_path)
    vertices, faces = read_obj(folder / "mesh.obj")
    parents, offsets = read_bf(folder / "skeleton.bf")
    weights = check_weights(folder / "weights.dmat", read_dmat(folder / "weights.dmat"),
                            vertex_count=len(vertices), joint_count=len(parents))
    poses = check_poses(folder / "pose.dmat", read_dmat(folder / "pose.dmat"), len(parents))
    names_path = folder / "joints.txt"
    if names_path.exists():
        names = read_names(names_path)
        if len(names) != len(parents):
            raise FormatError(names_path, f"{len(names)} names for the {len(parents)} joints "
                              f"of {folder / 'skeleton.bf'}")
    else:
        names = [f"joint{j}" for j in range(len(parents))]
    return Model(vertices=vertices, faces=faces, parents=parents, offsets=offsets,
                 weights=weights, poses=poses, joint_names=tuple(names),
                 name=folder.resolve().name)


def check_weights(path, weights: np.ndarray, vertex_count: int, joint_count: int) -> np.ndarray:
    """Validate (V, J) weights; renormalize rows within the tolerance, reject the rest."""
    rows, cols = weights.shape
    if rows != vertex_count:
        raise FormatError(path, f"{rows} rows, but mesh.obj has {vertex_count} vertices "
                          "(one row per vertex)")
    if cols != joint_count:
        raise FormatError(path, f"{cols} columns, but skeleton.bf has {joint_count} joints "
                          "(one column per joint)")
    negative = np.argwhere(weights < -NEGATIVE_WEIGHT_TOLERANCE)
    if negative.size:
        v, j = (int(i) for i in negative[0])
        raise FormatError(path, f"negative weight {weights[v, j]:.6g}", field=f"vertex {v}, joint {j}")
    weights = np.clip(weights, 0.0, None)
    sums = weights.sum(axis=1)
    off = np.flatnonzero(np.abs(sums - 1.0) > WEIGHT_SUM_TOLERANCE)
    if off.size:
        v = int(off[0])
        raise FormatError(path, f"weights sum to {sums[v]:.6g}, not 1 (tolerance "
                          f"{WEIGHT_SUM_TOLERANCE:g})"
                          + (f"; {off.size} vertices are off" if off.size > 1 else ""),
                          field=f"vertex {v}")
    return weights / sums[:, None]


def check_poses(path, matrix: np.ndarray, joint_count: int) -> np.ndarray:
    """(4J, P) pose columns to (P, J, 4) unit quaternions (w, x, y, z)."""
    rows, cols = matrix.shape
    if rows != 4 * joint_count:
        raise FormatError(path, f"pose columns hold {rows} values, but {joint_count} joints "
                          f"need {4 * joint_count} (4 per joint: w x y z)")
    if cols < 1:
        raise FormatError(path, "no poses (at least the rest pose is needed)")
    poses = matrix.T.reshape(cols, joint_count, 4)
    norms = np.linalg.norm(poses, axis=2)
    zero = np.argwhere(norms < 1e-12)
    if zero.size:
        p, j = (int(i) for i in zero[0])
        raise FormatError(path, "zero quaternion (it is no rotation)",
                          field=f"pose {p + 1}, joint {j}")
    return normalize_quaternions(poses)
