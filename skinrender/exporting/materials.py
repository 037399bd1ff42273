"""Materials and textures as skinrender draws them: glTF's metallic-roughness factors, the
base colour texture (re-encoded as PNG, the same bytes on every machine: :mod:`.png`; its
sampler kept), alpha mode and double-sidedness. Each material, image and sampler is
written once, however many primitives share it."""

from __future__ import annotations

from ..model import Material, Texture
from .png import png_bytes

REPEAT = 10497


class MaterialWriter:
    """Adds materials to a builder, each distinct one once."""

    def __init__(self, builder):
        self.builder = builder
        self.materials: dict[tuple, int] = {}
        self.textures: dict[int, int] = {}
        self.samplers: dict[tuple, int] = {}

    def index(self, material: Material, double_sided: bool) -> int:
        """The glTF material index of ``material`` (drawn double-sided or not)."""
        key = (id(material), double_sided)
        if key not in self.materials:
            self.materials[key] = self.builder.add("materials",
                                                   self._material(material, double_sided))
        return self.materials[key]

    def _material(self, material: Material, double_sided: bool) -> dict:
        pbr = {}
        if tuple(material.base_color) != (1.0, 1.0, 1.0, 1.0):
            pbr["baseColorFactor"] = [float(c) for c in material.base_color]
        if material.metallic != 1.0:
            pbr["metallicFactor"] = float(material.metallic)
        if material.roughness != 1.0:
            pbr["roughnessFactor"] = float(material.roughness)
        if material.texture is not None:
            info = {"index": self._texture(material.texture)}
            if material.texcoord:
                info["texCoord"] = int(material.texcoord)
            pbr["baseColorTexture"] = info
        entry = {"pbrMetallicRoughness": pbr}
        if material.name:
            entry["name"] = material.name
        if material.alpha_mode != "OPAQUE":
            entry["alphaMode"] = material.alpha_mode
        if material.alpha_mode == "MASK" and material.alpha_cutoff != 0.5:
            entry["alphaCutoff"] = float(material.alpha_cutoff)
        if double_sided:
            entry["doubleSided"] = True
        return entry

    def _texture(self, texture: Texture) -> int:
        if id(texture) not in self.textures:
            view = self.builder.add_buffer_view(png_bytes(texture.image))
            image = self.builder.add("images", {"bufferView": view, "mimeType": "image/png"})
            entry = {"source": image}
            sampler = self._sampler(texture)
            if sampler is not None:
                entry["sampler"] = sampler
            if texture.name:
                entry["name"] = texture.name
            self.textures[id(texture)] = self.builder.add("textures", entry)
        return self.textures[id(texture)]

    def _sampler(self, texture: Texture) -> int | None:
        """The texture's sampler, or None where it is glTF's default (repeat, the viewer's
        choice of filters)."""
        spec = {}
        for key, value in (("magFilter", texture.mag_filter), ("minFilter", texture.min_filter)):
            if value is not None:
                spec[key] = int(value)
        for key, value in (("wrapS", texture.wrap_s), ("wrapT", texture.wrap_t)):
            if value != REPEAT:
                spec[key] = int(value)
        if not spec:
            return None
        key = tuple(sorted(spec.items()))
        if key not in self.samplers:
            self.samplers[key] = self.builder.add("samplers", spec)
        return self.samplers[key]
