"""The surface seen at each pixel centre, exactly: the triangle the triangle pass found
there (:mod:`..rendering.triangles`) intersected on the CPU, in float64, with the ray
through the pixel's centre, giving the point's barycentric coordinates on that triangle,
its depth and its camera-space position. Flow, normals and parts are read from these.

In the annotations' OpenCV camera coordinates (x right, y down, z forward), the ray
through pixel centre (u, v) is the direction d = ((u - cx) / fx, (v - cy) / fy, 1), whose
parameter is the depth z. For a triangle A, B, C (camera coordinates), the point t·d on
its plane has barycentric weights proportional to d · (B × C), d · (C × A), d · (A × B)
(the volumes of the tetrahedra the eye, the ray and an edge span), which sum to
d · n with n = (B - A) × (C - A); and t = (n · A) / (n · d). The three cross products
and n · A are computed once per triangle and frame, leaving each pixel a gather and a
few products. Winding does not matter: reversing a triangle turns every weight's sign, and
their ratio stays.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..annotations import intrinsics, to_camera, world_to_camera


class SurfaceTable:
    """The whole model's triangles for one run, in the renderer's draw order, set up once.

    parts: the renderer's DrawParts; vertex_counts: each part's vertex count. faces:
    (F, 3) int64 indices into the parts' vertices stacked in order; part: (F,) the part
    of each triangle; normal_faces: (F, 3) the rows of the stacked shading normals
    (:meth:`normals`) at each corner: a smooth part's vertex normals, a flat part's face
    normal at all three corners.
    """

    def __init__(self, parts, vertex_counts):
        faces, normal_faces, owner = [], [], []
        vertex_base = normal_base = 0
        self.flat = tuple(bool(p.flat) for p in parts)
        for i, (part, count) in enumerate(zip(parts, vertex_counts)):
            f = np.asarray(part.faces, dtype=np.int64)
            faces.append(f + vertex_base)
            if part.flat:
                normal_faces.append(np.repeat(np.arange(len(f)) + normal_base, 3).reshape(-1, 3))
                normal_base += len(f)
            else:
                normal_faces.append(f + normal_base)
                normal_base += int(count)
            owner.append(np.full(len(f), i, dtype=np.int64))
            vertex_base += int(count)
        self.faces = np.concatenate(faces) if faces else np.zeros((0, 3), np.int64)
        self.normal_faces = np.concatenate(normal_faces) if faces else self.faces.copy()
        self.part = np.concatenate(owner) if owner else np.zeros(0, np.int64)

    @classmethod
    def of(cls, parts, model) -> "SurfaceTable":
        """The table of a renderer's DrawParts for ``model`` (one DrawPart per MeshPart)."""
        return cls(parts, [len(p.vertices) for p in model.parts])

    @staticmethod
    def vertices(posed) -> np.ndarray:
        """(V, 3) every posed part's vertices, stacked (world space)."""
        return np.concatenate([p.vertices for p in posed])

    def normals(self, posed) -> np.ndarray:
        """(M, 3) every posed part's shading normals as the renderer draws them (vertex
        normals, or a flat part's face normals), stacked (world space)."""
        return np.concatenate([p.face_normals if flat else p.normals
                               for p, flat in zip(posed, self.flat)])


@dataclass(frozen=True)
class SurfaceSamples:
    """The surface at every covered pixel of one frame (P pixels).

    shape: (H, W); pixels: (P,) flat indices, row-major; triangles: (P,) into the table;
    corners: (P, 3) the triangles' vertex rows (table.faces); weights: (P, 3) float64
    barycentric coordinates of the point on them; rays: (P, 3) the pixel-centre rays
    (z = 1, camera coordinates); depth: (P,) the point's z, so that the point is
    depth · ray; face_normals: (P, 3) the triangles' (unnormalized) geometric normals in
    camera coordinates; world_to_camera: (4, 4) the OpenCV camera of the frame.
    """

    shape: tuple[int, int]
    pixels: np.ndarray
    triangles: np.ndarray
    corners: np.ndarray
    weights: np.ndarray
    rays: np.ndarray
    depth: np.ndarray
    face_normals: np.ndarray
    world_to_camera: np.ndarray

    @property
    def points(self) -> np.ndarray:
        """(P, 3) the surface points in camera coordinates."""
        return self.depth[:, None] * self.rays

    def image(self, values: np.ndarray, dtype=np.float32) -> np.ndarray:
        """(P, ...) per-pixel values -> (H, W, ...) of ``dtype``, 0 where no surface."""
        values = np.asarray(values)
        out = np.zeros((self.shape[0] * self.shape[1], *values.shape[1:]), dtype=dtype)
        out[self.pixels] = values
        return out.reshape(*self.shape, *values.shape[1:])

    def depth_image(self) -> np.ndarray:
        """(H, W) float32 camera-plane distances, as renderer.depth() gives them."""
        return self.image(self.depth)


def pixel_rays(pixels: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """(P,) flat pixel indices of an (H, W) image -> (P, 3) rays through their centres,
    (x, y, 1) in OpenCV camera coordinates."""
    height, width = shape
    fx, fy, cx, cy = intrinsics((width, height))
    rows, columns = np.divmod(pixels, width)
    rays = np.ones((len(pixels), 3))
    rays[:, 0] = (columns + 0.5 - cx) / fx
    rays[:, 1] = (rows + 0.5 - cy) / fy
    return rays


def sample_surface(ids: np.ndarray, table: SurfaceTable, posed, camera_pose) -> SurfaceSamples:
    """The surface at each covered pixel of a frame.

    ids: (H, W) uint32 from renderer.triangles() (0: none, else 1 + triangle); posed: the
    frame's PosedParts, as uploaded; camera_pose: (4, 4) the camera-to-world pose it was
    drawn from.
    """
    to_cam = world_to_camera(camera_pose)
    shape = ids.shape
    flat_ids = ids.reshape(-1)
    pixels = np.flatnonzero(flat_ids)
    triangles = flat_ids[pixels].astype(np.int64)
    triangles -= 1
    vertices = to_camera(SurfaceTable.vertices(posed), to_cam)
    a, b, c = (vertices[table.faces[:, k]] for k in range(3))
    # Per triangle: the weights' three vectors and the plane (n, n · A).
    spans = np.stack([np.cross(b, c), np.cross(c, a), np.cross(a, b)], axis=2)   # (F, 3, 3)
    normal = np.cross(b - a, c - a)
    offset = np.einsum("fk,fk->f", normal, a)
    rays = pixel_rays(pixels, shape)
    # np.take and einsum: fancy indexing and broadcast products are several times slower
    weights = np.einsum("pjk,pj->pk", spans.take(triangles, axis=0), rays)
    normals = normal.take(triangles, axis=0)
    total = np.einsum("pk,pk->p", normals, rays)
    # A triangle seen edge-on covers a pixel whose ray runs in its plane: its centroid.
    scale = np.sqrt(np.einsum("pk,pk->p", normals, normals) * np.einsum("pk,pk->p", rays, rays))
    grazing = ~(np.abs(total) > 1e-12 * scale)
    if grazing.any():
        total[grazing] = 1.0
        weights[grazing] = 1.0 / 3.0 * total[grazing, None]
    weights /= total[:, None]
    depth = offset.take(triangles) / total
    if grazing.any():
        depth[grazing] = (a + b + c)[triangles[grazing], 2] / 3.0
    return SurfaceSamples(shape, pixels, triangles, table.faces.take(triangles, axis=0),
                          weights, rays, depth, normals, to_cam)
