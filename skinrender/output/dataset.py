"""Dataset output: PNG frames with, beside each, what the frames carry and the dataset
asks for (depth ``frame_0000_depth.npy``, silhouette mask ``frame_0000_mask.png``, flow
``frame_0000_flow_forward.npy`` and ``_flow_backward.npy``, normals ``_normals.npy``,
part labels ``_parts.png``; the depth, the flow and the normals also in the formats the
field's loaders read, encoded by :mod:`.flowfiles` and :mod:`.depthfiles`, chosen in
:func:`companions`), in one folder or in ``view0/``, ``view1/``, ... for several
views, and the annotations JSON (:mod:`.annotations`) and the COCO file
(:mod:`..groundtruth.coco`), all published as one output: the frames and their files as
a PNG sequence is (:mod:`.sequence`), the JSON files last. If a rename fails, every move
is undone: the earlier dataset, or the new one, never a mix.
"""

from __future__ import annotations

import os
import sys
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


def _covered(frame) -> np.ndarray:
    """Where a frame's flow is defined from: the surface pass's pixels, else the mask's
    (the same pixels), else the depth's."""
    for covered in (frame.covered, frame.mask,
                    None if frame.depth is None else frame.depth > 0):
        if covered is not None:
            return covered
    raise SkinrenderError("a flow format that marks where the flow is defined needs the "
                          "frames rendered with it (render(..., flow_format=...))")


def _flow_files(fmt: str) -> list:
    """The forward and backward flow files of a flow format."""
    from . import flowfiles

    save, extension = {"npy": (None, ".npy"), "kitti": (flowfiles.save_kitti, ".png"),
                       "flo": (flowfiles.save_flo, ".flo")}[fmt]
    files = []
    for way in ("forward", "backward"):
        if save is None:
            write = lambda path, frame, way=way: _saved(save_npy, path,
                                                        getattr(frame, f"flow_{way}"))
        else:
            write = lambda path, frame, way=way: save(path, getattr(frame, f"flow_{way}"),
                                                       _covered(frame))
        files.append((f"_flow_{way}{extension}", "flow", write))
    return files


def companions(formats: dict | None = None) -> list:
    """What each companion file holds, in the order written: (suffix, the Dataset flag,
    how it is written from a Frame: ``write(path, frame)`` returns {notice: pixels}).
    ``formats``: the depth's, the flow's and the normals' (``depth_format``, ...:
    ``npy`` by default)."""
    from . import depthfiles

    formats = {**DEFAULT_FORMATS, **(formats or {})}
    depth = {"npy": (DEPTH_SUFFIX, lambda path, frame: _saved(save_npy, path, frame.depth)),
             "png16": ("_depth.png",
                       lambda path, frame: depthfiles.save_depth_png16(path, frame.depth)),
             "exr": ("_depth.exr",
                     lambda path, frame: depthfiles.save_depth_exr(path, frame.depth)),
             }[formats["depth_format"]]
    normals = {"npy": (NORMALS_SUFFIX, lambda path, frame: _saved(save_npy, path,
                                                                       frame.normals)),
               "png16": ("_normals.png", lambda path, frame:
                         depthfiles.save_normals_png16(path, frame.normals)),
               }[formats["normals_format"]]
    return [(depth[0], "depth", depth[1]),
            (MASK_SUFFIX, "mask", lambda path, frame: _saved(save_png, path,
                                                             mask_png(frame.mask))),
            *_flow_files(formats["flow_format"]),
            (normals[0], "normals", normals[1]),
            (PARTS_SUFFIX, "parts", lambda path, frame: _saved(save_labels, path,
                                                               frame.parts)),
            (INSTANCES_SUFFIX, "instances",
             lambda path, frame: _saved(save_instances, path, frame.instances))]


DEFAULT_FORMATS = {"depth_format": "npy", "flow_format": "npy", "normals_format": "npy"}


def _saved(save, path, array) -> dict:
    """Write a file that holds its array whole (no pixel counts to tell)."""
    save(path, array)
    return {}


def formats_of(dataset) -> dict:
    """The file formats a dataset (anything with ``depth_format``, ... or without them)
    asks for."""
    return {name: getattr(dataset, name, default) for name, default in DEFAULT_FORMATS.items()}


def save_instances(path: Path, instances: np.ndarray) -> None:
    """(H, W) uint16 instance ids as a 16-bit greyscale PNG."""
    save_labels(path, np.asarray(instances, dtype=np.uint16))


def save_amodal(k: int):
    """The writer of character k's amodal silhouette (a mask PNG)."""
    return lambda path, frame: _saved(save_png, path, mask_png(frame.characters[k].amodal))


def companion_suffixes(dataset) -> list[str]:
    """The suffixes of the files a dataset (anything with the flags ``depth``, ``mask``,
    ``flow``, ``normals``, ``parts``, ``instances``, the formats ``depth_format``, ...,
    and ``amodal``: how many characters' amodal silhouettes) writes beside each frame, in
    order."""
    return [suffix for suffix, flag, _ in companions(formats_of(dataset))
            if getattr(dataset, flag, False)] + \
        [AMODAL_SUFFIX.format(k) for k in range(int(getattr(dataset, "amodal", 0) or 0))]


# What each pixel count a writer returns means, for the notice at the end of the run.
NOTICES = {
    "flow clipped": "{n} pixels of flow past what KITTI's 16 bits hold (-512 to +511.98 "
                    "px) were clipped and marked undefined (B = 0)",
    "depth far": "{n} pixels of depth past 65.535 m were clipped to 65535 mm",
    "depth near": "{n} pixels of depth nearer than 0.5 mm were written as 1 mm (0 is no "
                  "surface)",
}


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
                 coco: str | os.PathLike | None = None, formats: dict | None = None,
                 shown: str | None = None, instances: bool = False, amodal: int = 0):
        flags = dict(depth=depth, mask=mask, flow=flow, normals=normals, parts=parts,
                     instances=instances)
        files = [(suffix, write) for suffix, flag, write in companions(formats)
                 if flags[flag]]
        files += [(AMODAL_SUFFIX.format(k), save_amodal(k)) for k in range(amodal)]
        self._writers = [write for _, write in files]
        self._needs_covered = flow and (formats or {}).get("flow_format", "npy") != "npy"
        self._counts: dict[str, list[int]] = {}     # notice -> [pixels, frames]
        self._paths = {"annotations": None if annotations is None else Path(annotations),
                       "coco": None if coco is None else Path(coco)}
        self._files: dict[str, object] = {}
        self._joint_names = joint_names
        self._shown = shown
        self._scene = False
        for path in self._paths.values():
            if path is not None:
                check_not_folder(path)
        super().__init__(target, [suffix for suffix, _ in files], by_view)

    def append(self, frame) -> None:
        """Stage one Frame's image and the files beside it, and add its records."""
        if self._needs_covered:
            _covered(frame)          # refused here, not in the writing thread
        writers = [lambda path: save_png(path, frame.image)]
        writers += [lambda path, write=write: self._count(write(path, frame))
                    for write in self._writers]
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

    def _count(self, counts: dict) -> None:
        """Add one file's pixel counts (called in the writing thread only)."""
        for name, pixels in counts.items():
            if pixels:
                total = self._counts.setdefault(name, [0, 0])
                total[0] += pixels
                total[1] += 1

    def close(self) -> None:
        super().close()
        where = os.fspath(self.folder) if self._shown is None else self._shown.rstrip("/")
        where = where if not self.by_view or self._shown is not None else f"{where}/view*"
        for name, (pixels, files) in self._counts.items():
            told = NOTICES[name].format(n=pixels)
            print(f"skinrender: note: {where}: {told}, in {files} "
                  f"file{'s' * (files > 1)}", file=sys.stderr)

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
