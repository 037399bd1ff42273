"""``skinrender export`` on bad input: one line, the right exit code, nothing written and
existing files untouched; the .gltf and its .bin published together or not at all."""

from __future__ import annotations

import errno
import os
import shutil
import subprocess
import sys

import pytest

from skinrender.errors import SkinrenderError

from .conftest import ROOT
from .export_helpers import ASSETS, export, strip_folder

OLD = b"an earlier export that must survive\n"


def assert_one_line_failure(result, code: int, *phrases: str) -> str:
    assert result.exit_code == code, result.output
    assert result.exception is None or isinstance(result.exception, SystemExit), \
        repr(result.exception)
    text = result.stderr.strip()
    assert len(text.splitlines()) == 1 and text.startswith("skinrender: error: "), text
    for phrase in phrases:
        assert phrase in text, f"{phrase!r} not in {text!r}"
    return text


@pytest.mark.parametrize("out, phrase", [("ogre.obj", "unknown output type (use .glb"),
                                         ("ogre", "unknown output type"),
                                         ("missing/ogre.glb", "does not exist"),
                                         ("folder", "is a folder"),
                                         ("busy.gltf", "busy.bin', where the buffer")])
def test_bad_output_paths_are_usage_errors_before_loading(tmp_path, monkeypatch, out, phrase):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "folder").mkdir()
    (tmp_path / "busy.bin").mkdir()
    # The model does not exist: the output is refused before any loading.
    result = export("--model", "no-such-model", out)
    assert_one_line_failure(result, 2, phrase)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["busy.bin", "folder"]


def test_dqs_is_a_usage_error_saying_why(tmp_path):
    result = export("--model", "capsule", "--method", "dqs", tmp_path / "c.glb")
    assert_one_line_failure(result, 2, "glTF has no dual quaternion skinning", "--method")
    assert not list(tmp_path.iterdir())
    assert export("--model", "capsule", "--method", "lbs", tmp_path / "c.glb").exit_code == 0


def test_a_folder_with_only_its_rest_pose_names_its_pose_dmat(tmp_path):
    folder = strip_folder(tmp_path / "still", poses=1)
    (tmp_path / "out").mkdir()
    result = export("--model", folder, tmp_path / "out" / "still.gltf")
    assert_one_line_failure(result, 1, f"{folder}/pose.dmat", "only the rest pose")
    assert not list((tmp_path / "out").iterdir())


@pytest.mark.skipif(os.access("/sys", os.W_OK) and not os.path.ismount("/sys"),
                    reason="/sys is writable here")
@pytest.mark.parametrize("name", ["ogre.glb", "ogre.gltf"])
def test_an_unwritable_folder_is_one_line(name):
    result = export("--model", "capsule", f"/sys/{name}")
    assert_one_line_failure(result, 1, "/sys/", "cannot write")


@pytest.mark.parametrize("name, failing", [("c.glb", 1), ("c.gltf", 1), ("c.gltf", 2)])
def test_a_full_disk_leaves_nothing_and_earlier_files_alone(tmp_path, monkeypatch, name,
                                                            failing):
    """The disk fills while writing file ``failing`` (a .gltf writes its .bin first)."""
    from pathlib import Path

    for old in ("c.glb", "c.gltf", "c.bin"):
        (tmp_path / old).write_bytes(OLD)
    original, written = Path.write_bytes, []

    def full(self, data):
        written.append(self)
        if len(written) == failing:
            raise OSError(errno.ENOSPC, "No space left on device")
        return original(self, data)

    monkeypatch.setattr(Path, "write_bytes", full)
    result = export("--model", "capsule", tmp_path / name)
    assert_one_line_failure(result, 1, "cannot write", "No space left on device")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.bin", "c.glb", "c.gltf"]
    assert all((tmp_path / old).read_bytes() == OLD for old in ("c.glb", "c.gltf", "c.bin"))


@pytest.mark.parametrize("earlier", [True, False])
def test_a_failed_rename_of_the_gltf_undoes_its_bin(tmp_path, monkeypatch, earlier):
    """The .bin goes into place first; should the .gltf then fail, the .bin is undone."""
    from skinrender.exporting import files

    if earlier:
        (tmp_path / "c.gltf").write_bytes(OLD)
        (tmp_path / "c.bin").write_bytes(OLD)
    replace = os.replace

    def failing(source, target):
        if str(target).endswith(".gltf"):
            raise OSError(errno.EIO, "Input/output error")
        replace(source, target)

    monkeypatch.setattr(files.os, "replace", failing)
    result = export("--model", "capsule", tmp_path / "c.gltf")
    assert_one_line_failure(result, 1, "c.gltf: cannot write: Input/output error")
    expected = ["c.bin", "c.gltf"] if earlier else []
    assert sorted(p.name for p in tmp_path.iterdir()) == expected
    assert all(p.read_bytes() == OLD for p in tmp_path.iterdir())


def test_write_files_turns_an_interrupt_into_nothing_written(tmp_path, monkeypatch):
    from skinrender.exporting import files

    replace = os.replace
    calls = []

    def interrupted(source, target):
        calls.append(target)
        if len(calls) == 2:
            raise KeyboardInterrupt
        replace(source, target)

    monkeypatch.setattr(files.os, "replace", interrupted)
    with pytest.raises(KeyboardInterrupt):
        files.write_files([(tmp_path / "a.bin", b"1234"), (tmp_path / "a.gltf", b"{}")])
    assert not list(tmp_path.iterdir())


def test_walk_options_on_a_gltf_source_are_noted(tmp_path):
    source = tmp_path / "capsule.glb"
    assert export("--model", "capsule", source).exit_code == 0
    quiet = export("--model", source, tmp_path / "quiet.glb")
    assert quiet.exit_code == 0 and quiet.stderr == ""
    result = export("--model", source, "--frames", 10, tmp_path / "again.glb")
    assert result.exit_code == 0, result.output
    assert result.stderr.strip() == (f"skinrender: note: {source}: --frames applies to model "
                                     "folders; a glTF file is exported with its own clips")
    result = export("--model", source, "--fps", 10, "--cycles", 2, tmp_path / "again.glb")
    assert "--fps and --cycles apply to model folders" in result.stderr
    # The clips are the source's, whatever the options said.
    assert (tmp_path / "again.glb").read_bytes() == (tmp_path / "quiet.glb").read_bytes()


@pytest.mark.parametrize("args, option", [(["--frames", "0"], "'--frames'"),
                                          (["--fps", "nan"], "'--fps'"),
                                          (["--cycles", "0"], "'--cycles'"),
                                          (["--frames", "100001"], "'--frames'")])
def test_bad_walk_options(tmp_path, args, option):
    result = export("--model", "capsule", *args, tmp_path / "c.glb")
    assert_one_line_failure(result, 2, option)
    assert not list(tmp_path.iterdir())


def test_export_help_stays_light():
    heavy = ("numpy", "pyrender", "trimesh", "OpenGL", "PIL", "imageio")
    code = ("import sys\nfrom skinrender.cli import main\n"
            "try:\n    main(['export', '--help'], prog_name='skinrender')\nexcept SystemExit:\n"
            "    pass\n"
            f"print('HEAVY:', *[m for m in {heavy!r} if m in sys.modules])")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT,
                          timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert "Usage: skinrender export [OPTIONS] OUT.glb|OUT.gltf" in proc.stdout
    assert proc.stdout.splitlines()[-1] == "HEAVY:"


def test_the_command_runs_as_a_process(tmp_path):
    """The real entry point: exit 0 and the file, or exit 2 and one line."""
    model = tmp_path / "capsule"
    shutil.copytree(ASSETS / "capsule", model)
    command = [sys.executable, "-m", "skinrender", "export", "--model", str(model)]
    ok = subprocess.run(command + [str(tmp_path / "c.glb")], capture_output=True, text=True,
                        cwd=ROOT, timeout=60)
    assert ok.returncode == 0 and ok.stderr == "", ok.stderr
    assert (tmp_path / "c.glb").read_bytes()[:4] == b"glTF"
    bad = subprocess.run(command + [str(tmp_path / "c.fbx")], capture_output=True, text=True,
                         cwd=ROOT, timeout=60)
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1, bad.stderr


def test_skinrender_error_is_what_export_raises(tmp_path):
    from skinrender.exporting import export_gltf
    from skinrender.loading import load_model

    model = load_model(strip_folder(tmp_path / "still", poses=1))
    with pytest.raises(SkinrenderError, match="pose.dmat: only the rest pose"):
        export_gltf(model, tmp_path / "x.glb")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["still"]
