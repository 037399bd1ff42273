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
    fx, fy, cx, cy = intrinsics(size)
    camera_points = to_camera(frame.joints_world, to_cam)
    pixels = project(camera_points, size)
    return {"index": frame.index, "view": frame.view, "file": file, "time": frame.time,
            "t": frame.t,
            "camera": {"fx": fx, "fy": fy, "cx": cx, "cy": cy,
                       "world_to_camera": to_cam.tolist()},
            "joints_world": np.asarray(frame.joints_world, dtype=np.float64).tolist(),
            "joints_camera": camera_points.tolist(),
            # null for a joint behind the camera, which has no pixel
            "joints_pixel": [p.tolist() if np.isfinite(p).all() else None for p in pixels],
            "joints_visible": [bool(v) for v in frame.joints_visible],
            "bbox_world": np.asarray(frame.bbox_world, dtype=np.float64).tolist(),
            **(frame.variation or {})}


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
