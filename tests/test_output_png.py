"""A PNG sequence is published whole or not at all: a folder in the way, or a rename that
fails midway, leaves the earlier sequence exactly as it was and nothing hidden behind."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from skinrender.cli import main
from skinrender.errors import SkinrenderError
from skinrender.output import PngWriter
from skinrender.output import png as png_module
from skinrender.output.atomic import remove_stale


def earlier_sequence(folder, count=8) -> dict[str, bytes]:
    """``folder`` holding frame_0000..frame_{count-1}.png of an earlier run, and a note."""
    folder.mkdir(exist_ok=True)
    for k in range(count):
        (folder / f"frame_{k:04d}.png").write_bytes(b"earlier frame %d" % k)
    (folder / "notes.txt").write_bytes(b"not a frame")
    return snapshot(folder)


def snapshot(folder) -> dict[str, bytes]:
    return {p.name: (p.read_bytes() if p.is_file() else b"<dir>") for p in folder.iterdir()}


def frames(count=6) -> list[np.ndarray]:
    return [np.full((6, 8, 3), 10 * k, np.uint8) for k in range(count)]


def write_sequence(folder, count=6) -> None:
    writer = PngWriter.for_target(folder)
    try:
        for frame in frames(count):
            writer.append(frame)
        writer.close()
    except BaseException:
        writer.abort()
        raise


def test_the_issue_case_through_walk(tmp_path):
    """frame_0003.png is a folder: `walk --frames 6 pw/` fails and replaces nothing."""
    earlier_sequence(tmp_path / "pw")
    (tmp_path / "pw" / "frame_0003.png").unlink()
    (tmp_path / "pw" / "frame_0003.png").mkdir()
    before = snapshot(tmp_path / "pw")
    result = CliRunner().invoke(main, ["walk", "--model", "capsule", "--frames", "6", "--size",
                                       "32x24", str(tmp_path / "pw") + "/"])
    assert result.exit_code == 1, result.output
    assert result.stderr.strip().splitlines() == [
        f"skinrender: error: {tmp_path}/pw/frame_0003.png: cannot write: Is a directory"]
    assert snapshot(tmp_path / "pw") == before


def test_a_folder_in_the_way_is_found_before_the_first_rename(tmp_path, monkeypatch):
    """Made a folder after its frame was staged: close() checks every name first."""
    earlier_sequence(tmp_path / "pw")
    writer = PngWriter.for_target(tmp_path / "pw")
    for frame in frames():
        writer.append(frame)
    (tmp_path / "pw" / "frame_0004.png").unlink()
    (tmp_path / "pw" / "frame_0004.png").mkdir()
    before = {name: data for name, data in snapshot(tmp_path / "pw").items()
              if not name.startswith(".")}                 # the staging folder goes
    renames = []
    monkeypatch.setattr(png_module.os, "rename",
                        lambda *a, _r=os.rename: (renames.append(a), _r(*a)))
    with pytest.raises(SkinrenderError, match=r"frame_0004\.png: cannot write: Is a directory"):
        writer.close()
    writer.abort()
    assert renames == [] and snapshot(tmp_path / "pw") == before


def fail_once(monkeypatch, when, error):
    """Make the first os.rename(src, dst) for which when(src, dst) holds raise ``error``
    (an OSError, or a callable that does something real and returns one)."""
    real_rename, state = os.rename, {"done": False}

    def rename(src, dst):
        if not state["done"] and when(Path(src), Path(dst)):
            state["done"] = True
            raise error(src, dst) if callable(error) else error
        return real_rename(src, dst)

    monkeypatch.setattr(png_module.os, "rename", rename)


@pytest.mark.parametrize("fail_at", ["frame_0000.png", "frame_0002.png", "frame_0005.png",
                                     "frame_0007.png"])
def test_a_rename_failing_midway_is_rolled_back(tmp_path, monkeypatch, fail_at):
    """Permission refused while placing the first, a middle or the last new frame, or
    while moving away a frame of the earlier, longer run: all is put back."""
    folder = tmp_path / "pw"
    before = earlier_sequence(folder)
    if fail_at == "frame_0007.png":                     # past this run's 6 frames
        when = lambda src, dst: src == folder / fail_at
    else:
        when = lambda src, dst: dst == folder / fail_at
    fail_once(monkeypatch, when, PermissionError(13, "Permission denied"))
    with pytest.raises(SkinrenderError, match=rf"pw/{fail_at}: cannot write: Permission "
                                              r"denied \(the earlier frames are back in place\)"):
        write_sequence(folder)
    assert snapshot(folder) == before


def test_a_target_turning_into_a_folder_midway(tmp_path, monkeypatch):
    """A real EISDIR on frame 2's rename: the other frames go back; frame 2's earlier file
    cannot (the folder is someone else's), and the message says where it was kept."""
    folder = tmp_path / "pw"
    before = earlier_sequence(folder)

    def make_folder(src, dst):
        os.mkdir(dst)
        try:
            os.replace(src, dst)
        except OSError as e:
            return e
        raise AssertionError("a file replaced a folder")

    fail_once(monkeypatch, lambda src, dst: dst == folder / "frame_0002.png", make_folder)
    with pytest.raises(SkinrenderError, match=r"frame_0002\.png: cannot write: Is a directory; "
                                              r"could not restore frame_0002\.png: the earlier "
                                              r"files are in .*\.kept/earlier"):
        write_sequence(folder)
    after = snapshot(folder)
    kept = [name for name in after if name.endswith(".kept")]
    assert len(kept) == 1 and after.pop(kept[0]) == b"<dir>"
    assert after == {**before, "frame_0002.png": b"<dir>"}
    assert snapshot(folder / kept[0] / "earlier") == {"frame_0002.png": before["frame_0002.png"]}
    # Even once its process is gone, a later run's cleanup leaves it be.
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    pid = re.search(r"^\.skinrender-[0-9a-f]{8}-[0-9a-f]{8}-(\d+)-", kept[0]).span(1)
    orphan = folder / (kept[0][:pid[0]] + str(dead.pid) + kept[0][pid[1]:])
    (folder / kept[0]).rename(orphan)
    remove_stale(folder / "frame_%04d.png")
    assert orphan.is_dir()


def test_a_shorter_run_replaces_the_sequence_and_leaves_other_files(tmp_path):
    earlier_sequence(tmp_path / "pw")
    write_sequence(tmp_path / "pw", count=6)
    names = sorted(p.name for p in (tmp_path / "pw").iterdir())
    assert names == [f"frame_{k:04d}.png" for k in range(6)] + ["notes.txt"]
    from PIL import Image

    for k, frame in enumerate(frames(6)):
        assert np.array_equal(np.asarray(Image.open(tmp_path / "pw" / f"frame_{k:04d}.png")),
                              frame)


def test_a_new_folder_appears_whole_at_the_end(tmp_path):
    """A folder that does not exist yet: staged beside, nothing under its name until the
    sequence is complete, then there by one rename, holding the frames alone."""
    target = tmp_path / "new"
    writer = PngWriter.for_target(target)
    for frame in frames(3):
        writer.append(frame)
        assert not target.exists()
    writer.close()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["new"]
    assert sorted(p.name for p in target.iterdir()) == [f"frame_{k:04d}.png" for k in range(3)]
    (tmp_path / "made").mkdir()      # the mode of a folder made as usual: not a staging's 0700
    assert target.stat().st_mode == (tmp_path / "made").stat().st_mode


def test_an_aborted_new_folder_leaves_nothing(tmp_path):
    writer = PngWriter.for_target(tmp_path / "new")
    writer.append(frames(1)[0])
    writer.abort()
    assert list(tmp_path.iterdir()) == []


def test_a_folder_that_appeared_meanwhile_is_left_as_it_is(tmp_path):
    """Another program made the folder, with a file, while the frames were staged: the
    run fails naming it, and the folder keeps what it held."""
    target = tmp_path / "new"
    writer = PngWriter.for_target(target)
    writer.append(frames(1)[0])
    target.mkdir()
    (target / "theirs.txt").write_bytes(b"theirs")
    with pytest.raises(SkinrenderError, match=f"^{re.escape(str(target))}: cannot write: "):
        writer.close()
    writer.abort()
    assert snapshot(target) == {"theirs.txt": b"theirs"}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["new"]


def test_walk_makes_a_new_folder(tmp_path):
    result = CliRunner().invoke(main, ["walk", "--model", "capsule", "--frames", "3", "--size",
                                       "32x24", "-q", f"{tmp_path / 'pw'}/"])
    assert result.exit_code == 0, result.output
    assert sorted(p.name for p in (tmp_path / "pw").iterdir()) == [
        f"frame_{k:04d}.png" for k in range(3)]


def test_frame_0_goes_in_place_last(tmp_path, monkeypatch):
    """So that a sequence cut off while its frames move in (a killed batch) never looks
    finished to a batch's resume, which looks at frame 0."""
    earlier_sequence(tmp_path / "pw", count=8)
    placed = []
    rename = os.rename

    def recording(src, dst):
        rename(src, dst)
        placed.append(Path(dst).relative_to(tmp_path).as_posix())

    monkeypatch.setattr(png_module.os, "rename", recording)
    write_sequence(tmp_path / "pw", count=4)
    into_place = [p for p in placed if not p.startswith("pw/.")]
    assert into_place[-1] == "pw/frame_0000.png"
    assert sorted(into_place) == [f"pw/frame_{k:04d}.png" for k in range(4)]
