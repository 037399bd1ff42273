"""glTF materials and textures, as far as skinrender draws them: the base colour (factor,
texture with its sampler and UV set), alpha mode and cutoff, double-sidedness, metallic
and roughness factors. Loaded once per index and shared by the parts that use them."""

from __future__ import annotations

from functools import lru_cache

from ..model import Material, Texture

# glTF's default material (3.9.6): white, fully metallic and rough.
DEFAULT = Material(name="", base_color=(1.0, 1.0, 1.0, 1.0), metallic=1.0, roughness=1.0)


class Materials:
    """Materials and textures of one document, each built on first use."""

    def __init__(self, doc):
        self.doc = doc
        self.material = lru_cache(maxsize=None)(self._material)
        self.texture = lru_cache(maxsize=None)(self._texture)

    def _material(self, index: int | None) -> Material:
        if index is None:
            return DEFAULT
        spec = self.doc.json["materials"][index]
        pbr = spec.get("pbrMetallicRoughness", {})
        texture, texcoord = None, 0
        if "baseColorTexture" in pbr:
            info = pbr["baseColorTexture"]
            texture, texcoord = self.texture(info["index"]), info.get("texCoord", 0)
        return Material(name=spec.get("name", ""),
                        base_color=tuple(float(c) for c in pbr.get("baseColorFactor", (1, 1, 1, 1))),
                        texture=texture, texcoord=texcoord,
                        metallic=float(pbr.get("metallicFactor", 1.0)),
                        roughness=float(pbr.get("roughnessFactor", 1.0)),
                        alpha_mode=spec.get("alphaMode", "OPAQUE"),
                        alpha_cutoff=float(spec.get("alphaCutoff", 0.5)),
                        double_sided=bool(spec.get("doubleSided", False)))

    def _texture(self, index: int) -> Texture | None:
        spec = self.doc.json["textures"][index]
        if "source" not in spec:     # an image only an extension we do not use provides
            return None
        sampler = {}
        if "sampler" in spec:
            sampler = self.doc.json["samplers"][spec["sampler"]]
        return Texture(image=self.doc.image(spec["source"]),
                       mag_filter=sampler.get("magFilter"), min_filter=sampler.get("minFilter"),
                       wrap_s=sampler.get("wrapS", 10497), wrap_t=sampler.get("wrapT", 10497),
                       name=spec.get("name", ""))

    def describe(self) -> dict[str, list[str]]:
        """Lines for ``skinrender info``: every material and texture of the file."""
        root = self.doc.json
        materials = []
        for i, spec in enumerate(root.get("materials", [])):
            m = self.material(i)
            colour = ", ".join(f"{c:.3g}" for c in m.base_color)
            texture = "" if m.texture is None else \
                f", texture {spec['pbrMetallicRoughness']['baseColorTexture']['index']}"
            materials.append(f"{m.name or '(unnamed)'}: base colour ({colour}){texture}, "
                             f"metallic {m.metallic:g}, roughness {m.roughness:g}, "
                             f"{m.alpha_mode}{', double-sided' if m.double_sided else ''}")
        textures = []
        for i, spec in enumerate(root.get("textures", [])):
            t = self.texture(i)
            if t is None:
                textures.append("no image skinrender can use")
                continue
            image = root["images"][spec["source"]]
            kind = image.get("mimeType") or image.get("uri", "")[:40]
            textures.append(f"{t.name or '(unnamed)'}: image {spec['source']} "
                            f"{t.image.shape[1]}x{t.image.shape[0]} ({kind})")
        return {"materials": materials, "textures": textures}
