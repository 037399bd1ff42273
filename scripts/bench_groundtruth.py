"""The ground truth's rows of `make bench`: per frame at 800x600, for the ogre's walk and
the Fox's Run under an orbit (when the corpus is there), what the triangle pass, the
surface sampling, the two flows, the normals and the parts cost, each with writing its
file to disk, against a PNG frame: the whole PNG run of the same shot (as the command
writes it: posing, rendering, encoding, files) divided by its frames, as the README's
"PNG walk, plain" row. Also runs alone:

    python scripts/bench_groundtruth.py [--frames 30]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
import skinrender  # noqa: E402,F401  (one BLAS thread before numpy loads)

from bench_common import SIZE, machine  # noqa: E402

FOX = ROOT.parent / "shared" / "corpus" / "gltf" / "Fox.glb"


def shots(frames: int) -> dict:
    """The shots timed: the ogre's walk, the Fox's Run under an orbit."""
    from skinrender.loading import load_model
    from skinrender.looks import View
    from skinrender.pipeline import play_shot, walk_shot

    out = {}
    ogre = ROOT / "assets" / "ogre"
    if (ogre / "mesh.obj").exists():
        model = load_model(ogre)
        out["ogre"] = (model, walk_shot(model, frames, 1.0, View(SIZE)))
    if FOX.exists():
        model = load_model(FOX)
        out["fox"] = (model, play_shot(model, model.clip("Run"), View(SIZE, orbit=True)))
    return out


def png_frame_ms(shot, frames: int, repeat: int = 2) -> float:
    """Wall ms per frame of the PNG run of ``shot`` (the best of ``repeat``)."""
    import tempfile

    from skinrender.cli.render import write_animation

    best = float("inf")
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(repeat):
            start = time.perf_counter()
            write_animation(shot, Path(tmp) / f"run{i}", 30, quiet=True)
            best = min(best, (time.perf_counter() - start) * 1e3 / frames)
    return best


def frame_costs(model, shot, frames: int) -> dict:
    """Median ms per frame of each stage, in one loop (stages one after another), and
    the PNG frame they are compared with."""
    import tempfile
    import numpy as np
    from PIL import Image

    from skinrender.groundtruth.flow import PoseWindow, flow_image
    from skinrender.groundtruth.normals import normals_image
    from skinrender.groundtruth.parts import default_parts, write_labels
    from skinrender.groundtruth.surface import SurfaceTable, sample_surface
    from skinrender.looks import make_renderer
    from skinrender.posing import Poser

    poser = Poser(model)
    camera = shot.framed_camera(poser)
    window = PoseWindow(poser, shot.clip, shot.timeline)
    labels = default_parts(model)
    folder = Path(tempfile.mkdtemp())
    stages = {name: [] for name in ("posing", "render", "png", "triangles", "sampling",
                                    "flow", "flow_files", "normals", "normals_file",
                                    "parts", "parts_file")}
    covered = []

    def save_npy(array, name):
        with open(folder / name, "wb") as f:
            np.save(f, array)

    with make_renderer(model, shot.view) as renderer:
        table = SurfaceTable.of(renderer.parts, model)
        for k in range(frames):
            times = [time.perf_counter()]
            posed = window.posed(k)
            following = window.posed(k + 1)     # posed again next frame: from the window
            times.append(time.perf_counter())
            pose = window.camera(camera, k)
            renderer.set_camera(pose)
            image = renderer.render(posed)
            times.append(time.perf_counter())
            Image.fromarray(image).save(folder / "frame.png", format="PNG", compress_level=1)
            times.append(time.perf_counter())
            ids = renderer.triangles()
            times.append(time.perf_counter())
            samples = sample_surface(ids, table, posed, pose)
            times.append(time.perf_counter())
            forward = flow_image(samples, following, window.camera(camera, k + 1))
            backward = flow_image(samples, window.posed(k - 1), window.camera(camera, k - 1))
            times.append(time.perf_counter())
            save_npy(forward, "forward.npy")
            save_npy(backward, "backward.npy")
            times.append(time.perf_counter())
            normals = normals_image(samples, table, posed)
            times.append(time.perf_counter())
            save_npy(normals, "normals.npy")
            times.append(time.perf_counter())
            parts = labels.image(samples)
            times.append(time.perf_counter())
            write_labels(folder / "parts.png", parts)
            times.append(time.perf_counter())
            for name, seconds in zip(stages, np.diff(times)):
                stages[name].append(seconds)
            covered.append(len(samples.pixels))
    ms = {name: float(np.median(values[1:])) * 1e3 for name, values in stages.items()}
    for file in folder.iterdir():
        file.unlink()
    folder.rmdir()
    png = png_frame_ms(shot, frames)
    shared = ms["triangles"] + ms["sampling"]
    added = {"flow": shared + ms["flow"] + ms["flow_files"],
             "normals": shared + ms["normals"] + ms["normals_file"],
             "parts": shared + ms["parts"] + ms["parts_file"]}
    added["all three"] = shared + sum(ms[k] for k in ("flow", "flow_files", "normals",
                                                       "normals_file", "parts", "parts_file"))
    return {"ms": ms, "png_frame_ms": png, "added_ms": added,
            "added_share": {k: v / png for k, v in added.items()},
            "covered_pixels": int(np.median(covered)), "triangles": int(len(table.faces))}


def numbers(frames: int = 30) -> dict:
    out = {name: frame_costs(model, shot, frames) for name, (model, shot) in shots(frames).items()}
    if "ogre" in out:
        out["ogre"]["memory"] = memory(ROOT / "assets" / "ogre")
    return out


def loop(model: str, frames: int, out: str) -> None:
    """A child's run: every frame of a walk with its flow, normals and parts, written."""
    from skinrender.groundtruth.files import GroundTruth
    from skinrender.groundtruth.flow import PoseWindow
    from skinrender.groundtruth.parts import default_parts
    from skinrender.loading import load_model
    from skinrender.looks import View, make_renderer
    from skinrender.pipeline import walk_shot
    from skinrender.posing import Poser

    model = load_model(model)
    shot = walk_shot(model, frames, 1.0, View((400, 300)))
    poser = Poser(model)
    camera = shot.framed_camera(poser)
    window = PoseWindow(poser, shot.clip, shot.timeline)
    with make_renderer(model, shot.view) as renderer:
        truth = GroundTruth(model, renderer, flow=True, normals=True,
                            parts=default_parts(model))
        for k in range(frames):
            pose = window.camera(camera, k)
            renderer.set_camera(pose)
            renderer.render(window.posed(k))
            truth.compute(window.posed(k), pose,
                          (window.posed(k - 1), window.camera(camera, k - 1)),
                          (window.posed(k + 1), window.camera(camera, k + 1))).write(
                f"{out}/frame_{k % 4}")


def memory(folder: Path) -> dict:
    """Peak RSS (MB) of 20- and 100-frame runs of :func:`loop` at 400x300."""
    import tempfile

    from bench_common import timed_process

    rss = {}
    with tempfile.TemporaryDirectory() as tmp:
        for frames in (20, 100):
            rss[frames] = timed_process([sys.executable, __file__, "--loop", str(folder),
                                         str(frames), tmp])[1] / 1024
    return {"peak_rss_20_mb": rss[20], "peak_rss_100_mb": rss[100]}


def table(results: dict) -> str:
    names = list(results)
    rows = [("triangles / covered pixels", lambda r: f"{r['triangles']} / {r['covered_pixels']}"),
            ("PNG frame (the PNG run / frames), ms", lambda r: f"{r['png_frame_ms']:.1f}")]
    for stage, label in (("posing", "posing one frame (a neighbour, if not kept)"),
                         ("render", "upload + render + readback"), ("png", "PNG file"),
                         ("triangles", "triangle pass"), ("sampling", "surface sampling"),
                         ("flow", "flow, forward + backward"), ("flow_files", "flow .npy x2"),
                         ("normals", "normals"), ("normals_file", "normals .npy"),
                         ("parts", "parts"), ("parts_file", "parts .png")):
        rows.append((f"{label}, ms", lambda r, s=stage: f"{r['ms'][s]:.2f}"))
    for what in ("flow", "normals", "parts", "all three"):
        rows.append((f"--{what} adds, ms (share of a PNG frame)" if what != "all three" else
                     "all three add, ms (share)",
                     lambda r, w=what: f"{r['added_ms'][w]:.1f} "
                                       f"({100 * r['added_share'][w]:.0f} %)"))
    lines = ["| ground truth, 800x600 | " + " | ".join(names) + " |",
             "|---|" + "---|" * len(names)]
    lines += [f"| {label} | " + " | ".join(cell(results[n]) for n in names) + " |"
              for label, cell in rows]
    if "memory" in results.get("ogre", {}):
        m = results["ogre"]["memory"]
        lines.append(f"\nOgre walk at 400x300 with flow, normals and parts written: peak RSS "
                     f"{m['peak_rss_20_mb']:.0f} MB for 20 frames, {m['peak_rss_100_mb']:.0f} MB "
                     "for 100.")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=30)
    parser.add_argument("--loop", nargs=3, metavar=("MODEL", "FRAMES", "OUT"),
                        help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.loop:
        loop(args.loop[0], int(args.loop[1]), args.loop[2])
        return
    print(table(numbers(args.frames)))
    print(f"\nMachine: {machine()}.")


if __name__ == "__main__":
    main()
