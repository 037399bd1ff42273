"""An interrupted command (Ctrl-C or SIGTERM), wherever the signal lands, leaves no file
under the final name and no temporary files, and says so in one short line; a signal
that comes while the output goes into place lets it finish."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from .conftest import ROOT
from .faulted import COMMANDS, OLD, names, run_faulted


def start_walk(out: Path, *options: str) -> subprocess.Popen:
    # A session of its own, so that a signal can go to the whole process group, as a
    # terminal's Ctrl-C does.
    return subprocess.Popen([sys.executable, "-m", "skinrender", "walk", "--frames", "100000",
                             "--size", "64x48", "--backend", "osmesa", *options, str(out)],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)


def wait_until_writing(proc: subprocess.Popen, folder: Path, timeout: float = 30.0) -> None:
    """Until a temporary file beside the target holds some frames."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        assert proc.poll() is None, proc.communicate()
        staged = [p for p in folder.rglob("*") if p.is_file()
                  and any(part.startswith(".") for part in p.relative_to(folder).parts)]
        if sum(p.stat().st_size for p in staged) > 2000:
            return
        time.sleep(0.05)
    proc.kill()
    pytest.fail("the walk did not start writing")


INT, TERM = signal.SIGINT, signal.SIGTERM
# (target, jobs, to the whole group, signal): every output kind and both job counts get
# each signal once between them (the two take one path through skinrender.stopping).
CASES = [("walk.gif", "1", False, INT), ("walk.gif", "1", False, TERM),
         ("frames", "1", False, INT), ("walk_%05d.png", "1", False, TERM),
         ("walk.gif", "2", False, INT), ("walk.gif", "2", False, TERM),
         # Ctrl-C in a terminal signals the workers too.
         ("walk.gif", "1", True, INT), ("walk.gif", "2", True, INT),
         ("walk.gif", "2", True, TERM)]


@pytest.mark.parametrize("target, jobs, group, signum", CASES,
                         ids=[f"{t}-{j}{'-group' if g else ''}-{signal.Signals(n).name}"
                              for t, j, g, n in CASES])
def test_interrupted_walk_leaves_nothing(tmp_path, signum, target, jobs, group):
    out = tmp_path / target
    if target == "frames":
        out.mkdir()
    proc = start_walk(out, "--jobs", jobs)
    wait_until_writing(proc, tmp_path)
    if group:
        os.killpg(proc.pid, signum)
    else:
        proc.send_signal(signum)
    stdout, stderr = proc.communicate(timeout=30)
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr
    assert stderr.strip() == "skinrender: interrupted, no output written"
    left = sorted(p.relative_to(tmp_path).as_posix() for p in tmp_path.rglob("*"))
    assert left == (["frames"] if target == "frames" else []), left


# A stop signal at exact moments of every command, sent by the command itself through
# tests/fault_at.py: during the imports (inside trimesh's, which swallow
# KeyboardInterrupt), while --jobs workers start, and around putting the output in place.
# The invariant: exit 130 with the old output untouched and nothing else left, or, once
# the output was being put in place, exit 0 with the complete new output.

START = "after:multiprocessing.process:BaseProcess.start"
HALTED = [  # (command, moment, signal): each must end with 130, nothing written
    ("pose", "import:click", "INT"),
    ("pose", "import:networkx", "TERM"),      # inside trimesh's guarded import
    ("compare", "import:click", "TERM"),
    ("compare", "import:networkx", "INT"),
    ("pose", "before:skinrender.stopping:publishing", "TERM"),
    ("walk", "import:numpy", "INT"),
    ("walk-frames", "before:skinrender.stopping:publishing", "INT"),
    ("walk-jobs2", "import:numpy", "TERM"),
    ("walk-jobs2", START, "INT"),             # while the workers start
    ("walk-jobs2", START, "TERM@group"),      # ... and the workers get it too
    ("info", "import:numpy", "TERM"),
    # while the encoder finishes the queued frames (and the video its flush): no
    # publishing yet
    ("walk", "before:skinrender.output.background:Worker._join", "INT"),
    ("walk-mp4", "before:skinrender.output.background:Worker._join", "TERM"),
]
FINISHED = [  # the output was being put in place: it is finished, exit 0
    ("pose", "before:os:replace", "TERM"),
    ("walk-frames", "after:os:rename", "TERM"),    # after the first move of 3 frames
]


@pytest.mark.parametrize("command, moment, fault", HALTED,
                         ids=[f"{c}-{m.split(':')[-1]}-{f}" for c, m, f in HALTED])
def test_a_stop_before_the_output_is_in_place_writes_nothing(tmp_path, command, moment,
                                                             fault):
    proc, outs = run_faulted(tmp_path, command, moment, fault)
    assert proc.returncode == 130, proc.stderr
    assert proc.stderr.strip() == "skinrender: interrupted, no output written"
    assert proc.stdout == ""
    assert names(tmp_path) == sorted(p.name for p in outs), "something was left behind"
    assert all(p.read_bytes() == OLD for p in outs), "an output was replaced"


@pytest.mark.parametrize("command, moment, fault", FINISHED,
                         ids=[f"{c}-{m.split(':')[-1]}-{f}" for c, m, f in FINISHED])
def test_a_stop_while_the_output_goes_in_place_lets_it_finish(tmp_path, command, moment,
                                                              fault):
    from PIL import Image

    proc, outs = run_faulted(tmp_path, command, moment, fault)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""
    assert names(tmp_path) == sorted(p.name for p in outs)
    size = (64, 48) if command == "pose" else (32, 24)
    for out in outs:                     # each is a whole new image
        with Image.open(out) as image:
            image.load()
            assert image.size == size


DELAYS = [0.1, 0.4, 0.8, 1.2, 1.8]


@pytest.mark.slow
@pytest.mark.parametrize("command", ["pose", "walk-jobs2"])
def test_a_stop_at_any_moment_writes_all_or_nothing(tmp_path, command):
    """Signals at a sweep of moments from start-up to the end: every run ends with 130
    and the old output, or 0 and the whole new one; never an error or a traceback."""
    from PIL import Image

    arguments, name = COMMANDS[command]
    for k, delay in enumerate(DELAYS):
        folder = tmp_path / str(k)
        folder.mkdir()
        out = folder / name
        out.write_bytes(OLD)
        proc = subprocess.Popen([sys.executable, "-m", "skinrender", *arguments, str(out)],
                                cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                text=True, start_new_session=True)
        time.sleep(delay)
        proc.send_signal(signal.SIGTERM if k % 2 else signal.SIGINT)   # if still running
        _, stderr = proc.communicate(timeout=60)
        assert "Traceback" not in stderr, stderr
        assert names(folder) == [name], f"at {delay} s: {names(folder)}"
        if proc.returncode == 130:
            assert stderr.strip() == "skinrender: interrupted, no output written"
            assert out.read_bytes() == OLD, f"at {delay} s: exit 130, output replaced"
        else:
            assert proc.returncode == 0, f"at {delay} s: {stderr}"
            with Image.open(out) as image:
                image.load()


def test_build_assets_stopped_after_a_file_keeps_it_and_says_so(tmp_path):
    """build-assets writes several files; a stop after the first ends it at the next,
    and the message does not claim that nothing was written."""
    from .faulted import HELPER

    proc = subprocess.run([sys.executable, str(HELPER), "after:os:replace", "INT",
                           "build-assets", "--only", "capsule", str(tmp_path)],
                          cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 130, proc.stderr
    assert proc.stderr.strip() == \
        "skinrender: interrupted; the files written before the stop are kept"
    assert names(tmp_path / "capsule") == ["mesh.obj"]


def test_a_stop_that_lands_in_the_groups_own_lines_ends_with_130(monkeypatch, capsys):
    """A signal raises KeyboardInterrupt when it lands in skinrender's code, also in the
    few lines of the group's main outside its command's handling (seen in CI as a
    traceback); it ends the command like any other stop."""
    from skinrender.cli.main import Main, main

    def landed(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(Main, "_run", landed)
    with pytest.raises(SystemExit) as exit_:
        main.main(["info", "--model", "capsule"], prog_name="skinrender")
    assert exit_.value.code == 130
    assert capsys.readouterr().err == "skinrender: interrupted, no output written\n"


def test_a_stop_that_lands_in_the_entry_points_lines_ends_with_130(tmp_path):
    """The same for ``python -m skinrender``'s own lines, past the command: a signal there
    is no traceback."""
    script = tmp_path / "entry.py"
    script.write_text(
        "import sys\n"
        "import skinrender.cli\n"
        "m = sys.modules['skinrender.cli.main']\n"
        "def landed(self, *args, **kwargs):\n"
        "    raise KeyboardInterrupt\n"
        "m.Main.main = landed\n"
        "from skinrender.__main__ import run\n"
        "sys.argv = ['skinrender', 'info', '--model', 'capsule']\n"
        "run()\n")
    proc = subprocess.run([sys.executable, str(script)], cwd=ROOT, capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 130, proc.stderr
    assert proc.stderr == "skinrender: interrupted, no output written\n"
