"""The comparison sheet: a model's key poses (or instants of a clip) skinned with LBS and
with DQS side by side, and the weights view with the skeleton, one labelled row per pose,
one camera for all."""

from __future__ import annotations

import numpy as np

from .animation import LocalPose, PoseSequence, Timeline
from .scene.framing import frame_camera
from .scene.frames import Shot, render_frames
from .looks import ALL_JOINTS, View
from .model import Model
from .overlays import joint_colours
from .scene.single import key_pose_walk
from .posing import Poser

# (column title, skinning method, weights view with the skeleton?)
COLUMNS = (("LBS", "lbs", False), ("DQS", "dqs", False),
           ("weights + skeleton (DQS)", "dqs", True))
BACKGROUND = (255, 255, 255)
TEXT = (0, 0, 0)
RULE = (200, 200, 200)
CLIP_ROWS = 4


def compared_poses(model: Model, clip=None) -> tuple[list[str], LocalPose, tuple | None]:
    """The sheet's rows: (titles, their local poses, the (clip, timeline) to frame).

    A model with key poses shows each but the rest pose (where both methods agree), or
    the rest pose alone; otherwise CLIP_ROWS instants spread over ``clip`` (the first
    clip by default), or the bind pose of a model without clips.
    """
    skeleton = model.skeleton
    if clip is None and model.pose_count:
        numbers = list(range(2, model.pose_count + 1)) or [1]
        poses = LocalPose.of_rotations(skeleton, model.key_poses[[k - 1 for k in numbers]])
        walk = key_pose_walk(model)
        return ([f"pose {k}" for k in numbers], poses,
                None if walk is None else (walk, Timeline.walk(walk, 1)))
    clip = clip or (model.clips[0] if model.clips else None)
    if clip is None:
        return ["bind pose"], LocalPose.rest(skeleton), None
    times = np.linspace(0.0, clip.duration, CLIP_ROWS, endpoint=False)
    return ([f"{t:.3g} s" for t in times], clip.sample(skeleton, times),
            (clip, Timeline.play(clip)))


def render_cells(model: Model, size: tuple[int, int], backend: str = "auto", clip=None,
                 material: str = "model",
                 ssaa: int = 1) -> tuple[list[str], list[list[np.ndarray]]]:
    """Row titles and (rows, columns) of (H, W, 3) uint8 images, columns as COLUMNS
    (the skinning columns in ``material``, every cell supersampled ``ssaa`` times)."""
    titles, poses, framed_with = compared_poses(model, clip)
    rows = PoseSequence(poses, framed_with)
    timeline = Timeline(frames=len(poses), step=1.0, duration=rows.duration)
    posers = [Poser(model, method) for method in ("lbs", "dqs")]
    camera = frame_camera(posers, rows, timeline, size[0] / size[1])
    columns = []
    for _title, method, weights_view in COLUMNS:
        view = View(size=size, backend=backend, method=method, skeleton=weights_view,
                    weights=ALL_JOINTS if weights_view else None, material=material,
                    ssaa=ssaa)
        columns.append([frame.image for frame in
                        render_frames(Shot(model, rows, timeline, view, camera))])
    return titles, [list(row) for row in zip(*columns)]


def compare_sheet(model: Model, size: tuple[int, int] = (320, 240),
                  backend: str = "auto", clip=None, material: str = "model",
                  ssaa: int = 1) -> np.ndarray:
    """The labelled sheet as one (H, W, 3) uint8 image; ``size`` is each cell's (w, h)."""
    legend = list(zip(model.joint_names, joint_colours(model.joint_count)))
    titles, cells = render_cells(model, size, backend, clip, material, ssaa)
    return assemble_sheet(cells, model.name, [title for title, _, _ in COLUMNS], titles,
                          legend)


def assemble_sheet(cells: list[list[np.ndarray]], title: str, column_titles: list[str],
                   row_titles: list[str], legend: list[tuple[str, np.ndarray]] = ()) -> np.ndarray:
    """Lay out equal-sized (H, W, 3) cells under a title band and a column-title band,
    each cell captioned with its row's title in its top-left corner, and below them the
    legend: (name, (3,) colour in [0, 1]) swatches, wrapped to the sheet's width."""
    from PIL import Image, ImageDraw, ImageFont

    height, width = cells[0][0].shape[:2]
    font = ImageFont.load_default(size=max(10, height // 14))
    band = round(1.8 * font.size)
    grid_bottom = 2 * band + height * len(cells)
    sheet_width = width * len(column_titles)
    entries = _legend_layout(legend, font, sheet_width, band)
    legend_height = (max(y for _, _, y in entries) + band) if entries else 0
    sheet = Image.new("RGB", (sheet_width, grid_bottom + legend_height), BACKGROUND)
    draw = ImageDraw.Draw(sheet)
    for (name, colour), x, y in entries:
        swatch = font.size
        top = grid_bottom + y + (band - swatch) // 2
        draw.rectangle([x, top, x + swatch, top + swatch],
                       fill=tuple(int(round(255 * c)) for c in colour))
        _centred_text(draw, name, (x + swatch + font.size // 3, grid_bottom + y,
                                   x + swatch + font.size // 3 + round(draw.textlength(name, font=font)),
                                   grid_bottom + y + band), font)
    _centred_text(draw, f"{title}: linear blend (LBS) vs dual quaternion skinning (DQS)",
                  (0, 0, sheet.width, band), font)
    for c, column_title in enumerate(column_titles):
        _centred_text(draw, column_title, (c * width, band, (c + 1) * width, 2 * band), font)
    for r, (row, row_title) in enumerate(zip(cells, row_titles)):
        top = 2 * band + r * height
        for c, cell in enumerate(row):
            sheet.paste(Image.fromarray(cell), (c * width, top))
            draw.text((c * width + font.size // 2, top + font.size // 3), row_title,
                      fill=TEXT, font=font)
        draw.line([(0, top), (sheet.width, top)], fill=RULE)
    for c in range(1, len(column_titles)):
        draw.line([(c * width, band), (c * width, grid_bottom)], fill=RULE)
    if entries:
        draw.line([(0, grid_bottom), (sheet.width, grid_bottom)], fill=RULE)
    return np.asarray(sheet)


def _legend_layout(legend, font, sheet_width: int, band: int) -> list[tuple]:
    """((name, colour), x, y) of each legend entry, wrapped into lines ``band`` high."""
    from PIL import Image, ImageDraw

    measure = ImageDraw.Draw(Image.new("RGB", (1, 1)))
    margin = font.size // 2
    x, y, placed = margin, 0, []
    for entry in legend:
        entry_width = font.size * 2 + round(measure.textlength(entry[0], font=font))
        if x > margin and x + entry_width > sheet_width - margin:
            x, y = margin, y + band
        placed.append((entry, x, y))
        x += entry_width + font.size
    return placed


def _centred_text(draw, text: str, box: tuple[int, int, int, int], font) -> None:
    left, top, right, bottom = draw.textbbox((0, 0), text, font=font)
    x = box[0] + (box[2] - box[0] - (right - left)) / 2 - left
    y = box[1] + (box[3] - box[1] - (bottom - top)) / 2 - top
    draw.text((x, y), text, fill=TEXT, font=font)
