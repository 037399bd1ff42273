"""``skinrender info``: what a model holds."""

from __future__ import annotations

import click

from .. import stopping
from .main import main
from .options import load, model_option


@main.command()
@model_option
def info(model_name):
    """Describe a model: its mesh parts, skins, joints, poses, clips, materials, bounds."""
    from ..loading import resolve_model

    model = load(model_name)
    stopping.check()        # nothing printed after a stop (the loading may have held it)
    for line in describe(model, str(resolve_model(model_name))):
        click.echo(line)


def describe(model, where: str) -> list[str]:
    """The lines ``info`` prints."""
    import numpy as np

    from ..errors import SkinrenderError
    from ..looks import View
    from ..pipeline import bind_pose_shot, posed_mesh

    if model.parts:
        vertices, faces, _, _ = posed_mesh(bind_pose_shot(model, View((1, 1))))
    elif not model.skins:
        raise SkinrenderError(model.nothing_to_draw())
    else:       # an animation-only glTF: a skeleton and clips
        vertices, faces = np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64)
    used = np.unique(faces)
    kind = "glTF 2.0" if model.kind == "gltf" else "model folder"
    lines = [f"model     {model.name} ({where}, {kind})",
             f"vertices  {len(vertices)} ({len(used)} used by faces)",
             f"faces     {len(faces)} triangles"]
    if model.kind == "gltf" or len(model.parts) > 1:
        lines.append(f"parts     {len(model.parts)} (drawn primitives, in draw order)")
        lines += [f"  {i:3d} {part_line(model, part)}" for i, part in enumerate(model.parts)]
        lines.append(f"skins     {len(model.skins)}")
        for i, skin in enumerate(model.skins):
            names = ", ".join(model.skeleton.names[n] for n in skin.joints)
            lines.append(f"  {i:3d} {skin.name or '(unnamed)'}: {len(skin.joints)} joints: "
                         f"{names}")
    skinned = [p for p in model.parts if p.skin is not None]
    influences = max(((p.weights > 0).sum(axis=1).max() for p in skinned), default=0)
    roots = int((model.joint_parents < 0).sum())
    lines.append(f"joints    {model.joint_count} ({roots} roots), up to {int(influences)} "
                 "influences per vertex")
    lines.append(f"poses     {model.pose_count}" + (" (1 is the rest pose)" if model.pose_count
                                                    else " (no key poses: walk needs them)"))
    lines.append(f"clips     {len(model.clips)}")
    for i, clip in enumerate(model.clips):
        lines.append(f"  {i:3d} {clip.name or '(unnamed)'}: {clip.duration:.4g} s, "
                     f"{len(clip.channels)} channels, {', '.join(clip.interpolations) or '-'}")
    for key, values in model.info.items():
        lines.append(f"{key:<9} {len(values)}")
        lines += [f"  {i:3d} {text}" for i, text in enumerate(values)]
    if len(vertices):
        lo, hi = vertices.min(axis=0), vertices.max(axis=0)
        lines.append("bounds    min ({:.4g}, {:.4g}, {:.4g})  max ({:.4g}, {:.4g}, {:.4g})"
                     .format(*lo, *hi))
        lines.append(f"size      {hi[0] - lo[0]:.4g} x {hi[1] - lo[1]:.4g} x "
                     f"{hi[2] - lo[2]:.4g}")
    else:
        lines.append("bounds    - (no mesh: nothing to draw)")
    lines.append("skeleton")
    names, parents = model.joint_names, model.joint_parents
    for j, (name, parent) in enumerate(zip(names, parents)):
        parent_name = "-" if parent < 0 else names[parent]
        lines.append(f"  {j:3d} {name:<16} parent {parent_name}")
    return lines


def part_line(model, part) -> str:
    skin = "rigid" if part.skin is None else f"skin {part.skin}"
    morph = f", {part.morph_target_count} morph targets" if part.morph_target_count else ""
    return (f"{part.name or '(unnamed)'} {part.source}: {len(part.vertices)} vertices, "
            f"{len(part.faces)} triangles, {' '.join(part.attributes) or '-'}, material "
            f"{part.material.name or '(default)'!r}, {skin}{morph}")
