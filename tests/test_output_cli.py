"""walk's output target is checked before anything is rendered: a folder named like a
file, names the system refuses, and the longest names it takes; stale temporaries of a
killed run go on the next run to the same path."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest
from click.testing import CliRunner

from skinrender.scene import frames
from skinrender.cli import main
from skinrender.output.atomic import TEMPORARY, temporary_name

SMALL = ["--model", "capsule", "--frames", "2", "--size", "32x24", "--backend", "osmesa"]
LONG = "a" * 300                                # over any filesystem's 255-byte name


def walk(*args: str):
    return CliRunner().invoke(main, ["walk", *args], prog_name="skinrender")


def one_error_line(result, code: int) -> str:
    assert result.exit_code == code, result.output
    assert "Traceback" not in result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("skinrender: error: "), result.stderr
    return lines[0]


@pytest.fixture
def no_rendering(monkeypatch):
    """Fail the test if a walk gets as far as rendering."""
    def render_frames(*args, **kwargs):
        raise AssertionError("rendered before the output target was checked")

    monkeypatch.setattr(frames, "render_frames", render_frames)


@pytest.mark.parametrize("name", ["x.gif", "x.mp4", "x.webm"])
def test_a_folder_named_like_a_file_is_refused_first(tmp_path, no_rendering, name):
    (tmp_path / name).mkdir()
    line = one_error_line(walk(*SMALL, str(tmp_path / name)), code=2)
    assert "is a folder, not a file" in line and name in line
    assert [p.name for p in tmp_path.iterdir()] == [name]


@pytest.mark.parametrize("out, message", [
    ("x/", "'{}/x/' is not a folder"),                    # a file where the folder would go
    ("f%03d/", "a new folder's name has no frame number"),
    ("nowhere/new/", "folder '{}/nowhere' does not exist"),
])
def test_a_new_folder_that_cannot_be_is_refused_first(tmp_path, no_rendering, out, message):
    (tmp_path / "x").write_bytes(b"mine")
    line = one_error_line(walk(*SMALL, f"{tmp_path}/{out}"), code=2)
    assert message.format(tmp_path) in line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x"]


@pytest.mark.parametrize("out", [LONG + ".gif", LONG + "/", LONG + "/x.gif", LONG + ".mp4",
                                 "walk_%03d" + LONG + ".png"])
def test_names_the_system_refuses_are_usage_errors(tmp_path, no_rendering, out):
    line = one_error_line(walk(*SMALL, str(tmp_path / out)), code=2)
    assert "OUT" in line and "File name too long" in line
    assert list(tmp_path.iterdir()) == []


def test_a_model_name_the_system_refuses_is_one_line(tmp_path):
    line = one_error_line(walk("--model", str(tmp_path / LONG), str(tmp_path / "x.gif")), code=1)
    assert LONG in line and "File name too long" in line
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("name", ["g" * 251 + ".gif", "é" * 125 + ".gif",
                                  "p" * 246 + "_%03d.png"])
def test_the_longest_names_work(tmp_path, name):
    assert len(os.fsencode(name % 0 if "%" in name else name)) <= 255
    result = walk(*SMALL, str(tmp_path / name))
    assert result.exit_code == 0, result.output
    expected = [name % k for k in range(2)] if "%" in name else [name]
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(expected)


def test_stale_temporaries_of_a_killed_run_go_and_a_live_runs_stay(tmp_path):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    live = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        def left_by(pid: int) -> str:
            own = temporary_name("walk.gif")
            start, end = TEMPORARY.fullmatch(own).span(3)
            return own[:start] + str(pid) + own[end:]

        killed, running = left_by(dead.pid), left_by(live.pid)
        (tmp_path / killed).write_bytes(b"GIF89a, half written")
        (tmp_path / running).write_bytes(b"GIF89a, being written")
        result = walk(*SMALL, str(tmp_path / "walk.gif"))
        assert result.exit_code == 0, result.output
        assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["walk.gif", running])
    finally:
        live.kill()
        live.wait()
