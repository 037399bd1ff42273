"""What the renderer draws of each mesh part: its material, fixed vertex attributes, and the
vertex buffer that each frame overwrites with new positions and normals.

pyrender interleaves a primitive's vertex buffer as positions (3), normals (3), texture
coordinates (2), colours (4); the columns that never change are filled once, and each
frame only the first six are replaced before one glBufferSubData.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model import GREY, Material
from ..srgb import linear_rgba


@dataclass(frozen=True)
class DrawPart:
    """How one part is drawn for a whole run.

    faces: (F, 3) triangles; material: base colour factor (linear RGBA), texture (sRGB),
    alpha mode, metallic and roughness; texcoords: (V, 2) UVs for the texture, or None;
    colors: (V, 4) linear RGBA vertex colours (they multiply the shading), or None; flat:
    drawn with one normal per face (the part's triangles are unwelded for the GPU only);
    cull: cull back faces.
    """

    faces: np.ndarray
    material: Material = GREY
    texcoords: np.ndarray | None = None
    colors: np.ndarray | None = None
    flat: bool = False
    cull: bool = False


def is_closed_oriented(faces: np.ndarray) -> bool:
    """Is (F, 3) a closed surface whose faces all turn the same way?

    True when every directed edge (a, b) occurs exactly once and its reverse (b, a) too.
    """
    faces = np.asarray(faces, dtype=np.int64)
    if not len(faces):
        return False
    edges = faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    if np.any(edges[:, 0] == edges[:, 1]):
        return False
    base = int(faces.max()) + 1
    keys = np.sort(edges[:, 0] * base + edges[:, 1])
    if np.any(keys[1:] == keys[:-1]):
        return False
    reverse = np.sort(edges[:, 1] * base + edges[:, 0])
    return bool(np.array_equal(keys, reverse))


def encloses_volume(vertices: np.ndarray, faces: np.ndarray) -> bool:
    """Do (F, 3) faces over (V, 3) vertices wind outward (positive signed volume)?

    Measured from the middle of the mesh: from the origin, a model far from it (1e6
    away) sums triple products of 1e18 that cancel to its volume, and the sign is noise.
    """
    corners = vertices[faces]
    corners = corners - 0.5 * (corners.min(axis=(0, 1)) + corners.max(axis=(0, 1)))
    return float(np.einsum("ij,ij->i", corners[:, 0],
                           np.cross(corners[:, 1], corners[:, 2])).sum()) > 0


def masked_texture(material: Material) -> np.ndarray | None:
    """For alphaMode MASK: the texture with alpha cut to 0 or 255 at the cutoff (pyrender
    has no alpha test, so masked parts are drawn blended with a binary alpha)."""
    if material.texture is None:
        return None
    image = material.texture.image.copy()
    alpha = image[..., 3].astype(np.float64) / 255.0 * material.base_color[3]
    image[..., 3] = np.where(alpha >= material.alpha_cutoff, 255, 0)
    return image


def pyrender_material(pyrender, material: Material, cull: bool):
    """A pyrender MetallicRoughnessMaterial for a model Material."""
    base = list(material.base_color)
    mode, image = material.alpha_mode, None
    if material.texture is not None:
        image = material.texture.image
    if mode == "MASK":
        image = masked_texture(material)
        base[3] = 1.0
        mode = "BLEND" if image is not None else "OPAQUE"
    texture = None
    if image is not None:
        t = material.texture
        sampler = pyrender.Sampler(magFilter=t.mag_filter, minFilter=t.min_filter,
                                   wrapS=t.wrap_s, wrapT=t.wrap_t)
        # pyrender flips images upside down for OpenGL; glTF's UVs start at the image's top
        # row, so flipping first makes v address rows as glTF means.
        texture = pyrender.Texture(source=np.ascontiguousarray(image[::-1]),
                                   source_channels="RGBA", sampler=sampler)
    return pyrender.MetallicRoughnessMaterial(
        baseColorFactor=base, baseColorTexture=texture, metallicFactor=material.metallic,
        roughnessFactor=material.roughness, alphaMode=mode, doubleSided=not cull)


class PartBuffer:
    """One part's primitive and its per-frame vertex data (see the module docstring)."""

    def __init__(self, pyrender, part: DrawPart, vertex_count: int):
        self.part = part
        faces = np.asarray(part.faces, dtype=np.int64)
        corners = faces.reshape(-1) if part.flat else None
        count = len(corners) if part.flat else vertex_count
        columns = [np.zeros((count, 3)), np.zeros((count, 3))]
        uv = colors = None
        if part.texcoords is not None and part.material.texture is not None:
            uv = part.texcoords[corners] if part.flat else part.texcoords
            columns.append(uv)
        if part.colors is not None:
            colors = part.colors[corners] if part.flat else part.colors
            columns.append(colors)
        self.data = np.ascontiguousarray(np.hstack(columns), dtype=np.float32)
        indices = np.arange(count).reshape(-1, 3) if part.flat else faces
        material = pyrender_material(pyrender, part.material, part.cull)
        self.primitive = pyrender.Primitive(positions=self.data[:, :3], normals=self.data[:, 3:6],
                                            texcoord_0=uv, color_0=colors, indices=indices,
                                            material=material)
        self.uploaded = False

    def fill(self, posed, local) -> None:
        """Write one frame: ``posed`` has vertices (V, 3) and normals (V, 3), or faces and
        face_normals (F, 3) for a flat part; ``local(points, out=)`` writes world points
        in draw coordinates (DrawFrame.local)."""
        if self.part.flat:
            local(posed.vertices[posed.faces.reshape(-1)], out=self.data[:, :3])
            self.data[:, 3:6] = np.repeat(posed.face_normals, 3, axis=0)
        else:
            local(posed.vertices, out=self.data[:, :3])
            self.data[:, 3:6] = posed.normals

    def upload(self, gl) -> None:
        """Overwrite the GPU's copy (pyrender makes it itself at the first render)."""
        if not self.uploaded:
            self.primitive.positions = self.data[:, :3]
            self.primitive.normals = self.data[:, 3:6]
            return
        gl.glBindBuffer(gl.GL_ARRAY_BUFFER, self.primitive._buffers[0])
        gl.glBufferSubData(gl.GL_ARRAY_BUFFER, 0, self.data.nbytes, self.data)
        gl.glBindBuffer(gl.GL_ARRAY_BUFFER, 0)


WHITE = Material(name="white", base_color=(1.0, 1.0, 1.0, 1.0), metallic=0.0, roughness=0.7)


def homework_part(faces: np.ndarray, rest_vertices: np.ndarray,
                  colors: np.ndarray | None = None,
                  linear: np.ndarray | None = None) -> DrawPart:
    """A homework mesh as the homework viewer drew it: the light grey, or white under
    vertex colours (sRGB ``colors`` (V, 3), the weights view, or ``linear`` (V, 4)
    RGBA, a folder's own), back faces culled only where the surface is closed,
    consistently oriented and wound outward (that halves llvmpipe's work; an open or
    inconsistent mesh is drawn double-sided)."""
    cull = is_closed_oriented(faces) and encloses_volume(rest_vertices, faces)
    if colors is not None:
        linear = linear_rgba(colors)
    if linear is None:
        return DrawPart(faces=faces, material=GREY, cull=cull)
    return DrawPart(faces=faces, material=WHITE, colors=linear, cull=cull)
