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
(the rows of a 3 x 3 "spans" matrix S) and n · A are computed once per triangle seen and
frame, leaving each pixel a gather and a few products. Winding does not matter:
reversing a triangle turns every weight's sign, and their ratio stays.

Anything linear in the corners' values V (3 x 3, a corner a column) is, at a pixel,
V S d / (n · d): one matrix per triangle (V S), a gather and a product per pixel
(:meth:`SurfaceSamples.through`). The flow projects such a point, and the normals
normalize such a vector, so neither needs the division.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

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
        """The table of a renderer's DrawParts for ``model`` (one DrawPart per MeshPart),
        or for a scene's models (a list, in draw order)."""
        models = model if isinstance(model, (list, tuple)) else [model]
        return cls(parts, [len(p.vertices) for m in models for p in m.parts])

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
    """The surface at every covered pixel of one frame (P pixels on U distinct triangles).

    shape: (H, W); pixels: (P,) flat indices, row-major; triangles: (P,) into the table;
    rays: (P, 3) the pixel-centre rays (z = 1, camera coordinates); world_to_camera:
    (4, 4) the OpenCV camera of the frame. Per triangle seen: used (U,) its index in the
    table, corners_used (U, 3) its vertex rows, spans (U, 3, 3) the weights' vectors as
    rows (the module docstring), plane (U, 3) its geometric normal n and offset (U,)
    n · A, all in camera coordinates; local: (P,) each pixel's row of those.

    The per-pixel values follow on demand: ``weights`` (P, 3) barycentric coordinates,
    ``depth`` (P,) the point's z, ``points`` (P, 3), ``face_normals`` (P, 3).
    """

    shape: tuple[int, int]
    pixels: np.ndarray
    triangles: np.ndarray
    rays: np.ndarray
    world_to_camera: np.ndarray
    used: np.ndarray
    local: np.ndarray
    corners_used: np.ndarray
    spans: np.ndarray
    plane: np.ndarray
    offset: np.ndarray

    @cached_property
    def along(self) -> np.ndarray:
        """(P,) n · d: the weights' sum before they are normalized. It is 0 only for a
        ray in the triangle's plane, which a pixel the triangle covers cannot have (the
        plane would hold the eye, and the triangle project to a line): a stand-in keeps
        the division finite should rounding ever make it so."""
        total = np.einsum("pk,pk->p", self.plane.take(self.local, axis=0), self.rays)
        return np.where(np.abs(total) > 0, total, 1e-300)

    @cached_property
    def weights(self) -> np.ndarray:
        """(P, 3) float64 barycentric coordinates of each point on its triangle."""
        # np.take and einsum: fancy indexing and broadcast products are several times slower
        weights = np.einsum("pkj,pj->pk", self.spans.take(self.local, axis=0), self.rays)
        return weights / self.along[:, None]

    @cached_property
    def depth(self) -> np.ndarray:
        """(P,) the points' z (camera-plane distance)."""
        return self.offset.take(self.local) / self.along

    @property
    def corners(self) -> np.ndarray:
        """(P, 3) the vertex rows of each pixel's triangle (table.faces)."""
        return self.corners_used.take(self.local, axis=0)

    @property
    def face_normals(self) -> np.ndarray:
        """(P, 3) each pixel's triangle's geometric normal (unnormalized), camera axes."""
        return self.plane.take(self.local, axis=0)

    @property
    def points(self) -> np.ndarray:
        """(P, 3) the surface points in camera coordinates."""
        return self.depth[:, None] * self.rays

    def through(self, columns: np.ndarray) -> np.ndarray:
        """(P, 3): each pixel's ray through its triangle's matrix M S (see the module
        docstring), given as (3, U, 3) columns (:meth:`corner_matrix`): the corner values
        blended by the point's barycentric coordinates, times n · d."""
        x, y = self.rays[:, 0:1], self.rays[:, 1:2]
        # A ray is (x, y, 1): two products and the third column; gathered column by column
        out = columns[2].take(self.local, axis=0)
        out += columns[0].take(self.local, axis=0) * x
        out += columns[1].take(self.local, axis=0) * y
        return out

    def corner_matrix(self, corner_values: np.ndarray) -> np.ndarray:
        """(3, U, 3): the columns of M S per triangle seen, for (U, 3, 3) values at its
        corners (corner, value), M's columns the corners' values: what :meth:`through`
        takes."""
        spans = self.spans
        columns = np.empty((3, *corner_values.shape[::2]))
        for j in range(3):          # three columns, each a sum over the three corners
            np.multiply(corner_values[:, 0], spans[:, 0, j, None], out=columns[j])
            columns[j] += corner_values[:, 1] * spans[:, 1, j, None]
            columns[j] += corner_values[:, 2] * spans[:, 2, j, None]
        return columns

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
    # The triangles seen, without a sort: a mark per triangle, and each one's rank.
    seen = np.zeros(len(table.faces) + 1, dtype=bool)
    seen[triangles] = True
    used = np.flatnonzero(seen)
    local = (np.cumsum(seen) - 1).take(triangles)
    corners = table.faces.take(used, axis=0)
    vertices = to_camera(SurfaceTable.vertices(posed), to_cam)
    a, b, c = (vertices.take(corners[:, k], axis=0) for k in range(3))
    spans = np.stack([np.cross(b, c), np.cross(c, a), np.cross(a, b)], axis=1)   # (U, 3, 3)
    plane = np.cross(b - a, c - a)
    offset = np.einsum("uk,uk->u", plane, a)
    return SurfaceSamples(shape, pixels, triangles, pixel_rays(pixels, shape), to_cam, used,
                          local, corners, spans, plane, offset)
