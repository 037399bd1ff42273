"""The annotations file: one JSON document for a whole dataset run, streamed frame by frame
into a hidden temporary beside its name (memory stays flat in the number of frames) and
put in place by the dataset writer with the frames.

    {"image_size": [W, H], "joint_names": [...], "frames": [{...}, ...]}

Each frame's record is :func:`record`; the README documents every field.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from ..annotations import intrinsics, project, to_camera, world_to_camera
from .atomic import cannot_write, check_not_folder, discard, temporary_beside


def record(frame, size: tuple[int, int], file: str) -> dict:
    """The annotations of one Frame (with its joints, their visibility and the bounds) of
    an image of ``size`` (width, height) saved as ``file``: plain lists and numbers."""
    to_cam = world_to_camera(frame.camera.pose)
    yfov = frame.camera.yfov
    fx, fy, cx, cy = intrinsics(size, yfov)
    entry = {"index": frame.index, "view": frame.view, "file": file, "time": frame.time,
             "t": frame.t,
             "camera": {"fx": fx, "fy": fy, "cx": cx, "cy": cy,
                        "world_to_camera": to_cam.tolist()}}
    if frame.joints_world is not None:
        entry.update(_joints(frame.joints_world, frame.joints_visible, to_cam, size, yfov))
        entry["bbox_world"] = np.asarray(frame.bbox_world, dtype=np.float64).tolist()
    scene = frame.info is not None and frame.info.characters is not None
    if scene and frame.characters is not None:
        entry["characters"] = [_character(c, frame, to_cam, size, yfov)
                               for c in frame.characters]
    entry.update(frame.variation or {})
    return entry


def _joints(joints_world, joints_visible, to_cam, size, yfov) -> dict:
    camera_points = to_camera(joints_world, to_cam)
    pixels = project(camera_points, size, yfov)
    return {"joints_world": np.asarray(joints_world, dtype=np.float64).tolist(),
            "joints_camera": camera_points.tolist(),
            # null for a joint behind the camera, which has no pixel
            "joints_pixel": [p.tolist() if np.isfinite(p).all() else None for p in pixels],
            "joints_visible": [bool(v) for v in joints_visible]}


def _character(character, frame, to_cam, size, yfov) -> dict:
    """One character's record in a scene's frame: its joints, bounds, its pixels' box
    [x, y, w, h] (None where none shows) and its visible fraction."""
    from ..groundtruth import rle

    entry = {"index": character.index,
             **_joints(character.joints_world, character.joints_visible, to_cam, size, yfov),
             "bbox_world": np.asarray(character.bbox_world, dtype=np.float64).tolist()}
    if frame.instances is not None:
        mask = frame.instances == character.index + 1
        entry["bbox"] = rle.box(mask) if mask.any() else None
        entry["pixels"] = int(mask.sum())
    if character.amodal is not None:
        entry["visible_fraction"] = character.visible_fraction
    return entry


class AnnotationFile:
    """The JSON document being written; ``publish`` renames it into place."""

    def __init__(self, path: str | os.PathLike, size: tuple[int, int], joint_names,
                 header: dict | None = None):
        self.path, self.size = Path(path), size
        check_not_folder(self.path)
        self.tmp = temporary_beside(self.path)
        self._count = 0
        fields = "".join(f"{json.dumps(key)}: {json.dumps(value, ensure_ascii=False)}, "
                         for key, value in (header or {}).items())
        try:
            self._file = open(self.tmp, "w", encoding="utf-8")
            self._file.write(f'{{"image_size": {json.dumps(list(size))}, "joint_names": '
                             f'{json.dumps(list(joint_names), ensure_ascii=False)}, '
                             f'{fields}"frames": [\n')
        except OSError as e:
            self.discard()
            raise cannot_write(self.path, e) from None

    def add(self, frame, file: str) -> None:
        """Append the record of one Frame saved as ``file``."""
        text = json.dumps(record(frame, self.size, file), allow_nan=False)
        try:
            self._file.write((",\n" if self._count else "") + text)
        except OSError as e:
            raise cannot_write(self.path, e) from None
        self._count += 1

    def finish(self) -> None:
        """Close the document; it waits under its temporary name."""
        try:
            self._file.write("\n]}\n")
            self._file.close()
        except OSError as e:
            raise cannot_write(self.path, e) from None

    def publish(self) -> None:
        """Put the finished document in place (an OSError is the caller's to undo)."""
        os.replace(self.tmp, self.path)

    def discard(self) -> None:
        """Drop the document: its file closed (its buffered text, which a full disk may
        refuse to flush once more, is dropped with it) and removed."""
        file = getattr(self, "_file", None)
        if file is not None and not file.closed:
            try:
                file.close()
            except OSError:       # the flush failed, and close() closed the file anyway
                pass
        discard(self.tmp)
