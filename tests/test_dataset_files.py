"""The dataset run's files: names beside a pattern, what a shorter or narrower run
replaces and leaves, usage errors before anything is rendered, and publication as one
output (a failing rename puts the earlier dataset back)."""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest
from click.testing import CliRunner

from skinrender.cli import main
from skinrender.output import png as png_module

from .dataset_tools import SMALL, dataset, folder_bytes, read_dataset, run


def test_a_pattern_names_the_companions_and_a_shorter_run_replaces_them(tmp_path):
    folder = tmp_path / "p"
    folder.mkdir()
    pattern = str(folder / "walk_%03d.png")
    assert run("walk", "--frames", "4", *SMALL, "--depth", "--mask", pattern).exit_code == 0
    (folder / "notes.txt").write_text("mine")
    assert run("walk", "--frames", "2", *SMALL, "--depth", pattern).exit_code == 0
    names = sorted(p.name for p in folder.iterdir())
    # Masks are not part of the second run: left as they were (as other files are).
    assert names == sorted(["notes.txt"] + [f"walk_{k:03d}{end}" for k in range(2)
                                            for end in (".png", "_depth.npy")]
                           + [f"walk_{k:03d}_mask.png" for k in range(4)])
    # With --views, each view's folder under the pattern's folder, the same names in it.
    assert run("walk", "--frames", "2", *SMALL, "--views", "2", "--mask", pattern).exit_code == 0
    for v in range(2):
        assert sorted(p.name for p in (folder / f"view{v}").iterdir()) == [
            "walk_000.png", "walk_000_mask.png", "walk_001.png", "walk_001_mask.png"]


@pytest.mark.parametrize("args, message", [
    (["--depth", "x.gif"], r"Invalid value for '--depth': needs PNG frames .*'x\.gif' is a GIF"),
    (["--mask", "--views", "2", "x.mp4"],
     r"Invalid value for '--views' and '--mask': needs PNG frames .* is a video"),
    (["--annotations", "a.json", "x.webm"], r"'--annotations': needs PNG frames"),
    (["--annotations", "a.txt", "out/"], r"'a\.txt' is not a \.json file name"),
    (["--annotations", "nowhere/a.json", "out/"], r"folder 'nowhere' does not exist"),
    (["--view", "10", "out/"], r"'10' is not two angles"),
    (["--view", "10,90", "out/"], r"the elevation must be between -90 and 90"),
    (["--view", "nan,0", "out/"], r"must be finite"),
    (["--views", "0", "out/"], r"'--views': 0 is not in the range 1<=x<=360"),
    (["--views", "361", "out/"], r"'--views': 361 is not in the range 1<=x<=360"),
])
def test_usage_errors(tmp_path, monkeypatch, args, message):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "out").mkdir()
    result = CliRunner().invoke(main, ["walk", "--model", "capsule", *args],
                                prog_name="skinrender")
    assert result.exit_code == 2, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.output
    assert re.search(message, lines[0]), lines[0]
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["out"]


def earlier_dataset(tmp_path) -> dict[str, bytes]:
    """A dataset of an earlier run: two views, its annotations, a file of the user's."""
    out, _ = dataset(tmp_path, "--views", "2", model="capsule", frames="2")
    (out / "notes.txt").write_text("mine")
    return {**folder_bytes(out), "ann": (tmp_path / "out.json").read_bytes()}


@pytest.mark.parametrize("fail", ["view0", "view2", "json"])
def test_a_failing_rename_puts_the_earlier_dataset_back(tmp_path, monkeypatch, fail):
    """The new run has three views and another camera: a rename failing in view 0 (after
    some frames moved), placing the new view2/ folder, or putting the JSON in place
    leaves the earlier dataset, byte for byte, and nothing hidden."""
    before = earlier_dataset(tmp_path)
    out = tmp_path / "out"
    real_rename, real_replace = os.rename, os.replace

    def failing(real, when):
        state = {"failed": False}

        def call(src, dst):
            if not state["failed"] and when(Path(src), Path(dst)):
                state["failed"] = True
                raise PermissionError(13, "Permission denied")
            return real(src, dst)
        return call

    if fail == "json":
        monkeypatch.setattr(png_module.os, "replace",
                            failing(real_replace, lambda s, d: d.suffix == ".json"))
    else:
        target = out / "view0" / "frame_0001_depth.npy" if fail == "view0" else out / "view2"
        monkeypatch.setattr(png_module.os, "rename", failing(real_rename, lambda s, d: d == target))
    result = run("walk", "--model", "capsule", "--frames", "2", *SMALL, "--views", "3",
                 "--view", "10,5", "--depth", "--mask", "--annotations",
                 str(tmp_path / "out.json"), str(out))
    assert result.exit_code == 1
    assert result.stderr.strip().endswith("Permission denied (the earlier files are back "
                                          "in place)"), result.stderr
    assert {**folder_bytes(out), "ann": (tmp_path / "out.json").read_bytes()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out", "out.json"]


def test_views_past_this_runs_are_left_alone(tmp_path):
    out, _ = dataset(tmp_path, "--views", "3", model="capsule", frames="2")
    view2 = folder_bytes(out / "view2")
    dataset(tmp_path, "--views", "2", "--view", "0,0", model="capsule", frames="2")
    assert folder_bytes(out / "view2") == view2
    data = read_dataset(tmp_path / "out.json")
    assert {r["view"] for r in data["frames"]} == {0, 1}


@pytest.mark.parametrize("jobs, folder", [("1", "existing"), ("2", "existing"), ("1", "new")])
def test_an_interrupted_dataset_run_leaves_nothing(tmp_path, jobs, folder):
    """Ctrl-C in the middle: exit 130, no frame, no view folder, no JSON, no temporary
    (and no folder, where OUT/ was a new one)."""
    import signal

    from .test_interrupt import start_walk, wait_until_writing

    out = tmp_path / "frames"
    if folder == "existing":
        out.mkdir()
    proc = start_walk(f"{out}/", "--views", "2", "--depth", "--mask", "--annotations",
                      str(tmp_path / "ann.json"), "--jobs", jobs)
    wait_until_writing(proc, tmp_path)
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=30)
    assert proc.returncode == 130, stderr
    assert stderr.strip() == "skinrender: interrupted, no output written"
    left = sorted(p.relative_to(tmp_path).as_posix() for p in tmp_path.rglob("*"))
    assert left == (["frames"] if folder == "existing" else [])


def test_a_new_folder_gets_what_an_existing_one_would(tmp_path):
    """OUT/ that does not exist yet is made, holding the same files, and the annotations
    name the same files, as a run into an existing folder."""
    (tmp_path / "old").mkdir()
    runs = {}
    for name in ("old", "new"):
        result = run("walk", "--model", "capsule", "--frames", "2", *SMALL, "--views", "2",
                     "--depth", "--mask", "--annotations", str(tmp_path / f"{name}.json"),
                     f"{tmp_path / name}/")
        assert result.exit_code == 0, result.output
        runs[name] = folder_bytes(tmp_path / name), read_dataset(tmp_path / f"{name}.json")
    assert sorted(runs["new"][0]) == sorted(
        f"view{v}/frame_{k:04d}{end}" for v in range(2) for k in range(2)
        for end in (".png", "_depth.npy", "_mask.png"))
    assert runs["new"] == runs["old"]
    for sub in ("", "view0", "view1"):          # folders of a normal mode, as made as usual
        assert (tmp_path / "new" / sub).stat().st_mode == (tmp_path / "old" / sub).stat().st_mode
    assert sorted(p.name for p in tmp_path.iterdir()) == ["new", "new.json", "old", "old.json"]


def test_a_file_in_the_way_of_a_view_folder_fails_and_changes_nothing(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "view1").write_text("mine")
    result = run("walk", "--model", "capsule", "--frames", "2", *SMALL, "--views", "2",
                 "--annotations", str(tmp_path / "ann.json"), str(out))
    assert result.exit_code == 1
    assert result.stderr.strip().splitlines() == [
        f"skinrender: error: {out / 'view1'}: cannot write: Not a directory"]
    assert folder_bytes(out) == {"view1": b"mine"}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]
