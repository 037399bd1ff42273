"""Finite but extreme numbers: coordinates beyond what can be rendered are refused in one
line naming the file and line, extreme quaternions are the rotations they point to, the
walk's cycles stay where its phases are exact, and no numpy warning ever reaches a user."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from skinrender.errors import FormatError
from skinrender.formats import read_bf, read_obj

from .test_bad_input import (CAPSULE, assert_clean_process_failure, edit_matrix, files_in,
                             invoke, replace_line, run_cli)


def write(tmp_path, name, content: str) -> Path:
    path = tmp_path / name
    path.write_text(content)
    return path


# --- coordinates beyond what can be rendered --------------------------------------------

@pytest.mark.parametrize("coordinate", ["1e308", "-1e13", "1.0000001e12"])
def test_obj_refuses_coordinates_beyond_the_limit(tmp_path, coordinate):
    path = write(tmp_path, "m.obj", f"v 0 0 0\nv 1 0 0\nv 0 {coordinate} 0\nf 1 2 3\n")
    with pytest.raises(FormatError) as info:
        read_obj(path)
    assert info.value.line == 3
    assert coordinate in str(info.value) and "1e+12" in str(info.value)


def test_obj_keeps_coordinates_at_the_limit(tmp_path):
    vertices, _ = read_obj(write(tmp_path, "m.obj", "v 0 0 -1e12\nv 1e12 0 0\nv 0 1e-300 0\nf 1 2 3\n"))
    assert vertices[1, 0] == 1e12 and vertices[0, 2] == -1e12 and vertices[2, 1] == 1e-300


def test_bf_refuses_an_offset_beyond_the_limit(tmp_path):
    path = write(tmp_path, "s.bf", "0 -1 0 0 0\n1 0 0 1e300 0\n")
    with pytest.raises(FormatError) as info:
        read_bf(path)
    assert info.value.line == 2 and "1e300" in str(info.value)


def test_bf_refuses_a_chain_that_reaches_beyond_the_limit(tmp_path):
    # Each offset is within the limit, but the chain's sum is not: posed, the last joint
    # can stand 1.1e12 from the origin (4e11 + 7e11, with the second rotated).
    path = write(tmp_path, "s.bf", "0 -1 4e11 0 0\n1 0 0 0 0\n2 1 0 7e11 0\n3 -1 9e11 0 0\n")
    with pytest.raises(FormatError) as info:
        read_bf(path)
    assert info.value.line == 3 and "joint 2" in str(info.value)
    assert "1.1e+12" in str(info.value)


def test_bf_keeps_a_chain_within_the_limit(tmp_path):
    parents, _ = read_bf(write(tmp_path, "s.bf", "0 -1 3e11 4e11 0\n1 0 0 0 4e11\n2 -1 1e12 0 0\n"))
    assert parents.tolist() == [-1, 0, -1]




# --- the walk's phases ---------------------------------------------------------------

def test_the_most_cycles_still_give_exact_phases():
    from fractions import Fraction

    from skinrender.animation import walk_parameters
    from skinrender.api.options import MAX_CYCLES

    frames = 7
    cycles = MAX_CYCLES - 0.25
    # The exact walk parameter: sin of 2π times the fractional part of cycles·k/N.
    exact = [np.sin(2 * np.pi * float(Fraction(cycles) * k / frames % 1)) for k in range(frames)]
    np.testing.assert_allclose(walk_parameters(frames, cycles), exact, rtol=0, atol=1e-8)


# --- pose quaternions of any length, and numpy warnings -------------------------------

def set_quaternion(*q: float):
    def change(p):
        p[4:8, 1] = q          # pose 2, joint 1
        return p
    return change


scale_quaternion = set_quaternion(1e200, 1e200, 0.0, 0.0)       # 90 degrees about x


def vertex_lines(path: Path) -> list[str]:
    return [line for line in path.read_text().splitlines() if not line.startswith("#")]


@pytest.mark.parametrize("scale", [1e200, 1e-300])
@pytest.mark.parametrize("choice", [["--pose", "2"], ["--t", "0.5"]])
def test_an_extreme_pose_quaternion_is_the_rotation_it_points_to(tmp_path, choice, scale):
    outputs = []
    for name, change in (("huge", set_quaternion(scale, scale, 0.0, 0.0)),
                         ("plain", set_quaternion(1.0, 1.0, 0.0, 0.0))):
        folder = tmp_path / name / "model"
        shutil.copytree(CAPSULE, folder)
        edit_matrix("pose.dmat", change)(folder)
        out = tmp_path / f"{name}.obj"
        result = invoke("pose", "--model", str(folder), *choice, str(out))
        assert result.exit_code == 0, result.output
        outputs.append(vertex_lines(out))
    huge, plain = outputs
    assert huge == plain
    assert not any("nan" in line for line in huge)
    # ... and it does rotate: the posed mesh is not the rest mesh.
    rest = tmp_path / "rest.obj"
    assert invoke("pose", "--model", str(CAPSULE), "--pose", "1", str(rest)).exit_code == 0
    assert vertex_lines(rest) != huge


def test_a_numpy_warning_becomes_one_line(tmp_path):
    prelude = ("import numpy as np, skinrender.loading as l\n"
               "def overflowing(name):\n    return np.float64(1e308) * np.float64(10)\n"
               "l.load_model = overflowing")
    proc = run_cli("pose", "--pose", "2", str(tmp_path / "p.obj"), prelude=prelude)
    assert_clean_process_failure(proc, 1, "numerical", "overflow encountered")
    assert files_in(tmp_path) == set()


def test_extreme_numbers_print_no_warnings(tmp_path):
    folder = tmp_path / "model"
    shutil.copytree(CAPSULE, folder)
    edit_matrix("pose.dmat", scale_quaternion)(folder)
    out = tmp_path / "pose.obj"
    proc = run_cli("pose", "--model", str(folder), "--t", "0.5", str(out))
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr
    replace_line("mesh.obj", "v 0 -0.3 0", "v 0 1e308 0")(folder)
    proc = run_cli("info", "--model", str(folder))
    assert_clean_process_failure(proc, 1, "mesh.obj:2:", "1e+12")


