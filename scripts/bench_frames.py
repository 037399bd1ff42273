"""The per-frame rows of `make bench` for the model folders: each stage of a frame timed
alone, the video encoders beside GIF's, and what the dataset outputs add."""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from bench_common import FPS, SIZE  # noqa: F401


# --- per-frame split ---------------------------------------------------------------------

def frame_split(folder: Path, frames: int) -> dict:
    """Each stage timed alone, one after the other, as the walk does them (no overlap)."""
    import numpy as np

    from skinrender.looks import View, draw_parts
    from skinrender.loading import load_model
    from skinrender.output import GifFrameEncoder
    from skinrender.scene.single import walk_shot
    from skinrender.posing import Poser
    from skinrender.rendering import Renderer

    model = load_model(folder)
    shot = walk_shot(model, frames, 1.0, View(SIZE))
    poser = Poser(model)
    camera = shot.framed_camera(poser)
    phases = shot.timeline.phases()
    times = shot.timeline.times()
    encoder = GifFrameEncoder()
    stages = dict(posing=[], skinning=[], upload=[], render_readback=[], encoding=[])
    images = []
    first = shot.clip.sample(model.skeleton, times[:1])
    posed = poser.pose_frame(poser.world(first), first, 0)
    with Renderer(draw_parts(model, shot.view), SIZE) as renderer:
        renderer.render(posed)
        for k in range(frames):
            t0 = time.perf_counter()
            # Posing: sampling the clip and forward kinematics, here for one frame (the
            # walk does it for batches of frames, which is cheaper per frame).
            pose = shot.clip.sample(model.skeleton, times[k:k + 1])
            world = poser.world(pose)
            t1 = time.perf_counter()
            posed = poser.pose_frame(world, pose, 0)
            t2 = time.perf_counter()
            renderer.set_camera(camera.pose(phases[k]))
            renderer.upload(posed)
            t3 = time.perf_counter()
            image = renderer.draw()
            t4 = time.perf_counter()
            encoder.encode(image)
            t5 = time.perf_counter()
            images.append(image)
            for name, seconds in zip(stages, np.diff([t0, t1, t2, t3, t4, t5])):
                stages[name].append(seconds)
        backend = renderer.backend
    split = {name: float(np.median(values)) * 1e3 for name, values in stages.items()}
    total = sum(split.values())
    return {"backend": backend, "ms": split, "total_ms": total,
            "skinning_share": (split["posing"] + split["skinning"]) / total,
            "video_ms": video_encoding(images)}


def video_encoding(images: list) -> dict:
    """Per frame, wall and CPU (all threads) ms of encoding the frames to MP4 and WebM.

    A video encoder keeps a lookahead and threads of its own, so one frame's call says
    little: the whole sequence is timed, flush included, and divided by its length.
    """
    from skinrender.output import VideoWriter

    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        for suffix in (".mp4", ".webm"):
            wall, cpu = time.perf_counter(), time.process_time()
            writer = VideoWriter(Path(tmp) / f"bench{suffix}", FPS, background=False)
            for image in images:
                writer.append(image)
            writer.close()
            out[suffix[1:]] = {"wall_ms": (time.perf_counter() - wall) * 1e3 / len(images),
                               "cpu_ms": (time.process_time() - cpu) * 1e3 / len(images)}
    return out


# --- dataset outputs ---------------------------------------------------------------------

def dataset_cost(folder: Path, frames: int, repeat: int) -> dict:
    """Per frame, ms: the colour render, then the depth pass and the back-face pass (for
    joints_visible) after it, timed in the same loop; and a PNG walk with --depth --mask --annotations
    against the same walk without them, whole runs in this process divided by frames,
    wall and CPU (all threads: on a busy machine the steadier of the two)."""
    import numpy as np

    import skinrender
    from skinrender.looks import View, draw_parts
    from skinrender.loading import load_model
    from skinrender.scene.single import walk_shot
    from skinrender.posing import Poser
    from skinrender.rendering import Renderer

    model = load_model(folder)
    shot = walk_shot(model, frames, 1.0, View(SIZE))
    poser = Poser(model)
    camera = shot.framed_camera(poser)
    pose = shot.clip.sample(model.skeleton, shot.timeline.times())
    world = poser.world(pose)
    passes = {"colour": [], "depth": [], "back": []}
    with Renderer(draw_parts(model, shot.view), SIZE) as renderer:
        for k in range(frames):
            renderer.set_camera(camera.pose(shot.timeline.phases([k])[0]))
            parts = poser.pose_frame(world, pose, k)
            start = time.perf_counter()
            renderer.render(parts)
            passes["colour"].append(time.perf_counter() - start)
            for name, back in (("depth", False), ("back", True)):
                start = time.perf_counter()
                renderer.depth(back=back)
                passes[name].append(time.perf_counter() - start)
    out = {f"{name}_pass_ms": float(np.median(t[1:])) * 1e3 for name, t in passes.items()}
    with tempfile.TemporaryDirectory() as tmp:
        def run(with_dataset: bool) -> tuple[float, float]:
            target = Path(tempfile.mkdtemp(dir=tmp))
            wall, cpu = time.perf_counter(), time.process_time()
            rendered = skinrender.render(model, frames=frames, size=SIZE, fps=FPS,
                                         depth=with_dataset, mask=with_dataset,
                                         annotations=with_dataset)
            skinrender.write(rendered, target, annotations=Path(tmp) / f"{target.name}.json"
                             if with_dataset else None)
            return ((time.perf_counter() - wall) * 1e3 / frames,
                    (time.process_time() - cpu) * 1e3 / frames)

        for label, with_dataset in (("png", False), ("dataset", True)):
            times = [run(with_dataset) for _ in range(repeat)]
            out[f"{label}_frame_ms"] = min(t[0] for t in times)
            out[f"{label}_frame_cpu_ms"] = min(t[1] for t in times)
    out["extra_ms"] = out["dataset_frame_ms"] - out["png_frame_ms"]
    out["extra_cpu_ms"] = out["dataset_frame_cpu_ms"] - out["png_frame_cpu_ms"]
    return out
