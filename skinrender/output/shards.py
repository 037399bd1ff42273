"""WebDataset shards: a dataset's frames as tar files of ``shard_size`` samples each, one
sample per frame and view, with an index JSON beside them.

A sample's key is ``view<v>/<frame name>`` (``view0/frame_0007``); its members are the
files the dataset writer makes for that frame and view, named by what follows the
frame's name (``frame_0007.png`` -> ``png``, ``frame_0007_depth.npy`` -> ``depth.npy``,
``_mask.png`` -> ``mask.png``, ``_flow_forward.npy`` ...), whatever files that writer
makes, and ``json``, the frame's annotation record (:func:`.annotations.record`, or its
index, view and time where the render has no joints). Samples go in the order the frames
come (frame by frame, each frame's views in order).

The tar files are written with :mod:`tarfile`, every header fixed (mtime 0, uid and gid
0, no user or group names, mode 0644), so the same run gives the same bytes. Each shard
is finished locally and then put whole in its store (:mod:`.stores`); the objects of an
earlier run with more shards are deleted, then the index goes, then the JSON files.

The index, ``<pattern's text before the number>index.json`` (``shard-index.json``):

    {"format": "webdataset", "shard_size": 1000, "samples": 1234, "members": ["png", ...],
     "shards": [{"name": "shard-000000.tar", "samples": 1000, "first": "view0/frame_0000",
                 "last": "view1/frame_0499", "bytes": 123456, "sha256": "..."}, ...]}
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import re
import tarfile
from pathlib import Path

from .. import stopping
from .targets import number_regex, split_pattern
from .uploads import StagedWriter, upload_all

MTIME = 0          # every header's: the same run gives the same bytes


def index_name(pattern: str) -> str:
    """The index beside shards named by ``pattern``: ``shard-%06d.tar`` -> ``shard-index.json``."""
    return split_pattern(pattern)[0] + "index.json"


def member_name(stem: str, file_name: str) -> str:
    """A file's member in its sample: what follows the frame's name, less the ``.`` or
    ``_`` between (``frame_0007`` and ``frame_0007_depth.npy`` -> ``depth.npy``)."""
    rest = file_name[len(stem):] if file_name.startswith(stem) else file_name
    return rest[1:] if rest[:1] in (".", "_") else rest


def tar_info(name: str, size: int) -> tarfile.TarInfo:
    info = tarfile.TarInfo(name)
    info.size, info.mtime, info.mode = size, MTIME, 0o644
    info.uid = info.gid = 0
    info.uname = info.gname = ""
    return info


def frame_record(frame) -> bytes:
    """The ``json`` member of a frame's sample."""
    from .annotations import record

    height, width = frame.image.shape[:2]
    if frame.joints_world is not None and frame.camera is not None:
        data = record(frame, (width, height), "")
        data.pop("file")
    else:
        data = {"index": frame.index, "view": frame.view, "time": frame.time, "t": frame.t}
    return json.dumps(data, ensure_ascii=False, sort_keys=False).encode("utf-8")


class ShardWriter(StagedWriter):
    """Frames to shards: ``inner``, a dataset writer with view folders into
    ``staging / "frames"``; the shards go to ``store`` under ``pattern`` (its name,
    ``shard-%06d.tar``), ``shard_size`` samples each; ``after``: the uploads of the
    annotations and COCO files (:class:`.uploads.Upload`), put after the index."""

    def __init__(self, inner, staging: Path, store, pattern: str, shard_size: int,
                 after=()):
        super().__init__(inner, staging)
        self.store = store
        self.pattern, self.shard_size, self.after = pattern, shard_size, list(after)
        self._counts: dict[int, int] = {}
        self._samples: list[tuple[int, int, bytes]] = []     # (view, number, json)

    def append(self, frame) -> None:
        super().append(frame)
        number = self._counts.get(frame.view, 0)
        self._counts[frame.view] = number + 1
        self._samples.append((frame.view, number, frame_record(frame)))

    def publish(self) -> None:
        """The frames' files are finished in staging: shard them into the store."""
        with stopping.publishing():
            stopping.mark_written()
            shards = [self._put_shard(k, self._samples[start:start + self.shard_size])
                      for k, start in enumerate(range(0, len(self._samples),
                                                      self.shard_size))]
            self._delete_stale(len(shards))
            self._put_index(shards)
            upload_all(self.after)

    def _sample_files(self, view: int, number: int) -> tuple[str, list[tuple[str, Path]]]:
        """(the key, [(member, staged file)]) of one frame and view."""
        folder = self.staging / "frames" / f"view{view}"
        names = [pattern % number for pattern in self.inner.patterns]
        stem = Path(names[0]).stem
        return f"view{view}/{stem}", [(member_name(stem, name), folder / name)
                                      for name in names]

    def _put_shard(self, k: int, samples) -> dict:
        name = self.pattern % k
        path = self.staging / name
        keys = []
        with tarfile.open(path, "w", format=tarfile.GNU_FORMAT) as tar:
            for view, number, record in samples:
                key, files = self._sample_files(view, number)
                keys.append(key)
                for member, file in files:
                    with open(file, "rb") as f:
                        tar.addfile(tar_info(f"{key}.{member}", os.fstat(f.fileno()).st_size),
                                    f)
                tar.addfile(tar_info(f"{key}.json", len(record)), io.BytesIO(record))
                for _, file in files:
                    file.unlink()            # staging stays as small as one shard
        digest = hashlib.sha256()
        with open(path, "rb") as f:
            for block in iter(lambda: f.read(1 << 20), b""):
                digest.update(block)
        size = path.stat().st_size
        self.store.put(path, name)
        path.unlink()
        return {"name": name, "samples": len(samples), "first": keys[0], "last": keys[-1],
                "bytes": size, "sha256": digest.hexdigest()}

    def _delete_stale(self, count: int) -> None:
        """An earlier run's shards past this run's last."""
        head, width, tail = split_pattern(self.pattern)
        numbered = re.compile(re.escape(head) + f"({number_regex(width)})" + re.escape(tail))
        for name in self.store.names():
            match = numbered.fullmatch(name)
            if match and int(match[1]) >= count:
                self.store.delete(name)

    def _put_index(self, shards: list[dict]) -> None:
        members = [] if not self._samples else \
            [member for member, _ in self._sample_files(0, 0)[1]] + ["json"]
        index = {"format": "webdataset", "shard_size": self.shard_size,
                 "samples": len(self._samples), "views": len(self._counts),
                 "frames": self._counts.get(0, 0), "members": members, "shards": shards}
        path = self.staging / "index.json"
        path.write_text(json.dumps(index, indent=1) + "\n", encoding="utf-8")
        self.store.put(path, index_name(self.pattern))
