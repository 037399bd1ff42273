"""The shard writer (skinrender/output/shards.py) on its own: members named by the files
the frame writer makes, whatever their formats; the same frames give the same bytes; an
earlier run's extra shards go; an abort leaves nothing."""

from __future__ import annotations

import json
import tarfile
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from skinrender.output.shards import ShardWriter, index_name, member_name
from skinrender.output.stores import LocalStore
from skinrender.output.uploads import new_staging

# As a dataset writer with other file formats (PNG depth, .flo flow) would name them.
PATTERNS = ["frame_%04d.png", "frame_%04d_depth.png", "frame_%04d_flow_forward.flo"]


class FakeFrames:
    """A frame writer that makes one small file per pattern, in view folders."""

    def __init__(self, folder: Path):
        self.folder, self.patterns, self.counts = folder, PATTERNS, {}
        self.closed = self.aborted = False

    def append(self, frame) -> None:
        k = self.counts.get(frame.view, 0)
        self.counts[frame.view] = k + 1
        view = self.folder / f"view{frame.view}"
        view.mkdir(parents=True, exist_ok=True)
        for pattern in self.patterns:
            (view / (pattern % k)).write_bytes(f"{pattern % k} {frame.index}".encode())

    def close(self) -> None:
        self.closed = True

    def abort(self) -> None:
        self.aborted = True


def frame(index: int, view: int):
    return SimpleNamespace(index=index, view=view, time=index / 30, t=0.0,
                           image=np.zeros((4, 6, 3), np.uint8), joints_world=None, camera=None)


def write(out: Path, frames: int, views: int, size: int, abort: bool = False):
    staging = new_staging()
    inner = FakeFrames(staging / "frames")
    writer = ShardWriter(inner, staging, LocalStore(out), "part-%03d.tar", size)
    for k in range(frames):
        for v in range(views):
            writer.append(frame(k, v))
    writer.abort() if abort else writer.close()
    assert not staging.exists()
    return inner


def test_members_are_named_by_the_frame_writers_files(tmp_path):
    write(tmp_path, 3, 2, 4)
    index = json.loads((tmp_path / "part-index.json").read_text())
    assert index["members"] == ["png", "depth.png", "flow_forward.flo", "json"]
    assert [(s["name"], s["samples"]) for s in index["shards"]] == [("part-000.tar", 4),
                                                                    ("part-001.tar", 2)]
    with tarfile.open(tmp_path / "part-000.tar") as tar:
        members = tar.getmembers()
        assert [m.name for m in members[:4]] == [
            "view0/frame_0000.png", "view0/frame_0000.depth.png",
            "view0/frame_0000.flow_forward.flo", "view0/frame_0000.json"]
        assert {(m.mtime, m.uid, m.gid, m.uname, m.gname, m.mode) for m in members} == \
            {(0, 0, 0, "", "", 0o644)}
        assert tar.extractfile("view1/frame_0001.depth.png").read() == \
            b"frame_0001_depth.png 1"
        assert json.loads(tar.extractfile("view1/frame_0001.json").read()) == \
            {"index": 1, "view": 1, "time": 1 / 30, "t": 0.0}


def test_webdataset_reads_every_sample_once(tmp_path):
    wds = pytest.importorskip("webdataset")
    write(tmp_path, 5, 1, 2)
    shards = sorted(str(p) for p in tmp_path.glob("part-*.tar"))
    keys = [s["__key__"] for s in wds.WebDataset(shards, shardshuffle=False)]
    assert keys == [f"view0/frame_{k:04d}" for k in range(5)]


def test_the_same_frames_give_the_same_bytes_and_fewer_shards_replace_more(tmp_path):
    write(tmp_path / "a", 3, 2, 2)
    write(tmp_path / "b", 3, 2, 2)
    files = lambda folder: {p.name: p.read_bytes() for p in sorted(folder.iterdir())}  # noqa
    assert files(tmp_path / "a") == files(tmp_path / "b")
    assert len(files(tmp_path / "a")) == 4
    write(tmp_path / "a", 1, 2, 2)
    assert sorted(files(tmp_path / "a")) == ["part-000.tar", "part-index.json"]


def test_an_abort_writes_nothing(tmp_path):
    inner = write(tmp_path, 3, 1, 2, abort=True)
    assert inner.aborted and list(tmp_path.iterdir()) == []


def test_names():
    assert index_name("shard-%06d.tar") == "shard-index.json"
    assert index_name("%06d.tar") == "index.json"
    assert member_name("frame_0007", "frame_0007.png") == "png"
    assert member_name("frame_0007", "frame_0007_flow_backward.npy") == "flow_backward.npy"
