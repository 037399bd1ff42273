"""Dataset output: PNG frames with, beside each, what the frames carry and the dataset
asks for (depth ``frame_0000_depth.npy``, silhouette mask ``frame_0000_mask.png``, flow
``frame_0000_flow_forward.npy`` and ``_flow_backward.npy``, normals ``_normals.npy``,
part labels ``_parts.png``), in one folder or in ``view0/``, ``view1/``, ... for several
views, and the annotations JSON (:mod:`.annotations`) and the COCO file
(:mod:`..groundtruth.coco`), all published as one output: the frames and their files as
a PNG sequence is (:mod:`.sequence`), the JSON files last. If a rename fails, every move
is undone: the earlier dataset, or the new one, never a mix.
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
FLOW_FORWARD_SUFFIX = "_flow_forward.npy"
FLOW_BACKWARD_SUFFIX = "_flow_backward.npy"
NORMALS_SUFFIX = "_normals.npy"
PARTS_SUFFIX = "_parts.png"
INSTANCES_SUFFIX = "_instances.png"
AMODAL_SUFFIX = "_amodal_{}.png"


def mask_png(mask: np.ndarray) -> np.ndarray:
    """(H, W) bool mask -> (H, W) uint8: 255 where the model is, else 0."""
    return np.where(mask, 255, 0).astype(np.uint8)


def save_npy(path: Path, array: np.ndarray) -> None:
    """An array as a float32 .npy file (``numpy.load`` reads it), written by Python from
    the array's own memory: numpy's own writing to a file reports a short write without
    its errno (a full disk as "3072 requested and 992 written")."""
    array = np.ascontiguousarray(array, dtype=np.float32)
    with open(path, "wb") as f:
        np.lib.format.write_array_header_1_0(f, np.lib.format.header_data_from_array_1_0(array))
        f.write(memoryview(array).cast("B"))


def save_labels(path: Path, labels: np.ndarray) -> None:
    from ..groundtruth.parts import write_labels

    write_labels(path, labels)


# What each companion file holds: (suffix, the Dataset flag, how it is written from a Frame).
COMPANIONS = (
    (DEPTH_SUFFIX, "depth", lambda path, frame: save_npy(path, frame.depth)),
    (MASK_SUFFIX, "mask", lambda path, frame: save_png(path, mask_png(frame.mask))),
    (FLOW_FORWARD_SUFFIX, "flow", lambda path, frame: save_npy(path, frame.flow_forward)),
    (FLOW_BACKWARD_SUFFIX, "flow", lambda path, frame: save_npy(path, frame.flow_backward)),
    (NORMALS_SUFFIX, "normals", lambda path, frame: save_npy(path, frame.normals)),
    (PARTS_SUFFIX, "parts", lambda path, frame: save_labels(path, frame.parts)),
    (INSTANCES_SUFFIX, "instances", lambda path, frame: save_instances(path, frame.instances)),
)


def save_instances(path: Path, instances: np.ndarray) -> None:
    """(H, W) uint16 instance ids as a 16-bit greyscale PNG."""
    save_labels(path, np.asarray(instances, dtype=np.uint16))


def save_amodal(k: int):
    """The writer of character k's amodal silhouette (a mask PNG)."""
    return lambda path, frame: save_png(path, mask_png(frame.characters[k].amodal))


def companion_suffixes(dataset) -> list[str]:
    """The suffixes of the files a dataset (anything with the flags ``depth``, ``mask``,
    ``flow``, ``normals``, ``parts``, ``instances``, and ``amodal``: how many characters'
    amodal silhouettes) writes beside each frame, in order."""
    return [suffix for suffix, flag, _ in COMPANIONS if getattr(dataset, flag, False)] + \
        [AMODAL_SUFFIX.format(k) for k in range(int(getattr(dataset, "amodal", 0) or 0))]


class DatasetWriter(StagedSequence):
    """Frames (:class:`..frames.Frame`) and what comes with them, for every view.

    target: a folder (``frame_%04d.png`` in it) or a ``%d`` pattern ending ``.png``;
    by_view: put view i's files in ``view<i>/`` under the pattern's folder; depth, mask,
    flow, normals, parts: write them beside each frame; annotations, coco: the JSON
    files' paths, or None; joint_names: the model's, in the joints' order (default: the
    frames' ``info``). The JSON files' image size is the first frame's.
    """

    def __init__(self, target: str | os.PathLike, *, by_view: bool, depth: bool, mask: bool,
                 annotations: str | os.PathLike | None, joint_names=None,
                 flow: bool = False, normals: bool = False, parts: bool = False,
                 coco: str | os.PathLike | None = None, instances: bool = False,
                 amodal: int = 0):
        flags = dict(depth=depth, mask=mask, flow=flow, normals=normals, parts=parts,
                     instances=instances)
        self._writers = [write for _, flag, write in COMPANIONS if flags[flag]] + \
            [save_amodal(k) for k in range(amodal)]
        self._paths = {"annotations": None if annotations is None else Path(annotations),
                       "coco": None if coco is None else Path(coco)}
        self._files: dict[str, object] = {}
        self._joint_names = joint_names
        self._scene = False
        for path in self._paths.values():
            if path is not None:
                check_not_folder(path)
        super().__init__(target, [suffix for suffix, flag, _ in COMPANIONS if flags[flag]]
                         + [AMODAL_SUFFIX.format(k) for k in range(amodal)], by_view)

    def append(self, frame) -> None:
        """Stage one Frame's image and the files beside it, and add its records."""
        writers = [lambda path: save_png(path, frame.image)]
        writers += [lambda path, write=write: write(path, frame) for write in self._writers]
        names = self.stage(frame.view, writers)
        if not any(self._paths.values()):
            return
        if not self._files:
            self._open(frame)
        file = names[0] if not self.by_view else f"view{frame.view}/{names[0]}"
        if "annotations" in self._files:
            self._files["annotations"].add(frame, file)
        if "coco" in self._files:
            final = self.folder / file
            if self._scene:
                self._files["coco"].add_characters(final, frame, frame=frame.index,
                                                   view=frame.view)
            else:
                self._files["coco"].add(final, frame.mask, frame.joints_pixel,
                                        frame.joints_visible, frame=frame.index,
                                        view=frame.view)

    def _open(self, frame) -> None:
        """The JSON files, begun at the first frame (its size, the render's names)."""
        height, width = frame.image.shape[:2]
        info = frame.info
        self._scene = info is not None and info.characters is not None
        names = self._joint_names
        if names is None:
            names = () if info is None else info.joint_names
        try:
            if self._paths["annotations"] is not None:
                self._files["annotations"] = AnnotationFile(
                    self._paths["annotations"], (width, height), names,
                    header=None if info is None else info.header())
            if self._paths["coco"] is not None:
                from ..groundtruth.coco import CocoFile

                self._files["coco"] = CocoFile(
                    self._paths["coco"], (width, height), "model" if info is None
                    else info.model, names, () if info is None else info.joint_parents,
                    characters=info.characters if self._scene else None)
        except BaseException:
            self._discard_last()
            raise

    def _before_publishing(self) -> None:
        """Finish the JSON files (after the frames' files: one order of writes, so that
        a full disk fails at one place)."""
        for name, path in self._paths.items():
            if path is None:
                continue
            if name not in self._files:
                raise SkinrenderError(f"{path}: no frames to annotate")
            self._files[name].finish()
            if path.is_dir():
                raise cannot_write(path, IsADirectoryError(21, os.strerror(21)))

    def _last(self) -> list:
        return list(self._files.values())
