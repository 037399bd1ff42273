"""The ground truth's rows of `make bench`: at 800x600, for the ogre's walk and the Fox's
Run under an orbit (when the corpus is there), what --flow, --normals and --parts each add
to a PNG frame, measured as a user meets it: the whole PNG-frames run (posing, rendering,
encoding, files written, as ``skinrender.write(skinrender.render(...), folder)`` does it,
which is what the commands call) with and without the option, per frame; the same frames
only computed (iterated, nothing written), which separates the passes' cost from the
files'; the options of the issue's 25 % budget again in back-to-back pairs with the
plain run (the median share, and the range); what the surface pass itself costs (the GPU
pass and its readback, for each output alone), and what it adds to a frame drawn after
the colour pass or begun before it; where a frame's CPU time goes, by thread; a frame's
PNG written as the frames are and as Pillow writes it; and the peak memory of 20 and 100
frames. Also runs alone:

    python scripts/bench_groundtruth.py [--frames 30] [--models fox]
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
import skinrender  # noqa: E402  (one BLAS thread before numpy loads)

from bench_common import SIZE, machine, timed_process  # noqa: E402

FOX = ROOT.parent / "shared" / "corpus" / "gltf" / "Fox.glb"
OPTIONS = {"plain": {}, "flow": {"flow": True}, "normals": {"normals": True},
           "parts": {"parts": True},
           "all three": {"flow": True, "normals": True, "parts": True},
           # The loaders' formats (issue 26): the 16-bit PNGs that the 25 % budget is for.
           "flow kitti": {"flow": True, "flow_format": "kitti"},
           "normals png16": {"normals": True, "normals_format": "png16"},
           "depth png16": {"depth": True, "depth_format": "png16"}}
LABELS = {"flow kitti": "--flow --flow-format kitti",
          "normals png16": "--normals --normals-format png16",
          "depth png16": "--depth --depth-format png16"}


def shots() -> dict:
    """name -> (Model, the render() options of its shot)."""
    out = {}
    ogre = ROOT / "assets" / "ogre"
    if (ogre / "mesh.obj").exists():
        out["ogre"] = (skinrender.load(ogre), {})
    if FOX.exists():
        out["fox"] = (skinrender.load(FOX), {"clip": "Run", "camera": "orbit"})
    return out


# The runs that only iterate the frames (computed, not written): what the passes cost
# without the files' writing.
COMPUTED = ("plain", "flow", "normals")


def run_ms(model, shot: dict, options: dict, frames: int, folder: Path | None,
           cpu: dict | None = None) -> float:
    """Wall ms per frame of one PNG-frames run into ``folder`` (None: the frames only
    iterated, nothing written); ``cpu``, when given, gets "ms": the process's CPU ms per
    frame, every thread (llvmpipe's, the writing thread's), which other work on the
    machine moves far less than the wall time."""
    start, used = time.perf_counter(), time.process_time()
    render = skinrender.render(model, size=SIZE, frames=frames, **shot, **options)
    if folder is None:
        for _ in render:
            pass
    else:
        skinrender.write(render, folder)
    if cpu is not None:
        cpu["ms"] = (time.process_time() - used) * 1e3 / frames
    return (time.perf_counter() - start) * 1e3 / frames


def added(model, shot: dict, frames: int, repeat: int = 5) -> dict:
    """Best ms per frame of each run of OPTIONS, written and (COMPUTED) only iterated,
    interleaved so that a slower minute of the machine falls on all of them; and each
    option's share of the plain run."""
    runs = [(name, True) for name in OPTIONS] + [(name, False) for name in COMPUTED]
    best = {run: float("inf") for run in runs}
    best_cpu = {name: float("inf") for name in OPTIONS}
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(repeat):
            for name, written in runs:
                folder = Path(tmp) / f"{name}{i}" if written else None
                cpu: dict = {}
                ms = run_ms(model, shot, OPTIONS[name], frames, folder, cpu)
                best[name, written] = min(best[name, written], ms)
                if written:
                    best_cpu[name] = min(best_cpu[name], cpu["ms"])
                if folder is not None:
                    # Gone before the next run, as a dataset is moved or read and deleted:
                    # kept, the runs' files would pile up gigabytes of page cache, and each
                    # run would write into memory the machine has not touched yet (on a
                    # virtual machine, each new page costs the host's allocation).
                    shutil.rmtree(folder)

    def shares(written):
        plain = best["plain", written]
        return {name: (ms - plain) / plain for (name, w), ms in best.items()
                if w == written and name != "plain"}

    return {"frame_ms": {name: ms for (name, w), ms in best.items() if w},
            "added_share": shares(True),
            "cpu_ms": best_cpu,
            "cpu_share": {name: (ms - best_cpu["plain"]) / best_cpu["plain"]
                          for name, ms in best_cpu.items() if name != "plain"},
            "computed_ms": {name: ms for (name, w), ms in best.items() if not w},
            "computed_share": shares(False)}


# The options the 25 % budget is for, measured again in back-to-back pairs.
BUDGET = ("flow kitti", "normals png16")


def paired(model, shot: dict, frames: int, pairs: int = 7) -> dict:
    """Each BUDGET option's share of the plain run, in ``pairs`` pairs of runs made one
    right after the other (which runs first alternates): a slower minute of the machine
    falls on both runs of a pair, where the best-of runs of :func:`added` can pair a
    quiet plain run with a loaded one. Returns option -> {"wall": sorted shares, "cpu":
    sorted shares}."""
    shares = {name: {"wall": [], "cpu": []} for name in BUDGET}
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(pairs):
            for name in BUDGET:
                order = ("plain", name) if i % 2 == 0 else (name, "plain")
                wall, cpu = {}, {}
                for run in order:
                    folder = Path(tmp) / f"{run}{i}"
                    used: dict = {}
                    wall[run] = run_ms(model, shot, OPTIONS[run], frames, folder, used)
                    cpu[run] = used["ms"]
                    shutil.rmtree(folder)
                shares[name]["wall"].append(wall[name] / wall["plain"] - 1)
                shares[name]["cpu"].append(cpu[name] / cpu["plain"] - 1)
    return {name: {k: sorted(v) for k, v in got.items()} for name, got in shares.items()}


def shot_window(model, shot: dict, frames: int):
    """The shot built as the frame loop builds it: (Shot, its framed camera, a PoseWindow
    over its frames)."""
    from skinrender.groundtruth.flow import PoseWindow
    from skinrender.looks import View
    from skinrender.posing import Poser
    from skinrender.scene.single import play_shot, walk_shot

    view = View(SIZE, orbit=shot.get("camera") == "orbit")
    built = (play_shot(model, model.clip(shot["clip"]), view) if "clip" in shot
             else walk_shot(model, frames, 1.0, view))
    poser = Poser(model)
    return built, built.framed_camera(poser), PoseWindow(poser, built.clip, built.timeline)


def surface_pass_ms(model, shot: dict, frames: int) -> dict:
    """Median ms of the surface pass alone on the shot's frames (draw + readback), for
    the flow, the normals and the triangles (the parts) each asked alone."""
    import numpy as np

    from skinrender.looks import make_renderer

    built, camera, window = shot_window(model, shot, frames)
    asks = {"flow": {}, "normals": {"normals": True}, "triangles": {"triangles": True}}
    times = {name: [] for name in asks}
    with make_renderer(model, built.view) as renderer:
        for k in range(frames):
            renderer.set_camera(window.camera(camera, k))
            posed = window.posed(k)
            renderer.render(posed)
            for name, ask in asks.items():
                neighbours = ((window.posed(k - 1), window.camera(camera, k - 1)),
                              (window.posed(k + 1), window.camera(camera, k + 1))) \
                    if name == "flow" else (None, None)
                start = time.perf_counter()
                renderer.surface(posed, *neighbours, **ask)
                times[name].append(time.perf_counter() - start)
    return {name: float(np.median(values[1:])) * 1e3 for name, values in times.items()}


def early_pass_ms(model, shot: dict, frames: int = 24, repeat: int = 6) -> dict:
    """What the flow's surface pass adds to a frame (best of ``repeat`` loops of
    ``frames`` frames, upload, draw and readback, less the same loop without the pass),
    drawn after the colour pass ("after") and, as the frame loop draws it, between the
    upload and the colour pass, read after it ("before")."""
    from skinrender.looks import make_renderer

    built, camera, window = shot_window(model, shot, frames)
    best = {"plain": float("inf"), "after": float("inf"), "before": float("inf")}
    with make_renderer(model, built.view) as renderer:
        for _ in range(repeat):
            for mode in best:
                start = time.perf_counter()
                for k in range(frames):
                    renderer.set_camera(window.camera(camera, k))
                    posed = window.posed(k)
                    around = [(window.posed(j), window.camera(camera, j)) for j in (k - 1, k + 1)]
                    if mode == "after":
                        renderer.render(posed)
                        renderer.surface(posed, *around, covered=True)
                    elif mode == "before":
                        started = []
                        renderer.render(posed, lambda: started.append(
                            renderer.surface_start(posed, *around, covered=True)))
                        renderer.surface_finish(started[0])
                    else:
                        renderer.render(posed)
                best[mode] = min(best[mode], (time.perf_counter() - start) * 1e3 / frames)
    return {mode: best[mode] - best["plain"] for mode in ("after", "before")}


def thread_cpu_ms(model, shot: dict, frames: int, repeat: int = 5) -> dict:
    """Where a written frame's CPU time goes, plain and with the KITTI flow: median ms a
    frame of the whole process, of the main thread (posing, the passes' Python and
    OpenGL calls, waiting excluded), of the writing thread (its encoding and writing) and
    the rest (llvmpipe's rasterizing threads)."""
    import numpy as np

    from skinrender.output import sequence

    spent: list = []
    staged = sequence.write_staged

    def timed(job):
        start = time.thread_time()
        staged(job)
        spent.append(time.thread_time() - start)

    sequence.write_staged = timed
    runs = {"plain": [], "flow kitti": []}
    try:
        with tempfile.TemporaryDirectory() as tmp:
            for i in range(repeat):
                for name in runs:
                    spent.clear()
                    folder = Path(tmp) / f"{name}{i}"
                    process, main = time.process_time(), time.thread_time()
                    skinrender.write(skinrender.render(model, size=SIZE, frames=frames, **shot,
                                                       **OPTIONS[name]), folder)
                    total = (time.process_time() - process) * 1e3 / frames
                    main = (time.thread_time() - main) * 1e3 / frames
                    writer = sum(spent) * 1e3 / frames
                    runs[name].append((total, main, writer, total - main - writer))
                    shutil.rmtree(folder)
    finally:
        sequence.write_staged = staged
    return {name: dict(zip(("all", "main", "writer", "rest"), np.median(values, axis=0)))
            for name, values in runs.items()}


def array_write_ms(files: int = 60) -> float:
    """Median ms to write one frame's forward flow array at 800x600 (3.84 MB) as the
    dataset writer does, alone (no rendering beside it), into ``files`` new files."""
    import numpy as np

    from skinrender.output.dataset import save_npy

    flow = np.random.default_rng(0).random((SIZE[1], SIZE[0], 2), dtype=np.float32)
    times = []
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(files):
            start = time.perf_counter()
            save_npy(Path(tmp) / f"{i}.npy", flow)
            times.append(time.perf_counter() - start)
    return float(np.median(times)) * 1e3


def kitti_write_ms(model, shot: dict, files: int = 30) -> dict:
    """Median ms (wall, and the thread's CPU) to encode and write one of the shot's
    forward flows as a KITTI PNG, alone, and its size in kB."""
    import numpy as np

    from skinrender.output.flowfiles import save_kitti

    frames = list(skinrender.render(model, size=SIZE, frames=4, flow=True,
                                    flow_format="kitti", **shot))
    wall, cpu, size = [], [], 0
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(files):
            frame = frames[i % len(frames)]
            path = Path(tmp) / f"{i}.png"
            start, thread = time.perf_counter(), time.thread_time()
            save_kitti(path, frame.flow_forward, frame.covered)
            wall.append(time.perf_counter() - start)
            cpu.append(time.thread_time() - thread)
            size = max(size, path.stat().st_size)
    return {"ms": float(np.median(wall)) * 1e3, "cpu_ms": float(np.median(cpu)) * 1e3,
            "kb": size / 1024}


def png_write_ms(model, shot: dict, files: int = 30) -> dict:
    """Median CPU ms to encode and write one of the shot's 800x600 frames as PNG, as the
    frames are written (``save_png``) and as Pillow writes it at zlib's level 1 (what
    skinrender used before), and the files' sizes in kB."""
    import io

    import numpy as np
    from PIL import Image

    from skinrender.output.png import save_png

    images = [f.image for f in skinrender.render(model, size=SIZE, frames=4, **shot)]

    def pillow(path, image):
        Image.fromarray(image).save(path, format="PNG", compress_level=1)

    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name, save in (("skinrender", save_png), ("pillow", pillow)):
            cpu, size = [], 0
            for i in range(files):
                path = Path(tmp) / f"{name}{i}.png"
                thread = time.thread_time()
                save(path, images[i % len(images)])
                cpu.append(time.thread_time() - thread)
                size = max(size, path.stat().st_size)
            out[name] = {"cpu_ms": float(np.median(cpu)) * 1e3, "kb": size / 1024}
    return out


def numbers(frames: int = 30, models=None) -> dict:
    out = {}
    write = array_write_ms()
    for name, (model, shot) in shots().items():
        if models is not None and name not in models:
            continue
        out[name] = added(model, shot, frames)
        out[name]["paired"] = paired(model, shot, frames)
        out[name]["surface_pass_ms"] = surface_pass_ms(model, shot, frames)
        out[name]["early_pass_ms"] = early_pass_ms(model, shot)
        out[name]["thread_cpu_ms"] = thread_cpu_ms(model, shot, frames)
        out[name]["array_write_ms"] = write
        out[name]["kitti_write"] = kitti_write_ms(model, shot)
        out[name]["png_write"] = png_write_ms(model, shot)
    if "ogre" in out and models is None:
        out["ogre"]["memory"] = memory(ROOT / "assets" / "ogre")
    return out


def loop(model: str, frames: int, out: str) -> None:
    """A child's run: a walk at 400x300 with its flow, normals and parts, written."""
    skinrender.write(skinrender.render(model, size=(400, 300), frames=frames, flow=True,
                                       normals=True, parts=True), out)


def memory(folder: Path) -> dict:
    """Peak RSS (MB) of 20- and 100-frame runs of :func:`loop` at 400x300."""
    rss = {}
    with tempfile.TemporaryDirectory() as tmp:
        for frames in (20, 100):
            rss[frames] = timed_process([sys.executable, __file__, "--loop", str(folder),
                                         str(frames), f"{tmp}/run{frames}"])[1] / 1024
    return {"peak_rss_20_mb": rss[20], "peak_rss_100_mb": rss[100]}


def table(results: dict) -> str:
    names = list(results)
    rows = [("PNG frames, plain, ms a frame", lambda r: f"{r['frame_ms']['plain']:.1f}")]
    for what in ("flow", "normals", "parts", "all three", "flow kitti", "normals png16",
                 "depth png16"):
        label = (f"with {LABELS[what]}" if what in LABELS else f"with --{what}"
                 if what != "all three" else "with all three")
        rows.append((f"{label}, ms a frame (added)",
                     lambda r, w=what: f"{r['frame_ms'][w]:.1f} "
                                       f"({100 * r['added_share'][w]:+.0f} %)"))
    rows.append(("PNG frames, plain, CPU ms a frame (all threads)",
                 lambda r: f"{r['cpu_ms']['plain']:.1f}"))
    for what in ("flow", "normals", "flow kitti", "normals png16", "depth png16"):
        label = f"with {LABELS[what]}" if what in LABELS else f"with --{what}"
        rows.append((f"{label}, CPU ms a frame (added)",
                     lambda r, w=what: f"{r['cpu_ms'][w]:.1f} "
                                       f"({100 * r['cpu_share'][w]:+.0f} %)"))
    for what in BUDGET:
        for kind, unit in (("wall", "wall time"), ("cpu", "CPU time")):
            rows.append((f"with {LABELS[what]}, {unit} added in back-to-back pairs: median "
                         "share (lowest to highest)",
                         lambda r, w=what, k=kind: spread(r["paired"][w][k])))
    rows.append(("frames only computed (not written), plain, ms a frame",
                 lambda r: f"{r['computed_ms']['plain']:.1f}"))
    for what in ("flow", "normals"):
        rows.append((f"computed with --{what}, ms a frame (added)",
                     lambda r, w=what: f"{r['computed_ms'][w]:.1f} "
                                       f"({100 * r['computed_share'][w]:+.0f} %)"))
    for what, label in (("flow", "flow, forward + backward"), ("normals", "normals"),
                        ("triangles", "triangles (for the parts)")):
        rows.append((f"surface pass for {label}, ms",
                     lambda r, w=what: f"{r['surface_pass_ms'][w]:.1f}"))
    rows.append(("the flow's surface pass, ms added to a frame: drawn after the colour pass; "
                 "begun before it (as the frames are)",
                 lambda r: "{after:.1f}; {before:.1f}".format(**r["early_pass_ms"])))
    for what, label in (("plain", "plain"), ("flow kitti", LABELS["flow kitti"])):
        rows.append((f"{label}, CPU ms a frame: all (main thread, writing thread, the rest: "
                     "llvmpipe)",
                     lambda r, w=what: "{all:.1f} ({main:.1f}, {writer:.1f}, {rest:.1f})".format(
                         **r["thread_cpu_ms"][w])))
    rows.append(("one flow array (3.84 MB) written alone, no rendering beside it, ms",
                 lambda r: f"{r['array_write_ms']:.1f}"))
    rows.append(("one KITTI flow PNG encoded and written alone, ms wall (CPU), largest kB",
                 lambda r: f"{r['kitti_write']['ms']:.1f} ({r['kitti_write']['cpu_ms']:.1f}), "
                           f"{r['kitti_write']['kb']:.0f}"))
    rows.append(("one frame's PNG encoded and written, CPU ms (largest kB): skinrender's; "
                 "Pillow's at level 1",
                 lambda r: "{:.1f} ({:.0f}); {:.1f} ({:.0f})".format(
                     r["png_write"]["skinrender"]["cpu_ms"], r["png_write"]["skinrender"]["kb"],
                     r["png_write"]["pillow"]["cpu_ms"], r["png_write"]["pillow"]["kb"])))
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


def spread(shares: list) -> str:
    """A sorted list of shares as "median (lowest to highest)", in per cent."""
    median = shares[len(shares) // 2] if len(shares) % 2 else \
        (shares[len(shares) // 2 - 1] + shares[len(shares) // 2]) / 2
    return f"{100 * median:+.0f} % ({len(shares)} pairs: {100 * shares[0]:+.0f} to " \
           f"{100 * shares[-1]:+.0f} %)"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=30)
    parser.add_argument("--models", nargs="+", choices=["ogre", "fox"], default=None,
                        help="only these shots (default: both)")
    parser.add_argument("--loop", nargs=3, metavar=("MODEL", "FRAMES", "OUT"),
                        help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.loop:
        loop(args.loop[0], int(args.loop[1]), args.loop[2])
        return
    print(table(numbers(args.frames, args.models)))
    print(f"\nMachine: {machine()}.")


if __name__ == "__main__":
    main()
