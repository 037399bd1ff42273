"""GIFs of many colours, for `make bench` (scripts/bench.py) or alone.

Textured and coloured glTF renders (the bundled fish; the Fox and CesiumMan from the
shared corpus where it is present), each clip rendered once at 800x600 and kept in memory,
encoded through the carried palette and by the encoder as it was before it (a median cut
of each frame's changed box alone): encoding time, error against the true frames, the
share of unmoved pixels that change, size; and `play --model Fox.glb --frames 60`.

    python scripts/bench_gif.py [--repeat 5] [--json out/bench_gif.json]
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

from bench_common import FPS, ROOT, SIZE, machine, timed_process


def colour_models() -> dict[str, str]:
    """Textured and coloured glTF renders: the bundled fish, and the corpus's Fox and
    CesiumMan where it is present (their first clips); and the ogre's weights view."""
    found = {"fish": "fish"}
    for name in ("Fox", "CesiumMan"):
        path = ROOT.parent / "shared" / "corpus" / "gltf" / f"{name}.glb"
        if path.exists():
            found[name] = str(path)
        else:
            print(f"skipping {name}: {path} not here", file=sys.stderr)
    found["ogre --weights"] = str(ROOT / "assets" / "ogre")
    return found


def colour_shot(source: str):
    """A glTF model's first clip from start to end; a folder's 30-frame walk in the
    weights view (every joint's colour)."""
    from skinrender.looks import ALL_JOINTS, View
    from skinrender.loading import load_model
    from skinrender.scene.single import play_shot, walk_shot

    model = load_model(source)
    if model.kind == "folder":
        return walk_shot(model, 30, 1.0, View(SIZE, weights=ALL_JOINTS), FPS)
    return play_shot(model, model.clips[0], View(SIZE), FPS)


def median_cut_encoder():
    """The GIF encoder as it was before the carried palette, as a reference: each frame's
    changed box past 256 colours median-cut alone, into a palette of its own."""
    import numpy as np
    from PIL import Image

    from skinrender.output import GifFrameEncoder, colour_keys
    from skinrender.output.palette import unpack

    class PerFrameMedianCut(GifFrameEncoder):
        def _quantized(self, keys, box):
            left, top, right, bottom = box
            image = Image.fromarray(unpack(keys[top:bottom, left:right])).quantize(
                colors=256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
            screen = keys.copy() if self._screen is None else self._screen.copy()
            screen[top:bottom, left:right] = colour_keys(np.asarray(image.convert("RGB")))
            self._screen, self._drawn_for, self._shown_error = screen, None, None
            return image, (left, top), None

    return PerFrameMedianCut()


def gif_quality(path: Path, frames: list) -> dict:
    """Against the true frames: the mean Euclidean RGB error over the model's pixels
    (those unlike the corner), the worst pixel, and the share of the model's pixels whose
    true colour did not change from the frame before but whose GIF colour did."""
    import numpy as np
    from PIL import Image, ImageSequence

    means, worst, flicker, before = [], 0.0, [], None
    with Image.open(path) as gif:
        for k, image in enumerate(ImageSequence.Iterator(gif)):
            got, want = np.asarray(image.convert("RGB")).astype(np.int32), frames[k]
            model = np.any(want != want[0, 0], axis=-1)
            error = np.sqrt(((got - want) ** 2).sum(axis=-1))
            means.append(error[model].mean())
            worst = max(worst, float(error.max()))
            if before is not None:
                still = model & np.all(want == frames[k - 1], axis=-1)
                flicker.append(np.any(got != before, axis=-1)[still].mean())
            before = got
    return {"mean_error": float(np.mean(means)), "worst_error": worst,
            "static_flicker": float(np.mean(flicker))}


def gif_encoding_ms(frames: list, make_encoder, repeat: int) -> dict:
    """Per-frame encoding ms (the median over frames, then over ``repeat`` passes): wall
    and CPU of this thread (the machine is shared: CPU time is the steadier number)."""
    import numpy as np

    walls, cpus = [], []
    for _ in range(repeat):
        encoder, wall, cpu = make_encoder(), [], []
        for frame in frames:
            w, c = time.perf_counter(), time.thread_time()
            encoder.encode(frame)
            cpu.append(time.thread_time() - c)
            wall.append(time.perf_counter() - w)
        walls.append(np.median(wall))
        cpus.append(np.median(cpu))
    return {"wall_ms": float(np.median(walls)) * 1e3, "cpu_ms": float(np.median(cpus)) * 1e3}


def colour_gif_numbers(tmp: Path, repeat: int) -> dict:
    """Each colour model's shot at SIZE (colour_shot), rendered once and kept in memory, encoded by
    the carried palette and by the per-frame median cut; and the glTF issue's whole run,
    `play --model Fox.glb --frames 60` (when the corpus has the Fox)."""
    from skinrender.scene.frames import render_frames
    from skinrender.output import GifFrameEncoder, GifWriter

    out, models = {}, colour_models()
    for name, source in models.items():
        frames = [f.image for f in render_frames(colour_shot(source))]
        row = {"frames": len(frames)}
        for label, make in (("carried", GifFrameEncoder), ("median_cut", median_cut_encoder)):
            path = tmp / f"{name}-{label}.gif"
            writer = GifWriter(path, FPS, background=False)
            writer._encoder = make()
            for frame in frames:
                writer.append(frame)
            writer.close()
            row[label] = {**gif_encoding_ms(frames, make, repeat), **gif_quality(path, frames),
                          "kb": path.stat().st_size / 1e3}
        out[name] = row
        del frames
    if "Fox" in out:
        args = [sys.executable, "-m", "skinrender", "play", "--model", models["Fox"],
                "--frames", "60", "-q", str(tmp / "fox.gif")]
        times = sorted(timed_process(args)[0] for _ in range(repeat))
        out["fox_play_60_s"] = times[len(times) // 2]
    return out


def colour_table(numbers: dict) -> str:
    names = [n for n in numbers if isinstance(numbers[n], dict)]
    lines = ["| many-colour GIF, 800x600 | " + " | ".join(
        f"{n} ({numbers[n]['frames']} frames)" for n in names) + " |",
        "|---|" + "---|" * len(names)]
    for label, key in (("carried palette", "carried"), ("median cut per frame", "median_cut")):
        for row, cell in (
                ("encoding, ms a frame CPU (wall)",
                 lambda r: f"{r['cpu_ms']:.1f} ({r['wall_ms']:.1f})"),
                ("mean / worst error", lambda r: f"{r['mean_error']:.2f} / {r['worst_error']:.0f}"),
                ("unmoved pixels that change", lambda r: f"{100 * r['static_flicker']:.2f} %"),
                ("size, kB", lambda r: f"{r['kb']:.0f}")):
            lines.append(f"| {label}: {row} | " +
                         " | ".join(cell(numbers[n][key]) for n in names) + " |")
    if "fox_play_60_s" in numbers:
        lines.append(f"\n`play --model Fox.glb --frames 60` to a GIF: "
                     f"{numbers['fox_play_60_s']:.2f} s (median).")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", default=str(ROOT / "out" / "bench_gif.json"))
    parser.add_argument("--repeat", type=int, default=5, help="passes (medians are taken)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        numbers = colour_gif_numbers(Path(tmp), args.repeat)
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps({"machine": machine(), "colour_gif": numbers},
                                          indent=2) + "\n")
    print(colour_table(numbers))
    print(f"\nwrote {args.json}", file=sys.stderr)


if __name__ == "__main__":
    main()
