"""The glTF rows of `make bench`: loading, the per-frame split, and whole `play` runs.

Models: the bundled fish (always there) and, where ../shared/corpus/gltf holds them,
Khronos' Fox and CesiumMan, and the Fox in glTF-Transform's Draco and meshopt versions
(made here when node and node_modules/@gltf-transform/cli are there). The Fox's whole run
(60 textured frames at 800x600 to a GIF) is the one the README sets against Blender's
23 s for the same work. The decoders alone: a skinned grid of 100,000 triangles built
here, loaded plain, Draco- and meshopt-compressed (:func:`decode_numbers`).
"""

from __future__ import annotations

import json
import shutil
import subprocess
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


def gltf_transform(jobs: list[list], folder: Path) -> bool:
    """Run glTF-Transform commands ([command, input, output, {options}]) in one node
    process; False where node or the package is missing."""
    node = shutil.which("node")
    if node is None or not (ROOT / "node_modules" / "@gltf-transform" / "cli").exists():
        return False
    listing = folder / "jobs.json"
    listing.write_text(json.dumps([[c, str(i), str(o), opts] for c, i, o, opts in jobs]))
    subprocess.run([node, str(ROOT / "scripts" / "gltf-transform-batch.mjs"), str(listing)],
                   check=True, capture_output=True, cwd=ROOT)
    return True


def compressed_models(tmp: Path) -> list[tuple[str, str, str]]:
    """The Fox in Draco and meshopt (glTF-Transform's defaults), or [] without the tools."""
    fox = CORPUS / "Fox.glb"
    if not fox.exists():
        return []
    out = {v: tmp / f"fox-{v}.glb" for v in ("draco", "meshopt")}
    if not gltf_transform([[v, fox, out[v], {}] for v in out], tmp):
        return []
    return [(f"Fox {v}", str(path), "Survey") for v, path in out.items()]


def grid_file(path: Path, triangles: int = 100_000) -> Path:
    """A skinned grid of ``triangles`` triangles (2 joints, normals, UVs) as a .glb."""
    import numpy as np

    from skinrender.gltf import GltfBuilder

    n = int(np.ceil(np.sqrt(triangles / 2))) + 1
    y, x = np.mgrid[0:n, 0:n].astype(np.float32) / (n - 1)
    positions = np.column_stack([x.ravel(), y.ravel(), 0.1 * np.sin(8 * x.ravel())])
    idx = np.arange(n * n).reshape(n, n)
    a, b_, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, 1:].ravel()
    faces = np.concatenate([np.stack([a, c, b_], 1), np.stack([c, d, b_], 1)])[:triangles]
    w = positions[:, 1:2]
    b = GltfBuilder()
    attributes = {
        "POSITION": b.add_accessor(positions.astype(np.float32), min_max=True, target=34962),
        "NORMAL": b.add_accessor(np.tile(np.float32([0, 0, 1]), (n * n, 1)), target=34962),
        "TEXCOORD_0": b.add_accessor(positions[:, :2].astype(np.float32), target=34962),
        "JOINTS_0": b.add_accessor(np.tile(np.uint8([0, 1, 0, 0]), (n * n, 1)), target=34962),
        "WEIGHTS_0": b.add_accessor(np.hstack([1 - w, w, np.zeros((n * n, 2))]).astype(
            np.float32), target=34962)}
    b.add("meshes", {"primitives": [{"attributes": attributes, "indices": b.add_accessor(
        faces.reshape(-1).astype(np.uint32), target=34963)}]})
    b.json["nodes"] = [{"name": "root", "children": [1]}, {"name": "tip", "translation": [0, 1, 0]},
                       {"mesh": 0, "skin": 0}]
    tip = np.eye(4)
    tip[1, 3] = -1.0                # the inverse of the tip joint's place, (0, 1, 0)
    b.json["skins"] = [{"joints": [0, 1], "inverseBindMatrices": b.add_accessor(
        np.stack([np.eye(4), tip]).astype(np.float32))}]
    b.json["scenes"] = [{"nodes": [0, 2]}]
    path.write_bytes(b.to_glb())
    return path


def decode_numbers(tmp: Path, repeat: int) -> dict:
    """Load seconds of the 100k-triangle grid: plain, Draco and meshopt (best of
    ``repeat``), or {} without glTF-Transform."""
    plain = grid_file(tmp / "grid.glb")
    out = {v: tmp / f"grid-{v}.glb" for v in ("draco", "meshopt")}
    if not gltf_transform([[v, plain, out[v], {}] for v in out], tmp):
        return {}
    return {name: load_seconds(str(path), repeat)
            for name, path in (("plain", plain), *out.items())}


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
    from skinrender.scene.single import play_shot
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
    for name, model, clip in available() + compressed_models(tmp):
        out[name] = {"load_s": load_seconds(model, 3 if quick else 10),
                     "frame": frame_split(model, clip, (800, 600), 10 if quick else 30),
                     "play_s": play_run(model, clip, tmp, repeat, timed_process)}
    decoding = decode_numbers(tmp, 2 if quick else 5)
    if decoding:
        out["_decode"] = decoding
    return out


def table(results: dict) -> str:
    decoding = results.get("_decode")
    results = {k: v for k, v in results.items() if k != "_decode"}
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
    if decoding:
        lines += ["", "| load of a skinned 100,000-triangle grid | plain | Draco | meshopt |",
                  "|---|---|---|---|",
                  "| ms | " + " | ".join(f"{decoding[k] * 1e3:.0f}"
                                         for k in ("plain", "draco", "meshopt")) + " |"]
    return "\n".join(lines)
