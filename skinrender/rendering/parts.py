"""What the renderer draws of each mesh part: its material, fixed vertex attributes, and the
vertex buffer that each frame overwrites with new positions and normals.

pyrender interleaves a primitive's vertex buffer as positions (3), normals (3), texture
coordinates (2), colours (4); the columns that never change are filled once, and each
frame only the first six are replaced before one glBufferSubData.

Textures (:class:`Textures`): one pyrender texture, so one GL texture, per image (and
sampler, and MASK cut) for the whole renderer, however many parts use it; its pixels are
decoded on first use and, when the image is larger than the render can show (over
:data:`MAX_TEXTURE` on a side, or over :data:`TEXTURE_RENDER_RATIO` times the longer side
of the render, supersampling included), reduced once by a whole factor (block means in
sRGB, as the GL's own mipmaps are made), with a notice naming the image and both sizes.
"""

from __future__ import annotations

import sys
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


# A texture is kept to at most this many pixels a side, and to this many times the longer
# side of the render: more pixels than that only cost memory (a 6000 x 6000 RGBA image
# is 144 MB, and llvmpipe keeps it again with its mipmaps) and change nothing drawn.
MAX_TEXTURE = 4096
TEXTURE_RENDER_RATIO = 4
_TOLD: set = set()      # the downsampling notices this process has given
_TELLING = [True]


def keep_notes_quiet() -> None:
    """Tell no note from here on in this process: a ``--jobs`` worker other than the
    first, so that the shot's notes are told once, as by one process."""
    _TELLING.clear()


def texture_limit(render_size: tuple[int, int]) -> int:
    """The longest side a texture keeps for a render of (width, height) pixels."""
    return min(MAX_TEXTURE, TEXTURE_RENDER_RATIO * max(render_size))


def masked_texture(material: Material, image: np.ndarray | None = None) -> np.ndarray | None:
    """For alphaMode MASK: the texture (or ``image``, its pixels) with alpha cut to 0 or
    255 at the cutoff (pyrender has no alpha test, so masked parts are drawn blended with
    a binary alpha)."""
    if material.texture is None:
        return None
    image = (material.texture.image if image is None else image).copy()
    alpha = image[..., 3].astype(np.float64) / 255.0 * material.base_color[3]
    image[..., 3] = np.where(alpha >= material.alpha_cutoff, 255, 0)
    return image


class Textures:
    """The pyrender textures of one renderer: one per image, sampler and MASK cut, its
    pixels at most ``longest`` a side (see the module docstring)."""

    def __init__(self, pyrender, longest: int | None = None, render_size=None):
        self.pyrender = pyrender
        self.longest = longest
        self.render_size = render_size
        self._made: dict = {}

    def get(self, material: Material):
        """The base-colour texture of ``material`` as a pyrender Texture, or None."""
        t = material.texture
        if t is None:
            return None
        mask = (material.alpha_cutoff, material.base_color[3]) \
            if material.alpha_mode == "MASK" else None
        key = (id(t.source), t.mag_filter, t.min_filter, t.wrap_s, t.wrap_t, mask)
        if key not in self._made:
            image = self._pixels(t)
            if mask is not None:
                image = masked_texture(material, image)
            sampler = self.pyrender.Sampler(magFilter=t.mag_filter, minFilter=t.min_filter,
                                            wrapS=t.wrap_s, wrapT=t.wrap_t)
            # pyrender flips images upside down for OpenGL; glTF's UVs start at the image's
            # top row, so flipping first makes v address rows as glTF means.
            texture = self.pyrender.Texture(source=np.ascontiguousarray(image[::-1]),
                                            source_channels="RGBA", sampler=sampler)
            self._made[key] = (t.source, texture)     # the source kept: its id stays unique
        return self._made[key][1]

    def _pixels(self, texture) -> np.ndarray:
        image = texture.pixels(self.longest)
        width, height = texture.size
        if (image.shape[1], image.shape[0]) != (width, height):
            notice = (f"{texture.label}: the {width}x{height} image is downsampled to "
                      f"{image.shape[1]}x{image.shape[0]} for a render of "
                      f"{self.render_size[0]}x{self.render_size[1]} (textures keep at most "
                      f"{self.longest} pixels a side: {MAX_TEXTURE}, and "
                      f"{TEXTURE_RENDER_RATIO} times the render's size)")
            if notice not in _TOLD and _TELLING:
                _TOLD.add(notice)
                print(f"skinrender: note: {notice}", file=sys.stderr)
        return image


def pyrender_material(pyrender, material: Material, cull: bool,
                      textures: Textures | None = None):
    """A pyrender MetallicRoughnessMaterial for a model Material (its texture from
    ``textures``, shared, or made for it alone)."""
    base = list(material.base_color)
    mode = material.alpha_mode
    texture = (textures or Textures(pyrender)).get(material)
    if mode == "MASK":
        base[3] = 1.0
        mode = "BLEND" if texture is not None else "OPAQUE"
    return pyrender.MetallicRoughnessMaterial(
        baseColorFactor=base, baseColorTexture=texture, metallicFactor=material.metallic,
        roughnessFactor=material.roughness, alphaMode=mode, doubleSided=not cull)


# The most vertex rows one group holds: pyrender keeps a primitive's indices as float32,
# which holds every integer only up to 2^24.
MAX_GROUP_ROWS = 1 << 24


def group_key(part: DrawPart):
    """What parts drawn as one must share (:func:`draw_groups`), or None for a part drawn
    alone: an opaque material (the same one), culling, flat shading, and which vertex
    attributes the primitive has. Transparent parts are drawn alone, in the draw order
    that their blending depends on: a transparent material's, and one whose vertex
    colours are not all opaque (pyrender draws such a primitive with the transparent
    ones, after every opaque one)."""
    material = part.material
    if material.alpha_mode != "OPAQUE":
        return None
    if part.colors is not None and not np.all(np.asarray(part.colors)[:, 3] == 1.0):
        return None
    textured = part.texcoords is not None and material.texture is not None
    return id(material), part.flat, part.cull, textured, part.colors is not None


def draw_rows(part: DrawPart, vertex_count: int) -> int:
    """The vertex rows a part takes in its primitive: a flat part's corners, else its
    vertices."""
    return 3 * len(part.faces) if part.flat else int(vertex_count)


def draw_groups(parts: list[DrawPart], vertex_counts=None) -> list[list[int]]:
    """The parts' indices grouped into what is drawn as one, each group in the draw
    order, the groups in the order of their first part: a scene's characters of one
    model (or any parts of one material) make one draw per material, not per part.
    ``vertex_counts``: each part's vertices (for :data:`MAX_GROUP_ROWS`; None: the
    faces' highest index + 1)."""
    groups: dict = {}
    rows: dict = {}
    alone = full = 0
    for index, part in enumerate(parts):
        key = group_key(part)
        count = (int(np.max(part.faces)) + 1 if len(part.faces) else 0) \
            if vertex_counts is None else vertex_counts[index]
        needs = draw_rows(part, count)
        if key is not None and key in groups and rows[key] + needs > MAX_GROUP_ROWS:
            groups[("full", full)] = groups.pop(key)        # a new group from here
            rows.pop(key)
            full += 1
        if key is None:
            key, alone = ("alone", alone), alone + 1
        groups.setdefault(key, []).append(index)
        rows[key] = rows.get(key, 0) + needs
    return sorted(groups.values(), key=lambda group: group[0])


class PartBuffer:
    """One primitive that draws a group of parts (:func:`draw_groups`, often one part):
    their vertex rows in turn and their triangles in turn, so that each part's triangles
    are a contiguous range of the index buffer (``spans``) that a pass can draw alone;
    and the per-frame vertex data (see the module docstring)."""

    def __init__(self, pyrender, parts, vertex_counts, textures: Textures | None = None):
        parts = [parts] if isinstance(parts, DrawPart) else list(parts)
        vertex_counts = [vertex_counts] if np.isscalar(vertex_counts) else list(vertex_counts)
        self.parts = parts
        self.part = parts[0]
        blocks, self._faces, self.rows, self.corners = [], [], [], []
        textured = self.part.texcoords is not None and self.part.material.texture is not None
        offset = 0
        for part, vertex_count in zip(parts, vertex_counts):
            faces = np.asarray(part.faces, dtype=np.int64)
            corners = faces.reshape(-1) if part.flat else None
            count = len(corners) if part.flat else vertex_count
            columns = [np.zeros((count, 3)), np.zeros((count, 3))]
            if textured:
                columns.append(part.texcoords[corners] if part.flat else part.texcoords)
            if part.colors is not None:
                columns.append(part.colors[corners] if part.flat else part.colors)
            blocks.append(np.hstack(columns))
            self._faces.append((np.arange(count).reshape(-1, 3) if part.flat else faces)
                               + offset)
            self.rows.append(slice(offset, offset + count))
            self.corners.append(corners)
            offset += count
        self.data = np.ascontiguousarray(np.vstack(blocks), dtype=np.float32)
        counts = [len(f) for f in self._faces]
        # Each part's (first triangle, triangles) in the index buffer.
        self.spans = list(zip(np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(int),
                              counts))
        self.indices = np.concatenate(self._faces)
        uv = self.data[:, 6:8] if textured else None
        colors = self.data[:, 8 if textured else 6:] if self.part.colors is not None else None
        material = pyrender_material(pyrender, self.part.material, self.part.cull, textures)
        self.primitive = pyrender.Primitive(positions=self.data[:, :3], normals=self.data[:, 3:6],
                                            texcoord_0=uv, color_0=colors,
                                            indices=self.indices, material=material)
        self.uploaded = False
        # A mirrored frame draws the same corners in the other order (the triangles wind
        # the other way, glTF's rule), by its index buffer: the vertex rows, and with them
        # a flat part's per-corner texture coordinates and colours, stay as they are.
        self.mirrored = self._indices_mirrored = (False,) * len(parts)

    def fill(self, posed, local) -> None:
        """Write one frame: ``posed``, one PosedPart per part of the group (or one for a
        group of one), has vertices (V, 3) and normals (V, 3), or faces and face_normals
        (F, 3) for a flat part; ``local(points, out=)`` writes world points in draw
        coordinates (DrawFrame.local)."""
        posed = [posed] if len(self.parts) == 1 and not isinstance(posed, (list, tuple)) \
            else posed
        for part, rows, corners, now in zip(self.parts, self.rows, self.corners, posed):
            if part.flat:
                local(now.vertices[corners], out=self.data[rows, :3])
                self.data[rows, 3:6] = np.repeat(now.face_normals, 3, axis=0)
            else:
                local(now.vertices, out=self.data[rows, :3])
                self.data[rows, 3:6] = now.normals
        self.mirrored = tuple(bool(now.mirrored) for now in posed)

    def _current_indices(self) -> np.ndarray:
        if not any(self.mirrored):
            return self.indices
        return np.concatenate([f[:, ::-1] if m else f
                               for f, m in zip(self._faces, self.mirrored)])

    def upload(self, gl) -> None:
        """Overwrite the GPU's copy (pyrender makes it itself at the first render)."""
        if not self.uploaded:
            self.primitive.positions = self.data[:, :3]
            self.primitive.normals = self.data[:, 3:6]
            self.primitive.indices = self._current_indices()
            self._indices_mirrored = self.mirrored
            return
        gl.glBindBuffer(gl.GL_ARRAY_BUFFER, self.primitive._buffers[0])
        gl.glBufferSubData(gl.GL_ARRAY_BUFFER, 0, self.data.nbytes, self.data)
        gl.glBindBuffer(gl.GL_ARRAY_BUFFER, 0)
        if self.mirrored != self._indices_mirrored:
            # The copy-write target: the element array binding belongs to a vertex array.
            rows = np.ascontiguousarray(self._current_indices(), dtype=np.uint32)
            gl.glBindBuffer(gl.GL_COPY_WRITE_BUFFER, self.primitive._buffers[-1])
            gl.glBufferSubData(gl.GL_COPY_WRITE_BUFFER, 0, rows.nbytes, rows)
            gl.glBindBuffer(gl.GL_COPY_WRITE_BUFFER, 0)
            self._indices_mirrored = self.mirrored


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
