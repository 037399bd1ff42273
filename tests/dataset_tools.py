"""Independent references for the dataset outputs: model folders of known triangles, rays
cast on the CPU through pixel centres in the OpenCV convention, and running a dataset
command and reading back what it wrote."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from click.testing import CliRunner

from skinrender.cli import main

SMALL = ["--size", "96x72", "--backend", "osmesa", "-q"]


def write_folder(folder: Path, vertices, faces, joints=((0.0, 0.0, 0.0),)) -> Path:
    """A homework model folder: the mesh, a root joint at joints[0] with the others as its
    children (at their absolute positions), every vertex on the root, two key poses (the
    rest pose twice, so that the walk holds still)."""
    folder.mkdir(parents=True, exist_ok=True)
    vertices, faces = np.asarray(vertices, float), np.asarray(faces, int)
    lines = [f"v {float(x)!r} {float(y)!r} {float(z)!r}" for x, y, z in vertices]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in faces]
    (folder / "mesh.obj").write_text("\n".join(lines) + "\n")
    root = np.asarray(joints[0], float)
    bones = [f"0 -1 {float(root[0])!r} {float(root[1])!r} {float(root[2])!r}"]
    for j, position in enumerate(joints[1:], start=1):
        x, y, z = np.asarray(position, float) - root
        bones.append(f"{j} 0 {float(x)!r} {float(y)!r} {float(z)!r}")
    (folder / "skeleton.bf").write_text("\n".join(bones) + "\n")
    count = len(joints)
    weights = np.zeros((len(vertices), count))
    weights[:, 0] = 1.0
    (folder / "weights.dmat").write_text(f"{count} {len(vertices)}\n" + "\n".join(
        str(w) for w in weights.T.reshape(-1)) + "\n")
    rest = np.tile([1.0, 0.0, 0.0, 0.0], count)
    (folder / "pose.dmat").write_text(f"2 {4 * count}\n" + "\n".join(
        str(q) for q in np.concatenate([rest, rest])) + "\n")
    return folder


def octahedron(centre, radius: float):
    """(6, 3) vertices and (8, 3) outward, counter-clockwise faces."""
    c = np.asarray(centre, float)
    vertices = c + radius * np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0],
                                      [0, 0, 1], [0, 0, -1]], float)
    faces = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4],
                      [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]])
    return vertices, faces


def joined(*meshes):
    """Several (vertices, faces) as one mesh."""
    vertices, faces, base = [], [], 0
    for v, f in meshes:
        vertices.append(v)
        faces.append(f + base)
        base += len(v)
    return np.concatenate(vertices), np.concatenate(faces)


def pixel_rays(record: dict, size: tuple[int, int]):
    """World origin (3,) and (H*W, 3) directions of the rays through every pixel centre
    ((j + 0.5, i + 0.5) in the OpenCV convention), scaled so that a ray's parameter is
    the camera-plane distance; row-major order."""
    k, to_cam = camera_matrices(record)
    r, t = to_cam[:3, :3], to_cam[:3, 3]
    width, height = size
    u, v = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
    pixels = np.stack([u.reshape(-1), v.reshape(-1), np.ones(u.size)], axis=1)
    local = pixels @ np.linalg.inv(k).T                # z = 1 in camera coordinates
    return -r.T @ t, local @ r


def ray_hits(origin, directions, vertices, faces):
    """Möller-Trumbore: for (N, 3) rays from ``origin`` and (F, 3) triangles, (N, F) the
    ray parameter of each hit (inf where none) and (N, F) whether the hit face turns its
    back to the ray (the ray leaves the body there)."""
    corners = np.asarray(vertices, float)[np.asarray(faces)]
    e1, e2 = corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]
    normals = np.cross(e1, e2)
    p = np.cross(directions[:, None, :], e2[None])               # (N, F, 3)
    det = np.einsum("fk,nfk->nf", e1, p)
    ok = np.abs(det) > 1e-12
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    s = origin - corners[:, 0]                                    # (F, 3)
    a = np.einsum("fk,nfk->nf", s, p) * inv
    q = np.cross(s, e1)                                           # (F, 3)
    b = np.einsum("nk,fk->nf", directions, q) * inv
    depth = np.einsum("fk,fk->f", e2, q)[None] * inv
    hit = ok & (a >= 0) & (b >= 0) & (a + b <= 1) & (depth > 0)
    backs = np.einsum("nk,fk->nf", directions, normals) > 0
    return np.where(hit, depth, np.inf), backs


def read_dataset(annotations: Path) -> dict:
    return json.loads(Path(annotations).read_text())


def frame_files(folder: Path, record: dict):
    """(image (H, W, 3), mask (H, W), depth (H, W)) of one record."""
    from PIL import Image

    png = Path(folder) / record["file"]
    image = np.asarray(Image.open(png).convert("RGB"))
    mask_path = png.with_name(png.stem + "_mask.png")
    mask = np.asarray(Image.open(mask_path)) if mask_path.exists() else None
    depth_path = png.with_name(png.stem + "_depth.npy")
    depth = np.load(depth_path) if depth_path.exists() else None
    return image, mask, depth


def run(*args):
    """A skinrender command through click's test runner."""
    return CliRunner().invoke(main, list(args))


def dataset(tmp_path, *options, command="walk", model="ogre", name="out", frames="3"):
    """Run a dataset command into tmp_path/name/ and read its annotations."""
    out = tmp_path / name
    out.mkdir(exist_ok=True)
    ann = tmp_path / f"{name}.json"
    result = run(command, "--model", model, "--frames", frames, *SMALL, "--depth", "--mask",
                 "--annotations", str(ann), *options, str(out))
    assert result.exit_code == 0, result.output
    return out, read_dataset(ann)


def camera_matrices(record):
    """(K (3, 3), world_to_camera (4, 4)) of an annotations record."""
    c = record["camera"]
    k = np.array([[c["fx"], 0, c["cx"]], [0, c["fy"], c["cy"]], [0, 0, 1.0]])
    to_cam = np.array(c["world_to_camera"])
    return k, to_cam


def folder_bytes(folder: Path) -> dict[str, bytes]:
    """Every file under ``folder`` by its relative path."""
    return {p.relative_to(folder).as_posix(): p.read_bytes()
            for p in sorted(folder.rglob("*")) if p.is_file()}
