"""Shared by the export tests: running ``skinrender export``, the validator verdict, posed
frames of any model and clip, and small model folders built on the spot."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from click.testing import CliRunner

from skinrender.animation import Timeline
from skinrender.cli import main
from skinrender.formats import write_bf, write_dmat, write_names, write_obj
from skinrender.gltf import load_document
from skinrender.scene.single import walk_clip
from skinrender.posing import Poser
from skinrender.quaternions import axis_angle_to_quaternion

from .conftest import CORPUS, ROOT
from .gltf_tools import validator_reports

ASSETS = ROOT / "assets"
FAST_OGRE = CORPUS / "fast-ogre"


def export(*args) -> object:
    """``skinrender export ARGS`` in process; the click result."""
    return CliRunner().invoke(main, ["export", *map(str, args)], prog_name="skinrender")


def assert_valid(*paths, notes: tuple[str, ...] = ()) -> None:
    """The Khronos validator finds nothing in each file: no error, warning, info or hint,
    but infos and hints whose messages start as ``notes`` say (skips where node or the
    validator is missing)."""
    for report in validator_reports(*paths):
        assert (report["errors"], report["warnings"]) == (0, 0), (report["file"],
                                                                  report["messages"])
        unexpected = [n for n in report["notes"] if not n.startswith(notes or ("\0",))]
        assert report["infos"] + report["hints"] == len(report["notes"]) and not unexpected, \
            (report["file"], report["notes"])


def gltf_json(path) -> dict:
    return load_document(path).json


def model_size(model) -> float:
    """The diagonal of the rest pose's bounding box."""
    vertices = np.concatenate([part.vertices for part in model.parts])
    return float(np.linalg.norm(vertices.max(axis=0) - vertices.min(axis=0)))


def posed_frames(model, clip, times) -> np.ndarray:
    """(F, V, 3) every part's posed vertices (parts in order) at the clip's (F,) times."""
    poser = Poser(model)
    pose = clip.sample(model.skeleton, np.asarray(times, dtype=np.float64))
    world = poser.world(pose)
    return np.stack([np.concatenate([p.vertices for p in poser.pose_frame(world, pose, k)])
                     for k in range(len(pose))])


def walk_frames(model, frames: int, cycles: float = 1.0) -> np.ndarray:
    """(N, V, 3) the frames of ``skinrender walk --frames N --cycles C``."""
    clip = walk_clip(model)
    return posed_frames(model, clip, Timeline.walk(clip, frames, cycles).times())


def strip_folder(folder: Path, roots: int = 2, influences: int = 6, poses: int = 3,
                 names: bool = True) -> Path:
    """A model folder: an open strip of quads along x over a chain of joints split into
    ``roots`` trees, each vertex weighted on ``influences`` joints, ``poses`` key poses
    (bends about z), joints.txt only with ``names``. Its last vertex is used by no face."""
    folder.mkdir(parents=True, exist_ok=True)
    joints = 8
    xs = np.linspace(0.0, 2.0, 15)
    vertices = np.array([(x, y, 0.0) for x in xs for y in (0.0, 0.4)] + [(1.0, 1.0, 1.0)])
    columns = np.arange(len(xs) - 1)
    faces = np.concatenate([np.stack([2 * columns, 2 * columns + 2, 2 * columns + 3], 1),
                            np.stack([2 * columns, 2 * columns + 3, 2 * columns + 1], 1)])
    per_tree = joints // roots
    parents = np.array([-1 if j % per_tree == 0 else j - 1 for j in range(joints)])
    offsets = np.zeros((joints, 3))
    offsets[:, 0] = 2.0 / joints
    offsets[parents < 0, 0] = np.arange(roots) * 2.0 / roots
    centres = (np.arange(joints) + 0.5) * 2.0 / joints
    closeness = 1.0 / (1e-3 + np.abs(vertices[:, :1] - centres[None]))
    keep = np.argsort(-closeness, axis=1)[:, :influences]
    weights = np.zeros_like(closeness)
    np.put_along_axis(weights, keep, np.take_along_axis(closeness, keep, 1), 1)
    weights /= weights.sum(axis=1, keepdims=True)
    angles = np.array([0.0, 0.5, -0.4, 1.0, -1.0][:poses])[:, None] * (np.arange(joints) % 3)
    rotations = axis_angle_to_quaternion(np.broadcast_to([0.0, 0.0, 1.0], angles.shape + (3,)),
                                         angles)
    write_obj(folder / "mesh.obj", vertices, faces)
    write_bf(folder / "skeleton.bf", parents, offsets)
    write_dmat(folder / "weights.dmat", weights)
    write_dmat(folder / "pose.dmat", rotations.reshape(poses, -1).T)
    if names:
        write_names(folder / "joints.txt", [f"bone_{j}" for j in range(joints)])
    return folder
