"""A built model written as a model folder in the homework's format."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..formats import write_bf, write_dmat, write_names, write_obj


def write_model_folder(folder: str | os.PathLike, *, vertices, faces, parents, offsets,
                       weights, poses, joint_names, header: str, colors=None) -> None:
    """Write a model folder in the homework's format.

    vertices (V, 3), faces (F, 3), parents (J,), offsets (J, 3), weights (V, J),
    poses (P, J, 4) quaternions w x y z, joint_names J strings; colors: (V, 3) sRGB in
    [0, 1] for colors.dmat, or None for none.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    poses = np.asarray(poses, dtype=np.float64)
    write_obj(folder / "mesh.obj", vertices, faces, header=header)
    write_bf(folder / "skeleton.bf", parents, offsets)
    write_dmat(folder / "weights.dmat", weights)
    write_dmat(folder / "pose.dmat", poses.reshape(len(poses), -1).T)
    write_names(folder / "joints.txt", list(joint_names))
    if colors is not None:
        write_dmat(folder / "colors.dmat", colors)
