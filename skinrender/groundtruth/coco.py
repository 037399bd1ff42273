"""The COCO keypoint-detection file: one category (the model) whose keypoints are its
joints, one image per frame and view, one annotation per image, as pycocotools reads it
(and mmpose, detectron2 and most training code through it).

Conventions (COCO's, not the rest of skinrender's): keypoints are pixel indices, the top
left pixel's centre at (0, 0), so x = joints_pixel u - 0.5, y = v - 0.5; visibility 2
where joints_visible, 1 in the image but hidden, 0 (with x = y = 0) outside it or
behind the camera; ``skeleton`` pairs are 1-based, each joint with its parent;
``segmentation`` is the mask's compressed RLE (:mod:`.rle`), ``area`` its pixel count,
``bbox`` pycocotools' toBbox of it: [first column, first row, columns, rows].

:class:`CocoFile` streams: images go to the document as they come, annotations to a
second hidden file, joined at the end, so memory stays flat in the number of frames; the
document waits under a temporary name until the dataset is published.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import numpy as np

from . import rle

CATEGORY_ID = 1


def category(name: str, joint_names, joint_parents) -> dict:
    """The one category: (J,) joint names and (J,) parents (-1 for a root)."""
    skeleton = [[int(j) + 1, int(p) + 1] for j, p in enumerate(joint_parents) if p >= 0]
    return {"id": CATEGORY_ID, "name": name, "supercategory": name,
            "keypoints": list(joint_names), "skeleton": skeleton}


def keypoints(pixels: np.ndarray, visible: np.ndarray, size: tuple[int, int]) -> list[float]:
    """(J, 2) joints_pixel (NaN for a joint behind the camera), (J,) joints_visible and
    the image's (width, height) -> COCO's flat [x, y, v] * J."""
    width, height = size
    pixels = np.asarray(pixels, dtype=np.float64)
    finite = np.isfinite(pixels).all(axis=1)
    inside = finite.copy()
    inside[finite] = ((pixels[finite] >= 0) & (pixels[finite] < (width, height))).all(axis=1)
    flag = np.where(np.asarray(visible, dtype=bool) & inside, 2, np.where(inside, 1, 0))
    xy = np.where(inside[:, None], np.nan_to_num(pixels) - 0.5, 0.0)
    out = np.column_stack([xy, flag.astype(np.float64)])
    return [float(v) if i % 3 < 2 else int(v) for i, v in enumerate(out.reshape(-1))]


def annotation(image_id: int, annotation_id: int, mask: np.ndarray, points: list) -> dict:
    """One object: (H, W) bool mask, COCO keypoints from :func:`keypoints`."""
    mask = np.asarray(mask, dtype=bool)
    return {"id": annotation_id, "image_id": image_id, "category_id": CATEGORY_ID,
            "keypoints": points, "num_keypoints": sum(1 for v in points[2::3] if v > 0),
            "bbox": rle.box(mask), "area": int(mask.sum()),
            "segmentation": rle.encode(mask), "iscrowd": 0}


def scene_categories(characters) -> tuple[list, list]:
    """A scene's categories, one per model its characters show (by model and joints), and
    each character's category id."""
    categories, ids, seen = [], [], {}
    for c in characters:
        key = (c["model"], tuple(c["joint_names"]))
        if key not in seen:
            seen[key] = len(categories) + 1
            entry = category(c["name"], c["joint_names"], c["joint_parents"])
            entry["id"] = seen[key]
            categories.append(entry)
        ids.append(seen[key])
    return categories, ids


class CocoFile:
    """The COCO document being written beside ``path`` (a .json); ``publish`` renames
    it into place. size: (width, height); name: the model's (the category's name);
    joint_names, joint_parents: the model's (J,) joints and (J,) parents."""

    def __init__(self, path: str | os.PathLike, size: tuple[int, int], name: str,
                 joint_names, joint_parents, characters=None):
        from ..output.atomic import cannot_write, check_not_folder, temporary_beside

        self.path, self.size = Path(path), size
        check_not_folder(self.path)
        self.tmp = temporary_beside(self.path)
        self.tmp_annotations = None
        self._images = self._annotations = None
        self._count = self._annotation_count = 0
        self._categories = None
        if characters is None:
            categories = [category(name, joint_names, joint_parents)]
        else:      # a scene: a category per model, its characters' annotations in it
            categories, self._categories = scene_categories(characters)
        head = {"info": {"description": f"skinrender: {name}"}, "licenses": [],
                "categories": categories}
        try:
            self.tmp_annotations = temporary_beside(self.path)
            self._images = open(self.tmp, "w", encoding="utf-8")
            self._annotations = open(self.tmp_annotations, "w", encoding="utf-8")
            self._images.write(json.dumps(head, ensure_ascii=False)[:-1] + ', "images": [\n')
        except OSError as e:
            self.discard()
            raise cannot_write(self.path, e) from None

    def add(self, file: str | os.PathLike, mask: np.ndarray, joints_pixel, joints_visible,
            **extra) -> None:
        """One image: ``file`` (its path, made relative to the JSON's folder), its (H, W)
        mask, (J, 2) joints_pixel (NaN where none) and (J,) joints_visible; ``extra``
        keys (frame, view, ...) go into the image's record as given."""
        from ..output.atomic import cannot_write

        self._count += 1
        width, height = self.size
        name = os.path.relpath(os.path.abspath(file), os.path.abspath(self.path.parent))
        image = {"id": self._count, "file_name": Path(name).as_posix(), "width": width,
                 "height": height, **extra}
        points = keypoints(joints_pixel, joints_visible, self.size)
        record = annotation(self._count, self._count, mask, points)
        separator = ",\n" if self._count > 1 else ""
        try:
            self._images.write(separator + json.dumps(image, ensure_ascii=False,
                                                      allow_nan=False))
            self._annotations.write(separator + json.dumps(record, allow_nan=False))
        except OSError as e:
            raise cannot_write(self.path, e) from None

    def add_characters(self, file: str | os.PathLike, shown, **extra) -> None:
        """One image of a scene: ``shown`` (a Frame with ``instances`` and
        ``characters``); one annotation per character that shows any pixel, its mask
        exactly its instance's pixels, ``track_id`` its index in the scene."""
        from ..output.atomic import cannot_write

        self._count += 1
        width, height = self.size
        name = os.path.relpath(os.path.abspath(file), os.path.abspath(self.path.parent))
        image = {"id": self._count, "file_name": Path(name).as_posix(), "width": width,
                 "height": height, **extra}
        records = []
        for character in shown.characters:
            mask = shown.instances == character.index + 1
            if not mask.any():
                continue
            self._annotation_count += 1
            points = keypoints(shown.camera.project(character.joints_world),
                               character.joints_visible, self.size)
            record = annotation(self._count, self._annotation_count, mask, points)
            record["category_id"] = self._categories[character.index]
            record["track_id"] = character.index
            records.append(record)
        try:
            self._images.write((",\n" if self._count > 1 else "")
                               + json.dumps(image, ensure_ascii=False, allow_nan=False))
            first = self._annotation_count - len(records) == 0
            for i, record in enumerate(records):
                self._annotations.write(("" if first and i == 0 else ",\n")
                                        + json.dumps(record, allow_nan=False))
        except OSError as e:
            raise cannot_write(self.path, e) from None

    def finish(self) -> None:
        """Join the two halves; the document waits under its temporary name."""
        from ..output.atomic import cannot_write, discard

        try:
            self._annotations.close()
            self._images.write('\n], "annotations": [\n')
            with open(self.tmp_annotations, encoding="utf-8") as part:
                shutil.copyfileobj(part, self._images)
            self._images.write("\n]}\n")
            self._images.close()
        except OSError as e:
            raise cannot_write(self.path, e) from None
        discard(self.tmp_annotations)

    def publish(self) -> None:
        """Put the finished document in place (an OSError is the caller's to undo)."""
        os.replace(self.tmp, self.path)

    def discard(self) -> None:
        from ..output.atomic import discard

        for file in (self._images, self._annotations):
            if file is not None and not file.closed:
                try:
                    file.close()
                except OSError:       # the flush failed (a full disk); it is closed anyway
                    pass
        discard(self.tmp)
        if self.tmp_annotations is not None:
            discard(self.tmp_annotations)
