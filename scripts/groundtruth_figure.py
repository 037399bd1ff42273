"""The dataset section's ground-truth picture: one frame of the walk, its flow
(a colour wheel: hue the direction, saturation the length), its normals and its part
labels side by side.

    python scripts/groundtruth_figure.py [--model ogre] [--frame 5] [--cli] [OUT.png]

By default the frame and its ground truth come from ``skinrender.render`` in this
process. With --cli it runs the dataset command instead,

    skinrender walk --frames 24 --size 320x240 --flow --normals --parts
                    --annotations ann.json OUT/

and draws from the files it wrote (the same picture).

Normals are drawn as normal maps are: RGB = (x, -y, -z) / 2 + 1/2 of the OpenCV camera
coordinates, so that a surface facing the camera is lavender blue, one facing right
pinkish, one facing up greenish. Parts: each label its own hue. No surface is light grey
in the three ground-truth panels (surface that holds still is white in the flow's).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from PIL import Image

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "scripts"))
from dataset_figure import titled_sheet  # noqa: E402  (the README's other figure)

SIZE = (320, 240)
NONE = 228            # no surface: a light grey, so that still surface (white flow) shows
FRAMES = 24


def from_python(model_name: str, frame: int) -> dict:
    """The frame and its ground truth, as ``skinrender.render`` gives them."""
    import skinrender

    render = skinrender.render(model_name, frames=FRAMES, size=SIZE, flow=True,
                               normals=True, parts=True)
    got = next(f for f in render if f.index == frame)
    return {"image": got.image, "flow": got.flow_forward, "normals": got.normals,
            "parts": got.parts, "part_names": got.info.part_names}


def from_cli(model_name: str, frame: int, folder: Path) -> dict:
    """The frame and its ground truth from the files of the dataset command."""
    annotations = folder / "ann.json"
    subprocess.run([sys.executable, "-m", "skinrender", "walk", "--model", model_name,
                    "--frames", str(FRAMES), "--size",
                    f"{SIZE[0]}x{SIZE[1]}", "--flow", "--normals", "--parts",
                    "--annotations", str(annotations), "-q", str(folder)],
                   check=True, cwd=ROOT)
    data = json.loads(annotations.read_text())
    record = next(r for r in data["frames"] if r["index"] == frame)
    png = folder / record["file"]
    stem = png.with_suffix("")
    return {"image": np.asarray(Image.open(png).convert("RGB")),
            "flow": np.load(f"{stem}_flow_forward.npy"),
            "normals": np.load(f"{stem}_normals.npy"),
            "parts": np.asarray(Image.open(f"{stem}_parts.png")),
            "part_names": data["part_names"]}


def flow_picture(flow: np.ndarray, surface: np.ndarray) -> tuple[np.ndarray, float]:
    """(H, W, 2) flow -> (H, W, 3) uint8 on the colour wheel, grey where no surface;
    and the length that is fully saturated (the largest)."""
    u, v = flow[..., 0], flow[..., 1]
    longest = float(np.hypot(u, v)[surface].max())
    return wheel(u / longest, v / longest, surface), longest


def wheel(u: np.ndarray, v: np.ndarray, where: np.ndarray) -> np.ndarray:
    """HSV colours: hue the direction of (u, v) (right red, down yellow-green, left
    cyan, up violet: v points down, as in the image), saturation the length (up to 1)."""
    from PIL import Image as PILImage

    hue = (np.arctan2(v, u) / (2 * np.pi)) % 1.0
    saturation = np.clip(np.hypot(u, v), 0, 1)
    hsv = np.stack([hue * 255, saturation * 255, np.full_like(hue, 255)], axis=-1)
    rgb = np.asarray(PILImage.fromarray(hsv.round().astype(np.uint8), "HSV").convert("RGB"))
    return np.where(where[..., None], rgb, NONE).astype(np.uint8)


def wheel_key(radius: int = 28) -> np.ndarray:
    """The colour wheel itself, for the flow panel's corner."""
    v, u = (np.mgrid[0:2 * radius + 1, 0:2 * radius + 1] - radius) / radius
    return wheel(u, v, np.hypot(u, v) <= 1.0)


def normals_picture(normals: np.ndarray, surface: np.ndarray) -> np.ndarray:
    rgb = (normals * np.array([1.0, -1.0, -1.0]) + 1.0) / 2.0
    return np.where(surface[..., None], np.round(rgb * 255), NONE).astype(np.uint8)


def parts_picture(parts: np.ndarray) -> np.ndarray:
    """Label i in the hue i turns of the golden angle round the wheel (neighbouring
    labels far apart), at two saturations in turn."""
    count = int(parts.max()) + 1
    hues = (np.arange(count) * 0.381966) % 1.0
    saturation = np.where(np.arange(count) % 2, 0.55, 0.85)
    u, v = saturation * np.cos(2 * np.pi * hues), saturation * np.sin(2 * np.pi * hues)
    colours = wheel(u[None], v[None], np.ones((1, count), bool))[0]
    colours = (colours * 0.9).astype(np.uint8)          # a little darker than the wheel
    return np.where((parts > 0)[..., None], colours[parts.astype(int)], NONE).astype(np.uint8)


def figure(found: dict, frame: int) -> np.ndarray:
    surface = found["parts"] > 0
    flow, longest = flow_picture(found["flow"], surface)
    radius = 28
    key = wheel_key(radius)
    inside = np.hypot(*(np.mgrid[0:2 * radius + 1, 0:2 * radius + 1] - radius)) <= radius
    flow[4:4 + key.shape[0], -4 - key.shape[1]:-4][inside] = key[inside]
    panels = [found["image"], flow, normals_picture(found["normals"], surface),
              parts_picture(found["parts"])]
    titles = [f"frame_{frame:04d}.png", f"_flow_forward.npy (full colour: {longest:.1f} px)",
              "_normals.npy (camera axes)", f"_parts.png ({len(found['part_names'])} parts)"]
    return titled_sheet(panels, titles)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", default="ogre")
    parser.add_argument("--frame", type=int, default=1)
    parser.add_argument("--cli", action="store_true",
                        help="run the dataset command and draw from its files")
    parser.add_argument("out", nargs="?", default=str(ROOT / "docs" / "images" /
                                                      "groundtruth_ogre.png"))
    args = parser.parse_args()
    if args.cli:
        with tempfile.TemporaryDirectory() as tmp:
            found = from_cli(args.model, args.frame, Path(tmp))
    else:
        found = from_python(args.model, args.frame)
    Image.fromarray(figure(found, args.frame)).save(args.out, optimize=True)
    print(f"wrote {args.out}", file=sys.stderr)


if __name__ == "__main__":
    main()
