"""A model folder (mesh.obj, skeleton.bf, weights.dmat, pose.dmat, joints.txt, and
optionally colors.dmat): read and cross-checked, file against file."""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import FormatError
from ..quaternions import normalize_quaternions
from .bf import read_bf
from .dmat import read_dmat
from .names import read_names
from .obj import read_obj

WEIGHT_SUM_TOLERANCE = 1e-3
NEGATIVE_WEIGHT_TOLERANCE = 1e-9


@dataclass(frozen=True)
class FolderModel:
    """A model folder's contents, validated against each other.

    vertices: (V, 3); faces: (F, 3); parents: (J,); offsets: (J, 3); weights: (V, J) rows
    summing to 1; poses: (P, J, 4) unit quaternions (w, x, y, z); joint_names: J names
    (``joint0``, ... without joints.txt); name: the folder's name; colors: (V, 3) sRGB
    vertex colours in [0, 1] from colors.dmat, or None without one.
    """

    vertices: np.ndarray
    faces: np.ndarray
    parents: np.ndarray
    offsets: np.ndarray
    weights: np.ndarray
    poses: np.ndarray
    joint_names: tuple[str, ...]
    name: str
    colors: np.ndarray | None = None


# Every file read_folder reads (the last two only where they are there).
FOLDER_FILES = ("mesh.obj", "skeleton.bf", "weights.dmat", "pose.dmat", "joints.txt",
                "colors.dmat")


def read_folder(folder: str | os.PathLike) -> FolderModel:
    """Read and cross-check the files of a model folder."""
    folder = Path(folder)
    vertices, faces = read_obj(inside(folder, "mesh.obj"))
    parents, offsets = read_bf(inside(folder, "skeleton.bf"))
    weights = check_weights(folder / "weights.dmat", read_dmat(inside(folder, "weights.dmat")),
                            vertex_count=len(vertices), joint_count=len(parents))
    poses = check_poses(folder / "pose.dmat", read_dmat(inside(folder, "pose.dmat")),
                        len(parents))
    names_path = folder / "joints.txt"
    if names_path.exists():
        names = read_names(inside(folder, "joints.txt"))
        if len(names) != len(parents):
            raise FormatError(names_path, f"{len(names)} names for the {len(parents)} joints "
                              f"of {folder / 'skeleton.bf'}")
    else:
        names = [f"joint{j}" for j in range(len(parents))]
    colors = None
    if (folder / "colors.dmat").exists():
        colors = check_colors(folder / "colors.dmat", read_dmat(inside(folder, "colors.dmat")),
                              len(vertices))
    return FolderModel(vertices=vertices, faces=faces, parents=parents, offsets=offsets,
                       weights=weights, poses=poses, joint_names=tuple(names),
                       name=folder.resolve().name, colors=colors)


def inside(folder: Path, name: str) -> Path:
    """``folder / name``, refused when it is a link that leads out of the folder: a
    stranger's model folder must not make skinrender read other files (or devices)."""
    path = folder / name
    try:
        target, root = path.resolve(), folder.resolve()
    except (OSError, RuntimeError):   # a loop of links: reading it fails with its reason
        return path
    if not target.is_relative_to(root):
        raise FormatError(path, f"a link to {target}, outside the model folder")
    return path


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
    # Checked before summing: a row of 1e308s would overflow the sum.
    over = np.argwhere(weights > 1.0 + WEIGHT_SUM_TOLERANCE)
    if over.size:
        v, j = (int(i) for i in over[0])
        raise FormatError(path, f"weight {weights[v, j]:.6g} is above 1 (weights are "
                          "non-negative and sum to 1)", field=f"vertex {v}, joint {j}")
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


def check_colors(path, colors: np.ndarray, vertex_count: int) -> np.ndarray:
    """Validate (V, 3) sRGB vertex colours: one row per vertex, red, green and blue in
    [0, 1]."""
    rows, cols = colors.shape
    if rows != vertex_count:
        raise FormatError(path, f"{rows} rows, but mesh.obj has {vertex_count} vertices "
                          "(one row per vertex)")
    if cols != 3:
        raise FormatError(path, f"{cols} columns, not 3 (sRGB red, green, blue, each 0 to 1)")
    outside = np.argwhere((colors < 0.0) | (colors > 1.0))
    if outside.size:
        v, c = (int(i) for i in outside[0])
        raise FormatError(path, f"{colors[v, c]:.6g} is outside 0 to 1 (sRGB values)",
                          field=f"vertex {v}, {('red', 'green', 'blue')[c]}")
    return colors


def check_poses(path, matrix: np.ndarray, joint_count: int) -> np.ndarray:
    """(4J, P) pose columns to (P, J, 4) unit quaternions (w, x, y, z)."""
    rows, cols = matrix.shape
    if rows != 4 * joint_count:
        raise FormatError(path, f"pose columns hold {rows} values, but {joint_count} joints "
                          f"need {4 * joint_count} (4 per joint: w x y z)")
    if cols < 1:
        raise FormatError(path, "no poses (at least the rest pose is needed)")
    poses = matrix.T.reshape(cols, joint_count, 4)
    # Only an exact zero has no direction: normalizing scales first, so that tiny and
    # huge quaternions (1e-200, 1e200) are rotations like any other.
    zero = np.argwhere(~poses.any(axis=2))
    if zero.size:
        p, j = (int(i) for i in zero[0])
        raise FormatError(path, "zero quaternion (it is no rotation)",
                          field=f"pose {p + 1}, joint {j}")
    return normalize_quaternions(poses)
