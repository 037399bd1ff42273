"""glTF materials and textures, as far as skinrender draws them: the base colour (factor,
texture with its sampler and UV set), alpha mode and cutoff, double-sidedness, metallic
and roughness factors. Loaded once per index and shared by the parts that use them; an
image is one LazyImage per index, decoded only when a renderer first needs its pixels."""

from __future__ import annotations

from dataclasses import replace
from functools import lru_cache

from ..errors import FormatError
from ..model import Material, Texture
from .images import LazyImage
from .plugins import texture_set

# glTF's default material (3.9.6): white, fully metallic and rough.
DEFAULT = Material(name="", base_color=(1.0, 1.0, 1.0, 1.0), metallic=1.0, roughness=1.0)


class Materials:
    """Materials and textures of one document, each built on first use."""

    def __init__(self, doc):
        self.doc = doc
        self.material = lru_cache(maxsize=None)(self._material)
        self.texture = lru_cache(maxsize=None)(self._texture)
        self.image = lru_cache(maxsize=None)(lambda i: LazyImage(doc, i))

    def _material(self, index: int | None) -> Material:
        if index is None:
            return DEFAULT
        material = _untextured(self.doc.json["materials"][index])
        info = self.doc.json["materials"][index].get("pbrMetallicRoughness", {}).get(
            "baseColorTexture")
        if info is None:
            return material
        return replace(material, texture=self.texture(info["index"]),
                       texcoord=texture_set(info))

    def _texture(self, index: int) -> Texture | None:
        spec = self.doc.json["textures"][index]
        if "source" not in spec:     # an image only an extension we do not use provides
            return None
        sampler = {}
        if "sampler" in spec:
            sampler = self.doc.json["samplers"][spec["sampler"]]
        return Texture(source=self.image(spec["source"]),
                       mag_filter=sampler.get("magFilter"), min_filter=sampler.get("minFilter"),
                       wrap_s=sampler.get("wrapS", 10497), wrap_t=sampler.get("wrapT", 10497),
                       name=spec.get("name", ""))

    def describe(self) -> dict[str, list[str]]:
        """Lines for ``skinrender info``: every material and texture of the file, read
        from the JSON and the images' headers (a load decodes only the images it draws)."""
        root = self.doc.json
        materials = []
        for spec in root.get("materials", []):
            m = _untextured(spec)
            colour = ", ".join(f"{c:.3g}" for c in m.base_color)
            info = spec.get("pbrMetallicRoughness", {}).get("baseColorTexture")
            texture = "" if info is None else f", texture {info['index']}"
            materials.append(f"{m.name or '(unnamed)'}: base colour ({colour}){texture}, "
                             f"metallic {m.metallic:g}, roughness {m.roughness:g}, "
                             f"{m.alpha_mode}{', double-sided' if m.double_sided else ''}")
        textures = []
        for spec in root.get("textures", []):
            if "source" not in spec:
                textures.append("no image skinrender can use")
                continue
            image = root["images"][spec["source"]]
            kind = image.get("mimeType") or image.get("uri", "")[:40]
            try:
                width, height = self.doc.image_size(spec["source"])
                size = f"{width}x{height}"
            except FormatError:       # drawn, it fails the load; listed, it is told
                size = "that does not decode"
            textures.append(f"{spec.get('name') or '(unnamed)'}: image {spec['source']} "
                            f"{size} ({kind})")
        return {"materials": materials, "textures": textures}


def _untextured(spec: dict) -> Material:
    """A glTF material's factors and modes, without its texture."""
    pbr = spec.get("pbrMetallicRoughness", {})
    return Material(name=spec.get("name", ""),
                    base_color=tuple(float(c) for c in pbr.get("baseColorFactor", (1, 1, 1, 1))),
                    metallic=float(pbr.get("metallicFactor", 1.0)),
                    roughness=float(pbr.get("roughnessFactor", 1.0)),
                    alpha_mode=spec.get("alphaMode", "OPAQUE"),
                    alpha_cutoff=float(spec.get("alphaCutoff", 0.5)),
                    double_sided=bool(spec.get("doubleSided", False)))
