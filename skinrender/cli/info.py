"""``skinrender info``: what a model holds."""

from __future__ import annotations

import click

from .. import stopping
from .main import main
from .options import load, model_option, motion_loader, motion_options


@main.command()
@model_option
@motion_options
def info(model_name, motion, motion_clip, map_path, no_foot_lock):
    """Describe a model: its mesh parts, skins, joints, poses, clips, materials, bounds;
    with --motion, how that file's joints pair with the model's."""
    from ..api.motion import check_motion_options, resolve_motion
    from ..formats._text import printable
    from ..loading import resolve_model

    check_motion_options(motion, motion_clip, map_path, None, not no_foot_lock)
    model = load(model_name)
    lines = describe(model, str(resolve_model(model_name)))
    if motion is not None:
        from ..retarget import describe as describe_match
        from ..retarget.footlock import describe_feet

        resolved = resolve_motion(model, motion, motion_clip, map_path, motion_loader(),
                                  foot_lock=not no_foot_lock)
        lines += describe_match(resolved.match) + describe_feet(resolved.clip)
    stopping.check()        # nothing printed after a stop (the loading may have held it)
    for line in lines:      # names from a stranger's file: each line stays one line
        click.echo(printable(line))


def describe(model, where: str) -> list[str]:
    """The lines ``info`` prints."""
    import numpy as np

    if model.kind == "bvh":
        return describe_bvh(model, where)
    if model.kind == "amass":
        return [f"model     {model.name} ({where}, AMASS motion)", *model.info["motion"],
                *clip_lines(model)]

    from ..api.mesh import posed_mesh, still_options
    from ..errors import SkinrenderError

    if model.parts:
        rest = posed_mesh(model, still_options())
        vertices, faces = rest.vertices, rest.faces
    elif not model.skins:
        raise SkinrenderError(model.nothing_to_draw())
    else:       # a skeleton and clips, nothing to draw
        vertices, faces = np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64)
    used = np.unique(faces)
    kind = {"gltf": "glTF 2.0", "smpl": "body model"}.get(model.kind, "model folder")
    if "body" in model.annotations:
        kind = "a person: MakeHuman's body shaped by Anny's phenotypes"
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
    lines += clip_lines(model)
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


def clip_lines(model) -> list[str]:
    lines = [f"clips     {len(model.clips)}"]
    for i, clip in enumerate(model.clips):
        lines.append(f"  {i:3d} {clip.name or '(unnamed)'}: {clip.duration:.4g} s, "
                     f"{len(clip.channels)} channels, {', '.join(clip.interpolations) or '-'}")
    return lines


def part_line(model, part) -> str:
    skin = "rigid" if part.skin is None else f"skin {part.skin}"
    morph = f", {part.morph_target_count} morph targets" if part.morph_target_count else ""
    if part.morph_names:
        morph += f" ({', '.join(part.morph_names)})"
    return (f"{part.name or '(unnamed)'} {part.source}: {len(part.vertices)} vertices, "
            f"{len(part.faces)} triangles, {' '.join(part.attributes) or '-'}, material "
            f"{part.material.name or '(default)'!r}, {skin}{morph}")


def describe_bvh(model, where: str) -> list[str]:
    """What ``info`` prints for a BVH file: its joints with their channels, the motion's
    frames, frame time and duration, the bones drawn, and the extent of the joints over
    every frame."""
    names, parents = model.skeleton.names, model.skeleton.parents
    part = model.parts[0]
    roots = int((parents < 0).sum())
    sites = len(model.end_sites)
    lines = [f"model     {model.name} ({where}, BVH motion capture)",
             f"joints    {len(names)} ({roots} root{'s' * (roots != 1)}), {sites} End "
             f"Site{'s' * (sites != 1)}"]
    width = max((len(n) for n in names), default=0)
    channels = model.info.get("channels", ())
    for j, (name, parent) in enumerate(zip(names, parents)):
        parent_name = "-" if parent < 0 else names[parent]
        listed = channels[j] if j < len(channels) else ""
        lines.append(f"  {j:3d} {name:<{width}}  parent {parent_name:<{width}}  "
                     f"{listed or '(no channels)'}")
    lines.append(f"channels  {sum(len(c.split()) for c in channels)} a frame")
    lines += list(model.info.get("motion", ()))
    lines.append(f"clips     {len(model.clips)}")
    for i, clip in enumerate(model.clips):
        lines.append(f"  {i:3d} {clip.name or '(unnamed)'}: {clip.duration:.6g} s, "
                     f"{len(clip.channels)} channels, {', '.join(clip.interpolations) or '-'}")
    lo, hi, frames = joint_extent(model)
    lines.append("extent    min ({:.6g}, {:.6g}, {:.6g})  max ({:.6g}, {:.6g}, {:.6g})"
                 .format(*lo, *hi) + f" (every joint over {frames} frame{'s' * (frames != 1)})")
    lines.append(f"size      {hi[0] - lo[0]:.6g} x {hi[1] - lo[1]:.6g} x {hi[2] - lo[2]:.6g}")
    lines.append(f"drawn     bones: {len(part.vertices)} vertices, {len(part.faces)} triangles")
    return lines


def joint_extent(model, chunk: int = 1024):
    """The bounding box of every joint over every key of the first clip (the rest pose
    without one): (3,) min, (3,) max, and the number of frames."""
    import numpy as np

    from ..animation import LocalPose
    from ..rig import local_transforms, world_transforms

    skeleton = model.skeleton
    times = np.unique(np.concatenate([c.times for c in model.clips[0].channels])) \
        if model.clips and model.clips[0].channels else None
    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    batches = [None] if times is None else np.array_split(times, -(-len(times) // chunk))
    for batch in batches:
        pose = LocalPose.rest(skeleton) if batch is None else model.clips[0].sample(skeleton, batch)
        points = world_transforms(skeleton, local_transforms(skeleton, pose))[..., :3, 3]
        lo = np.minimum(lo, points.reshape(-1, 3).min(axis=0))
        hi = np.maximum(hi, points.reshape(-1, 3).max(axis=0))
    return lo, hi, 1 if times is None else len(times)
