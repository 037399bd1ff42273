"""Dataset output: PNG frames with, beside each, its depth (``frame_0000_depth.npy``) and
silhouette mask (``frame_0000_mask.png``), in one folder or in ``view0/``, ``view1/``, ...
for several views, and the annotations JSON (:mod:`.annotations`), all published as one
output: the frames and their files as a PNG sequence is (:mod:`.sequence`), the JSON
last. If a rename fails, every move is undone: the earlier dataset, or the new one, never
a mix.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..errors import SkinrenderError
from .annotations import AnnotationFile
from .atomic import cannot_write, check_not_folder
from .png import save_png
from .sequence import StagedSequence

DEPTH_SUFFIX = "_depth.npy"
MASK_SUFFIX = "_mask.png"


def mask_png(mask: np.ndarray) -> np.ndarray:
    """(H, W) bool mask -> (H, W) uint8: 255 where the model is, else 0."""
    return np.where(mask, 255, 0).astype(np.uint8)


def save_npy(path: Path, array: np.ndarray) -> None:
    """An array as a float32 .npy file. Made in memory and written by Python: numpy's own
    writing to a file reports a short write without its errno (a full disk as "3072
    requested and 992 written")."""
    import io

    buffer = io.BytesIO()
    np.save(buffer, np.ascontiguousarray(array, dtype=np.float32))
    path.write_bytes(buffer.getvalue())


class DatasetWriter(StagedSequence):
    """Frames (:class:`..frames.Frame`) and what comes with them, for every view.

    target: a folder (``frame_%04d.png`` in it) or a ``%d`` pattern ending ``.png``;
    by_view: put view i's files in ``view<i>/`` under the pattern's folder; depth, mask:
    write them beside each frame; annotations: the JSON's path, or None; joint_names: the
    model's, in the joints' order (default: the frames' ``info``). The JSON's image size
    is the first frame's.
    """

    def __init__(self, target: str | os.PathLike, *, by_view: bool, depth: bool, mask: bool,
                 annotations: str | os.PathLike | None, joint_names=None):
        self.depth, self.mask = depth, mask
        self._annotations = None
        self._annotations_path = None if annotations is None else Path(annotations)
        self._joint_names = joint_names
        if self._annotations_path is not None:
            check_not_folder(self._annotations_path)
        companions = [DEPTH_SUFFIX] * depth + [MASK_SUFFIX] * mask
        super().__init__(target, companions, by_view)

    def append(self, frame) -> None:
        """Stage one Frame's image, depth and mask, and add its annotations."""
        writers = [lambda path: save_png(path, frame.image)]
        if self.depth:
            writers.append(lambda path: save_npy(path, frame.depth))
        if self.mask:
            writers.append(lambda path: save_png(path, mask_png(frame.mask)))
        names = self.stage(frame.view, writers)
        if self._annotations_path is not None:
            if self._annotations is None:
                self._annotations = self._open_annotations(frame)
            file = names[0] if not self.by_view else f"view{frame.view}/{names[0]}"
            self._annotations.add(frame, file)

    def _open_annotations(self, frame) -> AnnotationFile:
        height, width = frame.image.shape[:2]
        names = self._joint_names
        if names is None:
            names = () if frame.info is None else frame.info.joint_names
        return AnnotationFile(self._annotations_path, (width, height), names)

    def close(self) -> None:
        """Publish everything in place of the earlier dataset (see the module docstring)."""
        if self._annotations_path is not None:
            if self._annotations is None:
                raise SkinrenderError(f"{self._annotations_path}: no frames to annotate")
            self._annotations.finish()
            if self._annotations.path.is_dir():
                raise cannot_write(self._annotations.path, IsADirectoryError(21, os.strerror(21)))
        super().close()

    def _last(self) -> Path | None:
        return None if self._annotations is None else self._annotations.path

    def _publish_last(self) -> None:
        self._annotations.publish()

    def _discard_last(self) -> None:
        if self._annotations is not None:
            self._annotations.discard()
