"""Validation of images, samplers, textures, materials and cameras."""

from __future__ import annotations

from .extensions import check_extension_objects

MAG_FILTERS = {9728: "NEAREST", 9729: "LINEAR"}
MIN_FILTERS = {9728: "NEAREST", 9729: "LINEAR", 9984: "NEAREST_MIPMAP_NEAREST",
               9985: "LINEAR_MIPMAP_NEAREST", 9986: "NEAREST_MIPMAP_LINEAR",
               9987: "LINEAR_MIPMAP_LINEAR"}
WRAPS = {33071: "CLAMP_TO_EDGE", 33648: "MIRRORED_REPEAT", 10497: "REPEAT"}
ALPHA_MODES = ("OPAQUE", "MASK", "BLEND")
CAMERA_TYPES = ("perspective", "orthographic")


def check_images(fields) -> None:
    for _, image, ptr in fields.objects(fields.root, "", "images"):
        uri = fields.string(image, ptr, "uri")
        view = fields.index(image, ptr, "bufferView", "bufferViews")
        mime = fields.string(image, ptr, "mimeType")
        if (uri is None) == (view is None):
            raise fields.error(ptr, "must have exactly one of uri and bufferView")
        if view is not None and mime is None:
            raise fields.error(ptr, "an image in a bufferView needs a mimeType")


def check_samplers(fields) -> None:
    for _, sampler, ptr in fields.objects(fields.root, "", "samplers"):
        fields.enum(sampler, ptr, "magFilter", MAG_FILTERS)
        fields.enum(sampler, ptr, "minFilter", MIN_FILTERS)
        fields.enum(sampler, ptr, "wrapS", WRAPS)
        fields.enum(sampler, ptr, "wrapT", WRAPS)


def check_textures(fields) -> None:
    for _, texture, ptr in fields.objects(fields.root, "", "textures"):
        fields.index(texture, ptr, "sampler", "samplers")
        # source may be absent when an extension supplies the image (KHR_texture_basisu).
        fields.index(texture, ptr, "source", "images")


def check_materials(fields) -> None:
    for _, material, ptr in fields.objects(fields.root, "", "materials"):
        pbr = fields.object(material, ptr, "pbrMetallicRoughness")
        if pbr is not None:
            where = f"{ptr}/pbrMetallicRoughness"
            fields.numbers(pbr, where, "baseColorFactor", length=4, minimum=0, maximum=1)
            fields.number(pbr, where, "metallicFactor", minimum=0, maximum=1)
            fields.number(pbr, where, "roughnessFactor", minimum=0, maximum=1)
            _texture_info(fields, pbr, where, "baseColorTexture")
            _texture_info(fields, pbr, where, "metallicRoughnessTexture")
        normal = _texture_info(fields, material, ptr, "normalTexture")
        if normal is not None:
            fields.number(normal, f"{ptr}/normalTexture", "scale")
        occlusion = _texture_info(fields, material, ptr, "occlusionTexture")
        if occlusion is not None:
            fields.number(occlusion, f"{ptr}/occlusionTexture", "strength", minimum=0, maximum=1)
        _texture_info(fields, material, ptr, "emissiveTexture")
        fields.numbers(material, ptr, "emissiveFactor", length=3, minimum=0, maximum=1)
        fields.enum(material, ptr, "alphaMode", ALPHA_MODES)
        fields.number(material, ptr, "alphaCutoff", minimum=0)
        fields.boolean(material, ptr, "doubleSided")


def _texture_info(fields, owner, ptr, key):
    info = fields.object(owner, ptr, key)
    if info is not None:
        where = f"{ptr}/{key}"
        fields.index(info, where, "index", "textures", required=True)
        fields.integer(info, where, "texCoord", minimum=0)
        check_extension_objects(fields, info, where, "textureInfo")
    return info


def check_cameras(fields) -> None:
    for _, camera, ptr in fields.objects(fields.root, "", "cameras"):
        kind = fields.enum(camera, ptr, "type", CAMERA_TYPES, required=True)
        params = fields.object(camera, ptr, kind, required=True)
        where = f"{ptr}/{kind}"
        if kind == "perspective":
            fields.number(params, where, "aspectRatio", above=0)
            fields.number(params, where, "yfov", required=True, above=0)
            near = fields.number(params, where, "znear", required=True, above=0)
            far = fields.number(params, where, "zfar")
        else:
            for key in ("xmag", "ymag"):
                if fields.number(params, where, key, required=True) == 0:
                    raise fields.error(f"{where}/{key}", "must not be zero")
            near = fields.number(params, where, "znear", required=True, minimum=0)
            far = fields.number(params, where, "zfar", required=True)
        if far is not None and far <= near:
            raise fields.error(f"{where}/zfar", f"must be greater than znear ({near}), not {far}")
