"""The glTF rows of `make bench`: loading, the per-frame split, and whole `play` runs.

Models: the bundled fish (always there) and, where ../shared/corpus/gltf holds them,
Khronos' Fox and CesiumMan. The Fox's whole run (60 textured frames at 800x600 to a
GIF) is the one the README sets against Blender's 23 s for the same work.
"""

from __future__ import annotations

import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CORPUS = ROOT.parent / "shared" / "corpus" / "gltf"
# (name, model argument, clip): the clip `play` renders in the whole run.
MODELS = [("fish", "fish", "swim"), ("Fox", str(CORPUS / "Fox.glb"), "Survey"),
          ("CesiumMan", str(CORPUS / "CesiumMan.glb"), "0")]
BLENDER_FOX_S = 23.0     # bpy 5.0, Workbench, llvmpipe: import the Fox, render 60 frames


def available() -> list[tuple[str, str, str]]:
    return [m for m in MODELS if m[1] == "fish" or Path(m[1]).exists()]


def load_seconds(model: str, repeat: int) -> float:
    from skinrender.loading import load_model

    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        load_model(model)
        best = min(best, time.perf_counter() - start)
    return best


def frame_split(model_name: str, clip_key: str, size, frames: int) -> dict:
    """Each stage of a frame timed alone (as bench.frame_split does for folders)."""
    import numpy as np

    from skinrender.looks import View, draw_parts
    from skinrender.loading import load_model
    from skinrender.output import GifFrameEncoder
    from skinrender.pipeline import play_shot
    from skinrender.posing import Poser
    from skinrender.rendering import Renderer

    model = load_model(model_name)
    shot = play_shot(model, model.clip(clip_key), View(size), 30, frames)
    poser = Poser(model)
    camera = shot.framed_camera(poser)
    times, phases = shot.timeline.times(), shot.timeline.phases()
    encoder = GifFrameEncoder()
    stages = dict(posing=[], skinning=[], upload=[], render_readback=[], encoding=[])
    # Posing (sampling the clip and forward kinematics) runs on batches of frames, as in
    # the frame loop: its share of a frame is the batch's time over its frames.
    start = time.perf_counter()
    pose = shot.clip.sample(model.skeleton, times)
    world = poser.world(pose)
    posing = (time.perf_counter() - start) / frames
    with Renderer(draw_parts(model, shot.view), size) as renderer:
        for k in range(frames):
            t0 = t1 = time.perf_counter()
            posed = poser.pose_frame(world, pose, k)
            t2 = time.perf_counter()
            renderer.set_camera(camera.pose(phases[k]))
            renderer.upload(posed)
            t3 = time.perf_counter()
            image = renderer.draw()
            t4 = time.perf_counter()
            encoder.encode(image)
            t5 = time.perf_counter()
            if k:                       # the first frame compiles shaders and uploads
                for name, seconds in zip(stages, np.diff([t0, t1, t2, t3, t4, t5])):
                    stages[name].append(seconds)
        backend = renderer.backend
    split = {name: float(np.median(v)) * 1e3 for name, v in stages.items() if v}
    split["posing"] = posing * 1e3
    total = sum(split.values())
    return {"backend": backend, "ms": split, "total_ms": total,
            "vertices": model.vertex_count, "joints": model.joint_count,
            "skinning_share": (split["posing"] + split["skinning"]) / total}


def play_run(model: str, clip: str, tmp: Path, repeat: int, timed_process) -> float:
    """Wall seconds of a whole `skinrender play --frames 60` to a GIF at 800x600."""
    import sys

    args = [sys.executable, "-m", "skinrender", "play", "--model", model, "--clip", clip,
            "--frames", "60", "--size", "800x600", "-q", str(tmp / "play.gif")]
    return min(timed_process(args)[0] for _ in range(repeat))


def numbers(tmp: Path, repeat: int, timed_process, quick: bool = False) -> dict:
    out = {}
    for name, model, clip in available():
        out[name] = {"load_s": load_seconds(model, 3 if quick else 10),
                     "frame": frame_split(model, clip, (800, 600), 10 if quick else 30),
                     "play_s": play_run(model, clip, tmp, repeat, timed_process)}
    return out


def table(results: dict) -> str:
    names = list(results)
    if not names:
        return "(no glTF models to time)"
    rows = [("vertices x joints", lambda r: f"{r['frame']['vertices']} x {r['frame']['joints']}"),
            ("load, ms", lambda r: f"{r['load_s'] * 1e3:.1f}")]
    for stage in ("posing", "skinning", "upload", "render_readback", "encoding"):
        rows.append((f"frame: {stage.replace('_', ' + ')}, ms",
                     lambda r, s=stage: f"{r['frame']['ms'][s]:.2f}"))
    rows += [("frame total (stages in series), ms", lambda r: f"{r['frame']['total_ms']:.1f}"),
             ("posing + skinning share of frame",
              lambda r: f"{100 * r['frame']['skinning_share']:.1f} %"),
             ("play --frames 60 to GIF, 800x600, s", lambda r: f"{r['play_s']:.2f}")]
    lines = ["| glTF | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]
    for label, cell in rows:
        lines.append(f"| {label} | " + " | ".join(cell(results[n]) for n in names) + " |")
    if "Fox" in results:
        fox = results["Fox"]["play_s"]
        lines += ["", f"The Fox's whole run: {fox:.2f} s against Blender's {BLENDER_FOX_S:.0f} s "
                  f"(x{BLENDER_FOX_S / fox:.1f} faster)."]
    return "\n".join(lines)
