"""Benchmark skinrender: `make bench` (a script that prints numbers, not a test).

For each model (capsule, ogre): skinning throughput (LBS, DQS when the Skinner has it,
and a dense libigl-style M @ T product on the same rig), the per-frame time split into
posing, skinning, upload, render + readback and GIF encoding (with MP4 and WebM encoding
of the same frames beside it), the wall time of `walk --frames 60` (--jobs 1 and 2)
against a plain pyrender + imageio loop, the peak memory of a 60- and a 600-frame walk,
the wall time of `export` to a .glb, and what the dataset outputs (--depth, --mask,
--annotations) add to a frame; the glTF models (scripts/bench_gltf.py), what playing
another file's motion (retargeting) costs a frame (scripts/bench_retarget.py), how much
foot locking cuts retargeted feet's skating (scripts/bench_feet.py), GIFs of many
colours (scripts/bench_gif.py, which also runs alone), for the ogre what each look
costs a frame on EGL and OSMesa and how far the two backends differ
(scripts/bench_looks.py), what the ground truth (triangle pass, flow, normals, parts)
adds to a PNG frame (scripts/bench_groundtruth.py, which also runs alone), `skinrender
batch`: 8 ogre walks (30 frames at 400x300) as one batch with --workers 2, as 8 separate
commands, and as a batch on a local Ray; and loading BVH motion (scripts/bench_bvh.py: a
10,000-frame, 60-joint take); placing a crowd of 15 and 50 and the scene cameras over
100,000 frames (scripts/bench_scene.py), a frame of a scene of 1, 2, 5 and 10 ogres and
a crowd of 15 drawn and placed (scripts/bench_scene_frames.py); people
(scripts/bench_human.py: --model human's data load, a new person's build, and `pose
--model human` against `pose --model ogre`). Also the time of `skinrender --help`.
Writes out/bench.json and prints markdown tables.

    python scripts/bench.py [--quick] [--only looks|batch|bvh|groundtruth|scene|human] [--json out/bench.json]
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
import skinrender  # noqa: E402,F401  (sets one BLAS thread before numpy loads)

import bench_bvh  # noqa: E402  (beside this script)
import bench_feet  # noqa: E402
import bench_gltf  # noqa: E402
import bench_groundtruth  # noqa: E402
import bench_human  # noqa: E402
import bench_retarget  # noqa: E402
import bench_scene  # noqa: E402
import bench_scene_frames  # noqa: E402
from bench_batch import batch_runs, batch_table  # noqa: E402
from bench_common import FPS, SIZE, best_time, machine, timed_process  # noqa: E402,F401
from bench_frames import dataset_cost, frame_split  # noqa: E402
from bench_gif import colour_gif_numbers, colour_table  # noqa: E402


def model_folders() -> dict[str, Path]:
    """capsule and the ogre; until assets/ogre lands, the shared corpus ogre stands in."""
    found = {}
    for name, candidates in (("capsule", [ROOT / "assets" / "capsule"]),
                             ("ogre", [ROOT / "assets" / "ogre",
                                       ROOT.parent / "shared" / "corpus" / "fast-ogre"])):
        for folder in candidates:
            if (folder / "mesh.obj").exists():
                found[name] = folder
                break
        else:
            print(f"skipping {name}: no model folder", file=sys.stderr)
    return found


# --- skinning throughput ---------------------------------------------------------------

def skinning_numbers(folder: Path, repeat: int) -> dict:
    import numpy as np

    from skinrender.animation import LocalPose
    from skinrender.loading import load_model
    from skinrender.posing import Poser
    from skinrender.rig import skinning_transforms

    model = load_model(folder)
    part = model.parts[0]
    weights = model.joint_weights(part)
    lbs = Poser(model).parts[0]
    pose = LocalPose.of_rotations(model.skeleton, model.key_poses[1])
    world = Poser(model).world(pose)[0]
    vertices, joints = weights.shape
    influences = part.joints.shape[1]
    nonzero = int((weights > 0).sum())
    out = {"vertices": vertices, "joints": joints, "max_influences": influences,
           "mean_influences": round(nonzero / vertices, 2)}
    transforms = skinning_transforms(world, model.skins[0])
    t = best_time(lambda: lbs.blend(transforms), repeat)
    out["lbs_ms"] = t * 1e3
    out["lbs_vertex_influences_per_s"] = nonzero / t
    # libigl's formulation: M = lbs_matrix(V, W), (V, 4J), times the stacked (4J, 3) T.
    homogeneous = np.hstack([part.vertices, np.ones((vertices, 1))])
    m = (homogeneous[:, None, :] * weights[:, :, None]).reshape(vertices, 4 * joints)
    t_stack = np.concatenate([a.T for a in transforms])
    t = best_time(lambda: m @ t_stack, repeat)
    out["dense_mt_ms"] = t * 1e3
    out["dense_mt_vertex_joint_per_s"] = vertices * joints / t
    dqs = Poser(model, method="dqs").parts[0]
    t = best_time(lambda: dqs.blend(transforms), repeat)
    out["dqs_ms"] = t * 1e3
    out["dqs_vertex_influences_per_s"] = nonzero / t
    return out


# --- whole runs --------------------------------------------------------------------------

def walk_args(folder: Path, frames: int, out: Path, size=SIZE, jobs: int = 1,
              look: tuple = ()) -> list[str]:
    return [sys.executable, "-m", "skinrender", "walk", "--model", str(folder), "--frames",
            str(frames), "--size", f"{size[0]}x{size[1]}", "--jobs", str(jobs), *look, "-q",
            str(out)]


GREY = ("--material", "grey")              # the homework's look, as the plain loop draws
DEMO = ("--floor", "--ssaa", "2")          # make demo's look


def whole_runs(folder: Path, tmp: Path, frames: int, repeat: int) -> dict:
    out = {}
    for label, args in (("walk_jobs1_s", walk_args(folder, frames, tmp / "a.gif")),
                        ("walk_grey_s", walk_args(folder, frames, tmp / "g.gif", look=GREY)),
                        ("walk_demo_s", walk_args(folder, frames, tmp / "d.gif", look=DEMO)),
                        ("walk_jobs2_s", walk_args(folder, frames, tmp / "b.gif", jobs=2)),
                        ("plain_loop_s", [sys.executable, __file__, "--plain-loop", str(folder),
                                          str(frames), str(tmp / "c.gif")])):
        out[label] = min(timed_process(args)[0] for _ in range(repeat))
    out["walk_vs_plain"] = out["walk_grey_s"] / out["plain_loop_s"]
    out["jobs2_speedup"] = out["walk_jobs1_s"] / out["walk_jobs2_s"]
    return out


def memory_runs(folder: Path, tmp: Path, small=(400, 300)) -> dict:
    """Peak RSS of 60- and 600-frame walks: 600 raw frames at 400x300 would be 216 MB."""
    rss = {}
    for frames in (60, 600):
        rss[frames] = timed_process(walk_args(folder, frames, tmp / "m.gif", size=small))[1]
    return {"size": f"{small[0]}x{small[1]}", "peak_rss_60_mb": rss[60] / 1024,
            "peak_rss_600_mb": rss[600] / 1024, "growth_mb": (rss[600] - rss[60]) / 1024}


def export_run(folder: Path, tmp: Path, repeat: int) -> dict:
    """The whole `skinrender export --model FOLDER out.glb` process: load, build, write."""
    out = tmp / "export.glb"
    args = [sys.executable, "-m", "skinrender", "export", "--model", str(folder), str(out)]
    seconds = min(timed_process(args)[0] for _ in range(repeat))
    return {"glb_s": seconds, "glb_bytes": out.stat().st_size}


def plain_loop(folder: str, frames: int, out: str) -> None:
    """The baseline: a fresh pyrender mesh per frame, rendered, written with imageio."""
    from skinrender.rendering import choose_backend

    choose_backend("auto")
    import imageio.v2 as imageio
    import numpy as np
    import pyrender

    from skinrender.looks import View
    from skinrender.loading import load_model
    from skinrender.scene.single import walk_shot
    from skinrender.posing import Poser

    model = load_model(folder)
    shot = walk_shot(model, frames, 1.0, View(SIZE))
    poser = Poser(model)
    camera = shot.framed_camera(poser)
    phases = shot.timeline.phases()
    times = shot.timeline.times()
    scene = pyrender.Scene(bg_color=[1.0, 1.0, 1.0, 1.0], ambient_light=[0.3] * 3)
    cam = scene.add(pyrender.PerspectiveCamera(yfov=np.radians(45.0), aspectRatio=SIZE[0] / SIZE[1]))
    light = scene.add(pyrender.DirectionalLight(color=np.ones(3), intensity=2.0))
    material = pyrender.MetallicRoughnessMaterial(baseColorFactor=[0.8, 0.8, 0.8, 1.0],
                                                  metallicFactor=0.0, roughnessFactor=0.7,
                                                  doubleSided=True)
    renderer = pyrender.OffscreenRenderer(*SIZE)
    writer = imageio.get_writer(out, mode="I", duration=1000 / FPS, loop=0)
    for k in range(frames):
        pose = shot.clip.sample(model.skeleton, times[k:k + 1])
        posed = poser.pose_frame(poser.world(pose), pose, 0)[0]
        mesh = pyrender.Mesh([pyrender.Primitive(positions=posed.vertices, normals=posed.normals,
                                                 indices=model.parts[0].faces,
                                                 material=material)])
        node = scene.add(mesh)
        camera_pose = camera.pose(phases[k])
        scene.set_pose(cam, camera_pose)
        scene.set_pose(light, camera_pose)
        color, _ = renderer.render(scene)
        writer.append_data(color)
        scene.remove_node(node)
    writer.close()
    renderer.delete()




def help_time(repeat: int) -> float:
    return min(timed_process([sys.executable, "-m", "skinrender", "--help"])[0]
               for _ in range(repeat))


# --- report ------------------------------------------------------------------------------

def table(results: dict) -> str:
    names = list(results["models"])
    rows = [("vertices x joints (max / mean influences)",
             lambda r: f"{r['skin']['vertices']} x {r['skin']['joints']} "
                       f"({r['skin']['max_influences']} / {r['skin']['mean_influences']})"),
            ("LBS, vertex-influences/s", lambda r: f"{r['skin']['lbs_vertex_influences_per_s']:.3g}"
                                                   f" ({r['skin']['lbs_ms']:.2f} ms)"),
            ("dense M @ T, vertex-joints/s", lambda r: f"{r['skin']['dense_mt_vertex_joint_per_s']:.3g}"
                                                       f" ({r['skin']['dense_mt_ms']:.2f} ms)"),
            ("DQS, vertex-influences/s", lambda r: "n/a" if r["skin"]["dqs_ms"] is None else
             f"{r['skin']['dqs_vertex_influences_per_s']:.3g} ({r['skin']['dqs_ms']:.2f} ms)")]
    for stage in ("posing", "skinning", "upload", "render_readback", "encoding"):
        label = "encoding GIF" if stage == "encoding" else stage.replace('_', ' + ')
        label += " (default look)" if stage in ("render_readback", "encoding") else ""
        rows.append((f"frame: {label}, ms",
                     lambda r, s=stage: f"{r['frame']['ms'][s]:.2f}"))
    for kind, label in (("mp4", "MP4 (H.264)"), ("webm", "WebM (VP9)")):
        rows.append((f"frame: encoding {label}, ms wall (CPU)",
                     lambda r, k=kind: f"{r['frame']['video_ms'][k]['wall_ms']:.2f} "
                                       f"({r['frame']['video_ms'][k]['cpu_ms']:.2f})"))
    rows += [("frame total (stages in series), ms", lambda r: f"{r['frame']['total_ms']:.1f}"),
             ("posing + skinning share of frame", lambda r: f"{100 * r['frame']['skinning_share']:.1f} %"),
             ("walk --frames 60 (default look), s", lambda r: f"{r['runs']['walk_jobs1_s']:.2f}"),
             ("walk --frames 60 --material grey, s", lambda r: f"{r['runs']['walk_grey_s']:.2f}"),
             ("walk --frames 60 --floor --ssaa 2 (make demo), s",
              lambda r: f"{r['runs']['walk_demo_s']:.2f}"),
             ("walk --frames 60 --jobs 2, s", lambda r: f"{r['runs']['walk_jobs2_s']:.2f} "
                                                        f"(x{r['runs']['jobs2_speedup']:.2f})"),
             ("plain pyrender + imageio loop (grey), s",
              lambda r: f"{r['runs']['plain_loop_s']:.2f}"),
             ("walk --material grey / plain loop", lambda r: f"{r['runs']['walk_vs_plain']:.2f}"),
             ("peak RSS 60 / 600 frames, MB", lambda r: f"{r['memory']['peak_rss_60_mb']:.0f} / "
                                                        f"{r['memory']['peak_rss_600_mb']:.0f} "
                                                        f"({r['memory']['size']})"),
             ("export --model M out.glb, s",
              lambda r: f"{r['export']['glb_s']:.2f} ({r['export']['glb_bytes'] / 1e6:.2f} MB)"),
             ("frame: colour / depth pass / back-face pass, ms",
              lambda r: "{colour_pass_ms:.2f} / {depth_pass_ms:.2f} / {back_pass_ms:.2f}"
                        .format(**r["dataset"])),
             ("frame: PNG walk, plain / --depth --mask --annotations, ms wall (CPU)",
              lambda r: "{png_frame_ms:.1f} / {dataset_frame_ms:.1f} ({png_frame_cpu_ms:.1f} / "
                        "{dataset_frame_cpu_ms:.1f})".format(**r["dataset"]))]
    lines = ["| | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]
    for label, cell in rows:
        lines.append(f"| {label} | " + " | ".join(cell(results["models"][n]) for n in names) + " |")
    lines.append("")
    lines.append(f"`skinrender --help`: {results['help_s']:.3f} s. Machine: {results['machine']}; "
                 f"backend {results['models'][names[0]]['frame']['backend']}, {SIZE[0]}x{SIZE[1]}.")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", default=str(ROOT / "out" / "bench.json"))
    parser.add_argument("--quick", action="store_true", help="fewer repeats and frames")
    parser.add_argument("--only", choices=["looks", "batch", "bvh", "groundtruth", "scene",
                                           "human"],
                        help="only the looks' costs (scripts/bench_looks.py), only the "
                             "batch rows (skinrender batch against separate runs), only "
                             "BVH loading (scripts/bench_bvh.py), only the ground "
                             "truth's (scripts/bench_groundtruth.py), only the "
                             "scenes' (scripts/bench_scene.py, bench_scene_frames.py), or "
                             "only the people's (scripts/bench_human.py)")
    parser.add_argument("--plain-loop", nargs=3, metavar=("MODEL", "FRAMES", "OUT"),
                        help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.plain_loop:
        plain_loop(args.plain_loop[0], int(args.plain_loop[1]), args.plain_loop[2])
        return
    from bench_looks import look_numbers, look_table

    folders = model_folders()
    if args.only == "looks":
        looks = look_numbers(folders["ogre"], 5 if args.quick else 10)
        print(look_table(looks))
        with tempfile.TemporaryDirectory() as tmp:
            for label, look in (("default look", ()), ("--material grey", GREY),
                                ("--floor --ssaa 2 (make demo)", DEMO)):
                args_ = walk_args(folders["ogre"], 60, Path(tmp) / "w.gif", look=look)
                seconds = min(timed_process(args_)[0] for _ in range(1 if args.quick else 2))
                print(f"ogre walk --frames 60, {label}: {seconds:.2f} s")
        print(f"Machine: {machine()}.")
        return
    repeat = 1 if args.quick else 2
    if args.only == "bvh":
        with tempfile.TemporaryDirectory() as tmp:
            print(bench_bvh.table(bench_bvh.numbers(Path(tmp), 3 if args.quick else 5)))
        return
    if args.only == "human":
        with tempfile.TemporaryDirectory() as tmp:
            print(bench_human.table(bench_human.numbers(Path(tmp), args.quick)))
        return
    if args.only == "groundtruth":
        print(bench_groundtruth.table(bench_groundtruth.numbers(15 if args.quick else 30)))
        return
    if args.only == "scene":
        print(bench_scene.table(bench_scene.numbers(1 if args.quick else 3)))
        print(bench_scene_frames.table(bench_scene_frames.numbers(3 if args.quick else 6)))
        return
    if args.only == "batch":
        with tempfile.TemporaryDirectory() as tmp:
            numbers = batch_runs(model_folders()["ogre"], Path(tmp), repeat)
        print(batch_table(numbers))
        return
    frames = 60
    results = {"machine": machine(), "size": f"{SIZE[0]}x{SIZE[1]}", "models": {},
               "help_s": help_time(5)}
    with tempfile.TemporaryDirectory() as tmp:
        for name, folder in folders.items():
            print(f"benchmarking {name} ({folder}) ...", file=sys.stderr)
            results["models"][name] = {
                "folder": str(folder),
                "skin": skinning_numbers(folder, 20 if args.quick else 100),
                "frame": frame_split(folder, 15 if args.quick else 30),
                "runs": whole_runs(folder, Path(tmp), frames, repeat),
                "memory": memory_runs(folder, Path(tmp)),
                "export": export_run(folder, Path(tmp), repeat + 1),
                "dataset": dataset_cost(folder, 15 if args.quick else 30, repeat),
            }
        print("benchmarking glTF models ...", file=sys.stderr)
        results["gltf"] = bench_gltf.numbers(Path(tmp), repeat, timed_process, args.quick)
        print("benchmarking BVH loading ...", file=sys.stderr)
        results["bvh"] = bench_bvh.numbers(Path(tmp), 3 if args.quick else 5)
        print("benchmarking people (--model human) ...", file=sys.stderr)
        results["human"] = bench_human.numbers(Path(tmp), args.quick)
        print("benchmarking retargeting ...", file=sys.stderr)
        results["retarget"] = bench_retarget.numbers(args.quick)
        print("benchmarking foot locking ...", file=sys.stderr)
        results["feet"] = bench_feet.numbers()
        print("benchmarking many-colour GIFs ...", file=sys.stderr)
        results["colour_gif"] = colour_gif_numbers(Path(tmp), 2 * repeat + 1)
        if "ogre" in results["models"]:
            print("benchmarking batch ...", file=sys.stderr)
            results["batch"] = batch_runs(Path(results["models"]["ogre"]["folder"]),
                                          Path(tmp), repeat)
    print("benchmarking the ground truth ...", file=sys.stderr)
    results["groundtruth"] = bench_groundtruth.numbers(15 if args.quick else 30)
    print("benchmarking crowd placement and scene cameras ...", file=sys.stderr)
    results["scene"] = bench_scene.numbers(1 if args.quick else 3)
    print("benchmarking scenes' frames ...", file=sys.stderr)
    results["scene_frames"] = bench_scene_frames.numbers(3 if args.quick else 6)
    if "ogre" in folders:
        print("benchmarking the looks (ogre) ...", file=sys.stderr)
        results["looks"] = look_numbers(folders["ogre"], 5 if args.quick else 10)
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps(results, indent=2) + "\n")
    print(table(results))
    print()
    print(bench_gltf.table(results["gltf"]))
    print()
    print(bench_retarget.table(results["retarget"]))
    print()
    print(bench_feet.table(results["feet"]))
    print()
    print(colour_table(results["colour_gif"]))
    print()
    print(bench_bvh.table(results["bvh"]))
    print()
    print(bench_human.table(results["human"]))
    print()
    print(bench_groundtruth.table(results["groundtruth"]))
    print()
    print(bench_scene.table(results["scene"]))
    print()
    print(bench_scene_frames.table(results["scene_frames"]))
    if "looks" in results:
        print("\n" + look_table(results["looks"]))
    if "batch" in results:
        print("\n" + batch_table(results["batch"]))
    print(f"\nwrote {args.json}", file=sys.stderr)


if __name__ == "__main__":
    main()
