"""Temporary names: they fit any final name the filesystem takes, say whose they are, and
stale ones (of a dead process on this host, for the same path) are removed by the next
run while those of a run still going stay."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

from skinrender.errors import SkinrenderError
from skinrender.output import GifWriter, atomic_path
from skinrender.output.atomic import (TEMPORARY, host_id, remove_stale, temporary_beside,
                                      temporary_name)


def dead_pid() -> int:
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


def stale_name(final: str, pid: int, host: str | None = None) -> str:
    """The temporary name that process ``pid`` (on ``host``) would have used."""
    name = temporary_name(final)
    match = TEMPORARY.fullmatch(name)
    return name[:match.start(2)] + (host or match[2]) + f"-{pid}" + name[match.end(3):]


@pytest.mark.parametrize("final", ["a" * 255, "é" * 125 + ".gif", "walk.gif",
                                   "x-1-2-3.tmp", "new\nline.gif"])
def test_temporary_names_fit_and_parse(tmp_path, final):
    (tmp_path / final).write_bytes(b"final names this long are fine")   # the filesystem takes it
    tmp = temporary_beside(tmp_path / final)
    assert len(os.fsencode(tmp.name)) <= 255 and tmp.exists() and tmp.parent == tmp_path
    match = TEMPORARY.fullmatch(tmp.name)
    assert match and match[2] == host_id() and int(match[3]) == os.getpid()
    prefix = len(os.fsencode(match[4]))
    assert final.startswith(match[4]) and prefix >= min(len(os.fsencode(final)), 190)


def test_atomic_path_takes_a_255_byte_name(tmp_path):
    target = tmp_path / ("b" * 251 + ".obj")
    with atomic_path(target) as tmp:
        tmp.write_text("v 0 0 0\n")
    assert target.read_text() == "v 0 0 0\n"
    assert [p.name for p in tmp_path.iterdir()] == [target.name]


def test_a_gif_with_a_255_byte_name(tmp_path):
    target = tmp_path / ("c" * 251 + ".gif")
    writer = GifWriter(target, fps=10)
    writer.append(np.zeros((4, 4, 3), np.uint8))
    writer.close()
    assert [p.name for p in tmp_path.iterdir()] == [target.name]


def test_stale_temporaries_of_dead_processes_go(tmp_path):
    target = tmp_path / "walk.gif"
    dead = tmp_path / stale_name("walk.gif", dead_pid())
    dead.write_bytes(b"half a gif")
    folder = tmp_path / stale_name("walk.gif", dead_pid())       # a PNG staging folder
    folder.mkdir()
    (folder / "frame_0000.png").write_bytes(b"x")
    with atomic_path(target) as tmp:
        tmp.write_bytes(b"new")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["walk.gif"]


def test_temporaries_of_live_runs_other_hosts_and_other_names_stay(tmp_path):
    live = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        kept = [stale_name("walk.gif", live.pid),               # a run going on now
                stale_name("walk.gif", os.getpid()),            # this process's own
                stale_name("walk.gif", dead_pid(), host="0badc0de"),   # another host's
                stale_name("other.gif", dead_pid()),            # another target's
                ".skinrender-walk.gif.tmp"]                      # not our naming
        for name in kept:
            (tmp_path / name).write_bytes(b"in progress")
        assert remove_stale(tmp_path / "walk.gif") == []
        assert sorted(p.name for p in tmp_path.iterdir()) == sorted(kept)
    finally:
        live.kill()
        live.wait()


def test_a_target_that_is_a_folder_is_refused_before_any_work(tmp_path):
    (tmp_path / "x.gif").mkdir()
    with pytest.raises(SkinrenderError, match=r"x\.gif: cannot write: Is a directory"):
        GifWriter(tmp_path / "x.gif", fps=10)
    assert [p.name for p in tmp_path.iterdir()] == ["x.gif"]
