"""Broken inputs, one per case: each must fail with one line naming the file (and the
line or field), a non-zero exit, no traceback, no output file, and leave an existing
output file alone."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from skinrender.cli import main
from skinrender.formats import read_dmat, write_dmat

ROOT = Path(__file__).resolve().parent.parent
CAPSULE = ROOT / "assets" / "capsule"
PREVIOUS = b"an older GIF that must survive\n"


# --- corrupting one file of a copied capsule --------------------------------------------

def replace_line(name: str, old: str, new: str):
    def corrupt(folder: Path) -> None:
        path = folder / name
        lines = path.read_text().splitlines(keepends=True)
        index = next(i for i, line in enumerate(lines) if line.rstrip("\n") == old)
        lines[index] = new + "\n"
        path.write_text("".join(lines))
    return corrupt


def edit_matrix(name: str, change, binary: bool = False):
    def corrupt(folder: Path) -> None:
        path = folder / name
        write_dmat(path, change(read_dmat(path).copy()), binary=binary)
    return corrupt


def edit_text(name: str, change):
    def corrupt(folder: Path) -> None:
        path = folder / name
        path.write_text(change(path.read_text()))
    return corrupt


def edit_bytes(name: str, change):
    def corrupt(folder: Path) -> None:
        path = folder / name
        path.write_bytes(change(path.read_bytes()))
    return corrupt


def remove(name: str):
    def corrupt(folder: Path) -> None:
        (folder / name).unlink()
    return corrupt


def directory_instead(name: str):
    """Unreadable as a file even for root (chmod 000 does not stop root)."""
    def corrupt(folder: Path) -> None:
        (folder / name).unlink()
        (folder / name).mkdir()
    return corrupt


def set_value(nth_value: int, token: str):
    """Replace the nth value (0-based, after the header) of an ASCII DMAT."""
    def change(text: str) -> str:
        lines = text.splitlines()
        lines[1 + nth_value] = token
        return "\n".join(lines) + "\n"
    return change


def negative_weight(w):
    w[7, 0], w[7, 1] = -0.25, w[7, 1] + w[7, 0] + 0.25
    return w


def halve_row(w):
    w[11] *= 0.5
    return w


def zero_quaternion(p):
    p[4:8, 1] = 0.0          # pose 2, joint 1
    return p


def no_faces(text: str) -> str:
    return "".join(line for line in text.splitlines(keepends=True) if not line.startswith("f "))


def binary_weights_short(folder: Path) -> None:
    path = folder / "weights.dmat"
    write_dmat(path, read_dmat(path), binary=True)
    path.write_bytes(path.read_bytes()[:-8])


def colours(change):
    """A colors.dmat for the capsule (a grey ramp), then ``change`` applied to it."""
    def corrupt(folder: Path) -> None:
        count = len(read_dmat(folder / "weights.dmat"))
        ramp = np.repeat(np.linspace(0.0, 1.0, count)[:, None], 3, axis=1)
        write_dmat(folder / "colors.dmat", change(ramp))
    return corrupt


def set_entry(row: int, col: int, value: float):
    def change(matrix):
        matrix[row, col] = value
        return matrix
    return change


def all_of(*corruptions):
    def corrupt(folder: Path) -> None:
        for change in corruptions:
            change(folder)
    return corrupt


def huge_weights(w):
    w[3, :2] = 1e308          # their sum overflows
    return w


def link_to(name: str, target: str):
    def corrupt(folder: Path) -> None:
        (folder / name).unlink()
        (folder / name).symlink_to(target)
    return corrupt


def link_outside(name: str):
    """A link to a good copy of the file outside the model folder."""
    def corrupt(folder: Path) -> None:
        outside = folder.parent / f"elsewhere-{name}"
        (folder / name).rename(outside)
        (folder / name).symlink_to(outside)
    return corrupt


def fifo_instead(name: str):
    def corrupt(folder: Path) -> None:
        (folder / name).unlink()
        os.mkfifo(folder / name)
    return corrupt


# (id, corruption, file named in the message, text the message must hold)
CASES = [
    ("dmat-truncated", edit_bytes("weights.dmat", lambda b: b[:len(b) // 2]),
     "weights.dmat", "values follow"),
    ("dmat-header-count", edit_text("pose.dmat", lambda t: t.replace("4 16", "4 17", 1)),
     "pose.dmat", "header says 4 cols x 17 rows"),
    ("dmat-word", edit_text("weights.dmat", set_value(10, "heavy")), "weights.dmat:12:", "'heavy'"),
    ("dmat-nan", edit_text("weights.dmat", set_value(10, "nan")), "weights.dmat:12:", "finite"),
    ("dmat-inf", edit_text("pose.dmat", set_value(3, "-inf")), "pose.dmat:5:", "finite"),
    ("dmat-binary-short", binary_weights_short, "weights.dmat", "bytes"),
    ("weights-rows", edit_matrix("weights.dmat", lambda w: w[:-1]), "weights.dmat",
     "2081 rows, but mesh.obj has 2082 vertices"),
    ("weights-cols", edit_matrix("weights.dmat", lambda w: w[:, :3] / w[:, :3].sum(1, keepdims=True).clip(1e-9)),
     "weights.dmat", "3 columns, but skeleton.bf has 4 joints"),
    ("weights-negative", edit_matrix("weights.dmat", negative_weight), "weights.dmat",
     "vertex 7, joint 0: negative weight"),
    ("weights-sum", edit_matrix("weights.dmat", halve_row), "weights.dmat", "vertex 11: weights sum"),
    ("pose-column-length", edit_matrix("pose.dmat", lambda p: p[:-1]), "pose.dmat",
     "pose columns hold 15 values"),
    ("pose-zero-quaternion", edit_matrix("pose.dmat", zero_quaternion), "pose.dmat",
     "pose 2, joint 1: zero quaternion"),
    ("pose-rest-only", edit_matrix("pose.dmat", lambda p: p[:, :1]), "pose.dmat", "pose 2"),
    ("bf-own-parent", replace_line("skeleton.bf", "2 1 0.0 0.5 0.0", "2 2 0.0 0.5 0.0"),
     "skeleton.bf:3:", "its own parent"),
    ("bf-parent-after", replace_line("skeleton.bf", "2 1 0.0 0.5 0.0", "2 3 0.0 0.5 0.0"),
     "skeleton.bf:3:", "comes after it"),
    ("bf-parent-out-of-range", replace_line("skeleton.bf", "2 1 0.0 0.5 0.0", "2 9 0.0 0.5 0.0"),
     "skeleton.bf:3:", "out of range"),
    ("bf-parent-below-minus-one", replace_line("skeleton.bf", "1 0 0.0 0.5 0.0", "1 -2 0.0 0.5 0.0"),
     "skeleton.bf:2:", "out of range"),
    ("bf-offset-word", replace_line("skeleton.bf", "1 0 0.0 0.5 0.0", "1 0 0.0 half 0.0"),
     "skeleton.bf:2:", "'half'"),
    ("bf-offset-nan", replace_line("skeleton.bf", "1 0 0.0 0.5 0.0", "1 0 0.0 nan 0.0"),
     "skeleton.bf:2:", "finite"),
    ("obj-index-zero", replace_line("mesh.obj", "f 1 3 2", "f 0 3 2"), "mesh.obj:", "index 0"),
    ("obj-index-beyond", replace_line("mesh.obj", "f 1 3 2", "f 1 3 2083"), "mesh.obj:",
     "vertex 2083, but the file has only 2082"),
    ("obj-index-huge", replace_line("mesh.obj", "f 1 3 2", "f 1 3 99999999999999999999999"),
     "mesh.obj:", "vertex 99999999999999999999999"),
    ("obj-no-faces", edit_text("mesh.obj", no_faces), "mesh.obj", "no faces"),
    ("obj-vertex-word", replace_line("mesh.obj", "v 0 -0.3 0", "v 0 low 0"), "mesh.obj:2:", "'low'"),
    ("obj-not-text", edit_bytes("mesh.obj", lambda b: b[:100] + b"\xff\xfe" + b[100:]),
     "mesh.obj:", "UTF-8"),
    ("dmat-header-zero-cols", edit_bytes("pose.dmat", lambda b: b"0 99999999999999999999"),
     "pose.dmat:1:", "99999999999999999999 rows"),
    ("dmat-header-empty", edit_text("weights.dmat", lambda t: "0 2082\n"), "weights.dmat:1:",
     "empty"),
    ("dmat-header-underscore", edit_text("pose.dmat", lambda t: t.replace("4 16", "4 1_6", 1)),
     "pose.dmat:1:", "'1_6'"),
    ("dmat-underscore", edit_text("weights.dmat", set_value(10, "1_0")), "weights.dmat:12:",
     "'1_0'"),
    ("weights-huge", edit_matrix("weights.dmat", huge_weights), "weights.dmat",
     "vertex 3, joint 0: weight 1e+308"),
    ("bf-offset-huge", replace_line("skeleton.bf", "1 0 0.0 0.5 0.0", "1 0 0.0 1e300 0.0"),
     "skeleton.bf:2:", "1e+12"),
    ("bf-chain-reach", all_of(replace_line("skeleton.bf", "1 0 0.0 0.5 0.0", "1 0 0.0 9e11 0.0"),
                              replace_line("skeleton.bf", "2 1 0.0 0.5 0.0", "2 1 0.0 9e11 0.0")),
     "skeleton.bf:3:", "joint 2"),
    ("bf-underscore", replace_line("skeleton.bf", "1 0 0.0 0.5 0.0", "1 0 0.0 0_5 0.0"),
     "skeleton.bf:2:", "'0_5'"),
    ("obj-vertex-huge", replace_line("mesh.obj", "v 0 -0.3 0", "v 0 1e308 0"), "mesh.obj:2:",
     "1e+12"),
    ("obj-underscore", replace_line("mesh.obj", "v 0 -0.3 0", "v 0 -0_3 0"), "mesh.obj:2:",
     "'-0_3'"),
    ("obj-unicode-digit", replace_line("mesh.obj", "f 1 3 2", "f 1 \u0663 2"), "mesh.obj:",
     "'\u0663'"),
    ("mesh-dev-zero", link_to("mesh.obj", "/dev/zero"), "mesh.obj", "outside the model folder"),
    ("pose-fifo", fifo_instead("pose.dmat"), "pose.dmat", "not a regular file"),
    ("mesh-link-outside", link_outside("mesh.obj"), "mesh.obj", "outside the model folder"),
    ("joints-count", edit_text("joints.txt", lambda t: t + "extra\n"), "joints.txt",
     "5 names for the 4 joints"),
    ("colors-rows", colours(lambda c: c[:-1]), "colors.dmat",
     "2081 rows, but mesh.obj has 2082 vertices"),
    ("colors-cols", colours(lambda c: np.hstack([c, c[:, :1]])), "colors.dmat",
     "4 columns, not 3"),
    ("colors-above-one", colours(set_entry(5, 1, 1.5)), "colors.dmat",
     "vertex 5, green: 1.5 is outside 0 to 1"),
    ("colors-negative", colours(set_entry(9, 2, -0.25)), "colors.dmat",
     "vertex 9, blue: -0.25 is outside 0 to 1"),
    ("colors-nan", all_of(colours(lambda c: c), edit_text("colors.dmat", set_value(10, "nan"))),
     "colors.dmat:12:", "finite"),
    ("colors-link-outside", all_of(colours(lambda c: c), link_outside("colors.dmat")),
     "colors.dmat", "outside the model folder"),
    ("colors-unreadable", all_of(colours(lambda c: c), directory_instead("colors.dmat")),
     "colors.dmat", "directory"),
    *[(f"missing-{name}", remove(name), name, "not found")
      for name in ("mesh.obj", "skeleton.bf", "weights.dmat", "pose.dmat")],
    *[(f"unreadable-{name}", directory_instead(name), name, "directory")
      for name in ("mesh.obj", "skeleton.bf", "weights.dmat", "pose.dmat", "joints.txt")],
]


@pytest.fixture
def broken_model(tmp_path):
    def make(corrupt) -> Path:
        folder = tmp_path / "model"
        shutil.copytree(CAPSULE, folder)
        corrupt(folder)
        return folder
    return make


def invoke(*args: str):
    return CliRunner().invoke(main, list(args), prog_name="skinrender")


def assert_clean_failure(result, *expected: str, code: int | None = None) -> str:
    """Non-zero exit, one 'skinrender: error:' line holding every expected text."""
    assert result.exit_code != 0, result.output
    if code is not None:
        assert result.exit_code == code, result.output
    assert result.exception is None or isinstance(result.exception, SystemExit), \
        f"escaped exception: {result.exception!r}"
    text = result.stderr.strip()
    assert "Traceback" not in result.output
    assert len(text.splitlines()) == 1, text
    assert text.startswith("skinrender: error: "), text
    for part in expected:
        assert part in text, f"{part!r} not in {text!r}"
    return text


def files_in(folder: Path) -> set[str]:
    return {p.name for p in folder.iterdir()}


@pytest.mark.parametrize("case, corrupt, named, problem", CASES, ids=[c[0] for c in CASES])
def test_broken_model_walk(broken_model, tmp_path, case, corrupt, named, problem):
    folder = broken_model(corrupt)
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    result = invoke("walk", "--model", str(folder), "--frames", "2", "--size", "32x24",
                    str(out_dir / "walk.gif"))
    assert_clean_failure(result, named, problem, code=1)
    assert files_in(out_dir) == set()


@pytest.mark.parametrize("case, corrupt, named, problem",
                         [c for c in CASES if c[0] in ("dmat-word", "bf-own-parent", "obj-index-zero",
                                                      "weights-sum", "missing-pose.dmat")],
                         ids=lambda c: c if isinstance(c, str) else "")
def test_broken_model_keeps_existing_output(broken_model, tmp_path, case, corrupt, named, problem):
    folder = broken_model(corrupt)
    out = tmp_path / "walk.gif"
    out.write_bytes(PREVIOUS)
    before = files_in(tmp_path)
    assert_clean_failure(invoke("walk", "--model", str(folder), "--frames", "2", "--size",
                                "32x24", str(out)), named, problem)
    assert out.read_bytes() == PREVIOUS
    assert files_in(tmp_path) == before


@pytest.mark.parametrize("command", [["info"], ["pose", "--pose", "2", "OUT.obj"],
                                     ["pose", "--t", "0.5", "--size", "32x24", "OUT.png"]])
def test_other_commands_report_the_file(broken_model, tmp_path, command):
    folder = broken_model(replace_line("skeleton.bf", "2 1 0.0 0.5 0.0", "2 2 0.0 0.5 0.0"))
    args = [a.replace("OUT", str(tmp_path / "out")) for a in command]
    result = invoke(args[0], "--model", str(folder), *args[1:])
    assert_clean_failure(result, "skeleton.bf:3:", "its own parent")
    assert not list(tmp_path.glob("out*"))


# --- bad options and output paths -------------------------------------------------------

OPTION_CASES = [
    ("frames-zero", ["--frames", "0"], "'--frames'"),
    ("frames-negative", ["--frames", "-4"], "'--frames'"),
    ("frames-word", ["--frames", "many"], "'--frames'"),
    ("size-garbage", ["--size", "huge"], "'--size'"),
    ("size-zero", ["--size", "0x10"], "'--size'"),
    ("size-too-big", ["--size", "100000x10"], "'--size'"),
    ("backend-unknown", ["--backend", "vulkan"], "'--backend'"),
    ("fps-zero", ["--fps", "0"], "'--fps'"),
    ("fps-nan", ["--fps", "nan"], "'--fps'"),
    ("fps-tiny", ["--fps", "0.001"], "'--fps'"),        # beyond GIF's longest delay
    ("fps-too-fast-for-gif", ["--fps", "60"], "'--fps'"),
    ("cycles-inf", ["--cycles", "inf"], "'--cycles'"),
    ("cycles-nan", ["--cycles", "nan"], "'--cycles'"),
    ("cycles-huge", ["--cycles", "1e308"], "'--cycles'"),       # gave a blank GIF
    ("cycles-above-max", ["--cycles", "1000000.5"], "'--cycles'"),
    ("model-missing", ["--model", "no-such-model"], "no-such-model"),
    ("ssaa-four", ["--ssaa", "4"], "'--ssaa'"),
    ("ssaa-too-large", ["--size", "8000x6000", "--ssaa", "3"], "'--ssaa'"),
    ("material-unknown", ["--material", "chrome"], "'--material'"),
]


@pytest.mark.parametrize("case, options, named", OPTION_CASES, ids=[c[0] for c in OPTION_CASES])
def test_bad_walk_options(tmp_path, case, options, named):
    out = tmp_path / "walk.gif"
    out.write_bytes(PREVIOUS)
    assert_clean_failure(invoke("walk", *options, str(out)), named)
    assert out.read_bytes() == PREVIOUS
    assert files_in(tmp_path) == {"walk.gif"}


@pytest.mark.parametrize("out, named", [
    ("missing/walk.gif", "missing"),
    ("walk.txt", "unknown output type"),
    ("walk.png", "pattern"),
    ("walk_%d_%d.png", "pattern"),
    ("walk_%5d.png", "pattern"),                         # spaces in file names
])
def test_bad_walk_output(tmp_path, out, named):
    result = invoke("walk", "--frames", "2", "--size", "32x24", str(tmp_path / out))
    assert_clean_failure(result, "OUT", named, code=2)
    assert files_in(tmp_path) == set()


@pytest.mark.parametrize("out, named", [("missing/pose.png", "missing"),
                                        ("pose.gif", "unknown output type"),
                                        ("folder.png", "is a folder"),
                                        ("folder.obj", "is a folder")])
def test_bad_pose_output(tmp_path, out, named):
    (tmp_path / "folder.png").mkdir()
    (tmp_path / "folder.obj").mkdir()
    result = invoke("pose", "--pose", "2", "--size", "32x24", str(tmp_path / out))
    assert_clean_failure(result, "OUT", named, code=2)
    assert files_in(tmp_path) == {"folder.png", "folder.obj"}


@pytest.mark.parametrize("options, named", [
    (["--pose", "9"], "capsule has poses 1..4, not 9"),
    (["--t", "nan"], "'--t'"),
    (["--t", "1.5"], "'--t'"),
])
def test_bad_pose_options(tmp_path, options, named):
    result = invoke("pose", "--model", "capsule", *options, "--size", "32x24", str(tmp_path / "p.png"))
    assert_clean_failure(result, named, code=2)
    assert files_in(tmp_path) == set()


@pytest.mark.parametrize("args, named", [
    (["compare", "--size", "10x10", "c.png"], "too small"),
    (["compare", "c.gif"], ".png"),
    (["compare", "sheet"], "is a folder"),
    (["build-assets", "--only", "nosuch", "models"], "no builder for nosuch"),
    (["pose", "--pose", "2", "--weights", "segment2"], "Missing argument 'OUT'"),
])
def test_bad_arguments_of_other_commands(tmp_path, monkeypatch, args, named):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "sheet").mkdir()
    assert_clean_failure(invoke(*args), named, code=2)
    assert files_in(tmp_path) == {"sheet"}


@pytest.mark.skipif(os.access("/sys", os.W_OK) and not os.path.ismount("/sys"),
                    reason="/sys is writable here")
@pytest.mark.parametrize("out", ["/sys/walk.gif", "/sys/walk_%03d.png"])
def test_unwritable_folder_is_one_line(out):
    result = invoke("walk", "--model", "capsule", "--frames", "2", "--size", "32x24", out)
    assert_clean_failure(result, "cannot write", code=1)


def test_a_full_disk_is_one_line_and_leaves_nothing(tmp_path, monkeypatch):
    import errno

    from PIL import Image

    from skinrender.output import png

    def full(self, *args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    def full_frame(path, image):        # the disk fills as the frame's file is written
        with open(path, "wb") as f:
            f.write(b"\x89PNG")
            raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(Image.Image, "save", full)        # a single image (Pillow's)
    monkeypatch.setattr(png, "save_png", full_frame)      # the frames (skinrender's)
    (tmp_path / "frames").mkdir()
    for out in ("frames", "pose.png"):
        command = ["walk", "--frames", "2"] if out == "frames" else ["pose", "--pose", "2"]
        result = invoke(*command, "--model", "capsule", "--size", "32x24", str(tmp_path / out))
        assert_clean_failure(result, "cannot write", "No space left on device", code=1)
    assert files_in(tmp_path) == {"frames"} and not list((tmp_path / "frames").iterdir())


def test_a_full_disk_while_writing_an_obj(tmp_path):
    import errno

    from skinrender.errors import SkinrenderError
    from skinrender.output import atomic_path

    target = tmp_path / "mesh.obj"
    with pytest.raises(SkinrenderError, match="mesh.obj: cannot write: No space left"):
        with atomic_path(target) as tmp:
            tmp.write_text("v 0 0 0\n")
            raise OSError(errno.ENOSPC, "No space left on device")
    assert files_in(tmp_path) == set()


def test_info_with_an_empty_pose_header_of_huge_height(broken_model):
    # Hypothesis found it: zero columns expect zero values, and numpy refused the shape.
    folder = broken_model(edit_bytes("pose.dmat", lambda b: b"0 99999999999999999999"))
    assert_clean_failure(invoke("info", "--model", str(folder)), "pose.dmat:1:", code=1)


# --- through a real process: exit codes and stderr as a user sees them -------------------

def run_cli(*args: str, prelude: str = "", cwd: Path = ROOT) -> subprocess.CompletedProcess:
    code = f"{prelude}\nfrom skinrender.cli import main\nmain(prog_name='skinrender')"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True,
                          cwd=cwd, env=env, timeout=60)


def assert_clean_process_failure(proc, code: int, *expected: str) -> None:
    assert proc.returncode == code, proc.stderr
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("skinrender: error: "), proc.stderr
    for part in expected:
        assert part in lines[0]
    assert proc.stdout == ""


def test_process_broken_model(broken_model, tmp_path):
    folder = broken_model(edit_text("weights.dmat", set_value(5, "nan")))
    out = tmp_path / "walk.gif"
    out.write_bytes(PREVIOUS)
    proc = subprocess.run([sys.executable, "-m", "skinrender", "walk", "--model", str(folder),
                           "--frames", "2", str(out)], capture_output=True, text=True, cwd=ROOT,
                          timeout=60)
    assert_clean_process_failure(proc, 1, "weights.dmat:7:", "finite")
    assert out.read_bytes() == PREVIOUS
    assert files_in(tmp_path) == {"model", "walk.gif"}


def test_process_bad_option(tmp_path):
    proc = run_cli("walk", "--frames", "0", str(tmp_path / "w.gif"))
    assert_clean_process_failure(proc, 2, "'--frames'", "walk --help")
    assert files_in(tmp_path) == set()


NO_GL = ("import skinrender.rendering.backends as r\n"
         "r.egl_available = r.osmesa_available = lambda: False")


def test_no_gl_at_all_names_the_packages(tmp_path):
    out = tmp_path / "walk.gif"
    out.write_bytes(PREVIOUS)
    env_free = {k: v for k, v in os.environ.items() if k != "PYOPENGL_PLATFORM"}
    proc = subprocess.run([sys.executable, "-c", NO_GL + "\nfrom skinrender.cli import main\n"
                           "main(prog_name='skinrender')", "walk", "--frames", "2", "--size",
                           "32x24", str(out)], capture_output=True, text=True, cwd=ROOT,
                          env=env_free, timeout=60)
    assert_clean_process_failure(proc, 1, "no OpenGL",
                                 "libosmesa6 libegl1 libegl-mesa0 libgl1-mesa-dri")
    assert out.read_bytes() == PREVIOUS
    assert files_in(tmp_path) == {"walk.gif"}


@pytest.mark.parametrize("backend, packages", [("egl", "libegl1 libegl-mesa0 libgl1-mesa-dri"),
                                               ("osmesa", "libosmesa6")])
def test_missing_backend_names_its_packages(tmp_path, backend, packages):
    proc = run_cli("pose", "--pose", "2", "--backend", backend, "--size", "32x24",
                   str(tmp_path / "p.png"), prelude=NO_GL)
    assert_clean_process_failure(proc, 1, backend, packages)
    assert files_in(tmp_path) == set()


def test_cli_import_stays_light():
    """``skinrender --help`` must not pay for numpy, pyrender, trimesh or OpenGL."""
    heavy = ("numpy", "pyrender", "trimesh", "OpenGL", "PIL", "imageio")
    code = ("import sys\nfrom skinrender.cli import main\n"
            "try:\n    main(['--help'], prog_name='skinrender')\nexcept SystemExit:\n    pass\n"
            "try:\n    main(['walk', '--help'], prog_name='skinrender')\nexcept SystemExit:\n    pass\n"
            f"print('HEAVY:', *[m for m in {heavy!r} if m in sys.modules])")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT,
                          timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert "Usage: skinrender walk" in proc.stdout
    assert proc.stdout.splitlines()[-1] == "HEAVY:", proc.stdout.splitlines()[-1]
