"""The README's dataset picture: one frame of a dataset run, its mask, its depth and its
projected joints side by side, read back from the files the run wrote.

    python scripts/dataset_figure.py [--model ogre] [--frame 8] [--view 1] [OUT.png]

Runs `skinrender walk --frames 16 --views 4 --size 320x240 --depth --mask --annotations`
into a temporary folder, then draws from its files: the depth in viridis from near
(yellow) to far (purple), the background black; the joints as dots at their saved
pixels, green where joints_visible says the joint is seen, red where it is hidden.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFont

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
from skinrender.overlays import heat_colours  # noqa: E402

SEEN, HIDDEN = (0, 170, 0), (220, 0, 0)


def render(model: str, folder: Path) -> Path:
    annotations = folder / "ann.json"
    subprocess.run([sys.executable, "-m", "skinrender", "walk", "--model", model,
                    "--frames", "16", "--views", "4", "--size", "320x240", "--depth",
                    "--mask", "--annotations", str(annotations), "-q", str(folder)],
                   check=True, cwd=ROOT)
    return annotations


def depth_picture(depth: np.ndarray) -> np.ndarray:
    """(H, W) depth -> (H, W, 3) uint8: viridis from the nearest (yellow) to the farthest
    (purple) surface, black where there is none."""
    surface = depth > 0
    near, far = depth[surface].min(), depth[surface].max()
    closeness = np.zeros_like(depth, dtype=np.float64)
    closeness[surface] = (far - depth[surface]) / (far - near)
    colours = (heat_colours(closeness.reshape(-1)) * 255).round().astype(np.uint8)
    colours[~surface.reshape(-1)] = 0
    return colours.reshape(*depth.shape, 3)


def joints_picture(image: np.ndarray, record: dict) -> np.ndarray:
    canvas = Image.fromarray(image)
    draw = ImageDraw.Draw(canvas)
    for pixel, visible in zip(record["joints_pixel"], record["joints_visible"]):
        if pixel is None:
            continue
        u, v = pixel      # the pixel's top-left corner is (0, 0): PIL's convention too
        draw.ellipse([u - 3, v - 3, u + 3, v + 3], fill=SEEN if visible else HIDDEN)
    return np.asarray(canvas)


def figure(folder: Path, annotations: Path, frame: int, view: int) -> np.ndarray:
    data = json.loads(annotations.read_text())
    record = next(r for r in data["frames"] if r["index"] == frame and r["view"] == view)
    png = folder / record["file"]
    image = np.asarray(Image.open(png).convert("RGB"))
    mask = np.asarray(Image.open(png.with_name(png.stem + "_mask.png")))
    depth = np.load(png.with_name(png.stem + "_depth.npy"))
    panels = [image, np.repeat(mask[..., None], 3, axis=2), depth_picture(depth),
              joints_picture(image, record)]
    titles = [record["file"], "_mask.png", "_depth.npy (near yellow, far purple)",
              "joints_pixel (green: visible)"]
    return titled_sheet(panels, titles)


def titled_sheet(panels: list, titles: list[str]) -> np.ndarray:
    """(H, W, 3) uint8 panels of one size side by side, each under its title."""
    height, width = panels[0].shape[:2]
    font = ImageFont.load_default(size=13)
    band = 22
    sheet = Image.new("RGB", (width * len(panels), height + band), (255, 255, 255))
    draw = ImageDraw.Draw(sheet)
    for i, (panel, title) in enumerate(zip(panels, titles)):
        sheet.paste(Image.fromarray(panel), (i * width, band))
        draw.text((i * width + 6, 4), title, fill=(0, 0, 0), font=font)
    return np.asarray(sheet)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", default="ogre")
    parser.add_argument("--frame", type=int, default=3)
    parser.add_argument("--view", type=int, default=1)
    parser.add_argument("out", nargs="?", default=str(ROOT / "docs" / "images" /
                                                      "dataset_ogre.png"))
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        annotations = render(args.model, Path(tmp))
        sheet = figure(Path(tmp), annotations, args.frame, args.view)
    Image.fromarray(sheet).save(args.out, optimize=True)
    print(f"wrote {args.out}", file=sys.stderr)


if __name__ == "__main__":
    main()
