"""Validation of animations: channels, samplers and the shapes of their accessors.

Rules (glTF 2.0, 3.11): a sampler's input is SCALAR of FLOAT (at least 2 keyframes for
CUBICSPLINE); its output has the type and format the channel's path needs (usage.py); the
output has one element per keyframe (three for CUBICSPLINE: in-tangent, value,
out-tangent), times the number of morph targets for ``weights``; a ``weights`` channel
targets a node whose mesh has morph targets; no two channels of one animation target the
same node and path. The keyframe times' order needs the data and is not checked here.
"""

from __future__ import annotations

from .extensions import ANIMATION_POINTER
from .layout import FLOAT
from .usage import ANIMATION_OUTPUTS, require

INTERPOLATIONS = ("LINEAR", "STEP", "CUBICSPLINE")


def check_animations(fields) -> None:
    paths = tuple(ANIMATION_OUTPUTS)
    if ANIMATION_POINTER in fields.root.get("extensionsUsed", ()):
        paths += ("pointer",)
    for _, animation, ptr in fields.objects(fields.root, "", "animations"):
        samplers = fields.objects(animation, ptr, "samplers", required=True, min_items=1)
        for s, sampler, where in samplers:
            _check_sampler(fields, sampler, where)
        targeted = {}
        for c, channel, where in fields.objects(animation, ptr, "channels", required=True,
                                                min_items=1):
            s = fields.index(channel, where, "sampler", "sampler",
                             within=(samplers, "animation"), required=True)
            target = fields.object(channel, where, "target", required=True)
            node = fields.index(target, f"{where}/target", "node", "nodes")
            path = fields.enum(target, f"{where}/target", "path", paths, required=True)
            if node is None:  # animates something an extension names; the loader skips it
                continue
            if (node, path) in targeted:
                raise fields.error(f"{where}/target", f"node {node} {path} is already "
                                   f"animated by {ptr}/channels/{targeted[node, path]}")
            targeted[node, path] = c
            if path in ANIMATION_OUTPUTS:
                _check_output(fields, samplers[s][1], f"{ptr}/samplers/{s}", where, node, path)


def _check_sampler(fields, sampler, ptr) -> None:
    inp = fields.index(sampler, ptr, "input", "accessors", required=True)
    fields.index(sampler, ptr, "output", "accessors", required=True)
    mode = fields.enum(sampler, ptr, "interpolation", INTERPOLATIONS) or "LINEAR"
    acc = require(fields, inp, f"{ptr}/input", "an animation input", ("SCALAR",),
                  {(FLOAT, False)})
    if mode == "CUBICSPLINE" and acc["count"] < 2:
        raise fields.error(f"{ptr}/input", f"accessor {inp} has {acc['count']} keyframe; "
                           "CUBICSPLINE needs at least 2")


def _check_output(fields, sampler, sampler_ptr, channel_ptr, node, path) -> None:
    """The sampler's output fits a channel animating ``path`` of ``node``."""
    output = sampler["output"]
    where = f"{sampler_ptr}/output"
    acc = require(fields, output, where, f"the output for {path} (used by {channel_ptr})",
                  *ANIMATION_OUTPUTS[path])
    per_key = 1
    if path == "weights":
        mesh = fields.root["nodes"][node].get("mesh")
        targets = 0 if mesh is None else len(
            fields.root["meshes"][mesh]["primitives"][0].get("targets", ()))
        if targets == 0:
            raise fields.error(f"{channel_ptr}/target", f"animates the morph weights of node "
                               f"{node}, which has no mesh with morph targets")
        per_key = targets
    if sampler.get("interpolation", "LINEAR") == "CUBICSPLINE":
        per_key *= 3
    keys = fields.root["accessors"][sampler["input"]]["count"]
    if acc["count"] != keys * per_key:
        raise fields.error(where, f"accessor {output} has {acc['count']} elements; {keys} "
                           f"keyframes of {path} ({sampler.get('interpolation', 'LINEAR')}) "
                           f"need {keys * per_key}")
