"""``skinrender scene``: several characters in one shot, from a scene file or a crowd drawn
from a seed, to every output ``play`` writes."""

from __future__ import annotations

import sys

import click

from .main import main
from .options import FrameRate
from .outputs import crf_option, frame_options
from .render import API_NAMES, parts_and_out, parts_value
from .options import weights_and_out, weights_value


@main.command()
@click.argument("scene_file", metavar="SCENE.json", required=False)
@click.option("--fps", type=FrameRate(), default=None,
              help="Frames per second (default: the scene file's, else 30).")
@crf_option
@click.option("--frames", type=click.IntRange(min=1), default=None,
              help="Sample this many frames evenly over the scene's duration instead.")
@click.option("--instances", is_flag=True,
              help="Write frame_0000_instances.png beside each frame: 16-bit, 0 where no "
                   "character is, else 1 + the character's index (needs PNG frames).")
@click.option("--amodal", is_flag=True,
              help="Write frame_0000_amodal_K.png beside each frame: character K's whole "
                   "silhouette as if nothing covered it, and each character's visible "
                   "fraction in the annotations (needs PNG frames).")
@click.option("--crowd", type=click.IntRange(1, 1000), default=None, metavar="N",
              help="Draw N characters from --models and --motions with --seed, placed so "
                   "that their footprints never meet.")
@click.option("--models", default=None, metavar="DIR_OR_LIST",
              help="The crowd's models: a folder of them, or a comma-separated list of "
                   "models (human, a bundled name, a file, a folder of models).")
@click.option("--motions", default=None, metavar="DIR",
              help="The crowd's motions: a folder of .bvh, .glb or .gltf files.")
@click.option("--write-scene", "write_scene", default=None, metavar="SCENE.json",
              help="Save the scene as drawn (a crowd's characters, placed) as a scene "
                   "file that renders the same bytes.")
@frame_options
def scene(scene_file, out, crowd, models, motions, write_scene, **values):
    """Render a scene (SCENE.json, or a --crowd) to OUT: a looping .gif, an .mp4 or .webm
    video, a folder of PNGs, or scene_%03d.png."""
    from ..api.scene_command import scene_job
    from ..api.write import write_target
    from .options import LOADER, WRITES

    if out is None and crowd is not None:       # `scene --crowd N ... OUT`
        scene_file, out = None, scene_file
    values["weights_joint"], out = weights_and_out(values.get("weights_joint"), out)
    values["parts_map"], out = parts_and_out(values.get("parts_map"), out)
    if scene_file is None and crowd is None:
        raise click.UsageError("give a SCENE.json, or a --crowd N with --models")
    if crowd is not None and models is None:
        raise click.BadParameter("a crowd needs --models", param_hint="'--crowd'")
    if crowd is None and (models is not None or motions is not None):
        raise click.BadParameter("apply to a --crowd", param_hint="'--models'")
    quiet = values.pop("quiet")
    names = {API_NAMES.get(name, name): value for name, value in values.items()}
    names["weights"] = weights_value(names.pop("weights_joint"))
    names["parts"] = parts_value(names.pop("parts_map"))
    job = scene_job(scene_file, out, crowd=crowd, models=models, motions=motions,
                    write_scene=write_scene, **names)
    ctx = click.get_current_context()
    ctx.meta[WRITES] = job.writes           # what a batch line writes, told before loading
    frames, save = job.render(batch_loader(ctx.meta.get(LOADER)))
    target = job.target
    show = not quiet and sys.stderr.isatty()
    with click.progressbar(length=frames.frames, label="rendering", file=sys.stderr,
                           hidden=not show) as bar:
        write_target(frames, target, progress=bar.update)
    if save is not None:
        save()


def batch_loader(hook):
    """A batch's model loader (its check's, or its workers' model cache) for the plain
    model names, ``skinrender.load`` for a model with options (a ``human`` with its
    body); None outside a batch."""
    if hook is None:
        return None
    import inspect

    from ..api.load import load

    def loading(name, **options):
        return load(name, **options) if options else hook(name)

    loading.__signature__ = inspect.signature(load)
    return loading
