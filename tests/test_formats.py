"""The readers and writers, against hand-written files and libigl."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from skinrender.errors import FormatError
from skinrender.formats import read_bf, read_dmat, read_names, read_obj, write_bf, write_dmat, write_obj
from skinrender.formats.dmat import format_dmat

from .conftest import ROOT


def write(tmp_path, name, content):
    path = tmp_path / name
    path.write_bytes(content if isinstance(content, bytes) else content.encode())
    return path


# --- OBJ ------------------------------------------------------------------------------

SQUARE = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"


@pytest.mark.parametrize("face", [
    "f 1 2 3 4", "f 1/1 2/2 3/3 4/4", "f 1//1 2//2 3//3 4//4", "f 1/1/1 2/2/2 3/3/3 4/4/4",
    "f -4 -3 -2 -1", "f -4/1/1 -3/2/2 -2//3 -1",
])
def test_obj_corner_forms_and_negative_indices_fan_triangulate(tmp_path, face):
    path = write(tmp_path, "m.obj", SQUARE + "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                 "vn 0 0 1\nvn 0 0 1\nvn 0 0 1\nvn 0 0 1\n" + face + "\n")
    vertices, faces = read_obj(path)
    assert vertices.shape == (4, 3)
    assert faces.tolist() == [[0, 1, 2], [0, 2, 3]]


def test_obj_negative_indices_are_relative_to_the_vertices_so_far(tmp_path):
    path = write(tmp_path, "m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n"
                 "v 5 5 5\nv 6 5 5\nf -1 -2 -5\n")
    _, faces = read_obj(path)
    assert faces.tolist() == [[0, 1, 2], [4, 3, 0]]


def test_obj_ignores_comments_groups_materials_and_keeps_unreferenced_vertices(tmp_path):
    text = ("# a comment\nmtllib a.mtl\no thing\ng group\ns 1\nusemtl red\n"
            "v 0 0 0 1.0\nv 9 9 9\nv 1 0 0  # trailing comment\nv 0 1 0 0.5 0.5 0.5\n"
            "f 1 3 4\nl 1 2\n")
    vertices, faces = read_obj(write(tmp_path, "m.obj", text))
    np.testing.assert_array_equal(vertices, [[0, 0, 0], [9, 9, 9], [1, 0, 0], [0, 1, 0]])
    assert faces.tolist() == [[0, 2, 3]]


@pytest.mark.parametrize("text, line, words", [
    (SQUARE + "f 0 1 2\n", 5, "index 0"),
    (SQUARE + "f 1 2 9\n", 5, "vertex 9"),
    (SQUARE + "f 1 2\n", 5, "at least 3"),
    (SQUARE + "f -5 1 2\n", 5, "before the first"),
    (SQUARE + "f a b c\n", 5, "vertex index"),
    ("v 0 0\nf 1 1 1\n", 1, "x y z"),
    ("v 0 zero 0\n", 1, "expected a number"),
    ("v 0 nan 0\n", 1, "finite"),
])
def test_obj_errors_name_the_line(tmp_path, text, line, words):
    path = write(tmp_path, "m.obj", text)
    with pytest.raises(FormatError) as info:
        read_obj(path)
    assert info.value.line == line
    assert words in str(info.value)
    assert str(info.value).startswith(f"{path}:{line}: ")


def test_obj_without_faces_is_an_error(tmp_path):
    with pytest.raises(FormatError, match="no faces"):
        read_obj(write(tmp_path, "m.obj", SQUARE))


def test_obj_round_trip_keeps_order(tmp_path):
    rng = np.random.default_rng(1)
    vertices = rng.normal(size=(50, 3))
    faces = rng.integers(0, 50, size=(30, 3))
    normals = rng.normal(size=(50, 3))
    write_obj(tmp_path / "m.obj", vertices, faces, normals, header="test")
    read_vertices, read_faces = read_obj(tmp_path / "m.obj")
    np.testing.assert_allclose(read_vertices, vertices, rtol=1e-8, atol=1e-8)
    np.testing.assert_array_equal(read_faces, faces)


# --- DMAT -----------------------------------------------------------------------------

def test_dmat_ascii_is_column_major(tmp_path):
    path = write(tmp_path, "m.dmat", "2 3\n1\n2\n3\n4\n5\n6\n")
    np.testing.assert_array_equal(read_dmat(path), [[1, 4], [2, 5], [3, 6]])


def test_dmat_ascii_accepts_any_whitespace(tmp_path):
    path = write(tmp_path, "m.dmat", "2 2\n1 2\r\n 3\t4\n\n")
    np.testing.assert_array_equal(read_dmat(path), [[1, 3], [2, 4]])


def test_dmat_binary_by_hand(tmp_path):
    values = np.array([1.5, -2.0, 3.25, 4.0, 5.0, 6.0])          # column-major, 3 rows
    path = write(tmp_path, "m.dmat", b"0 0\n2 3\n" + values.astype("<f8").tobytes())
    np.testing.assert_array_equal(read_dmat(path), values.reshape(2, 3).T)


@pytest.mark.parametrize("binary", [False, True])
def test_dmat_round_trip_is_exact(tmp_path, binary):
    matrix = np.random.default_rng(2).normal(size=(7, 3)) * 10.0 ** np.arange(-3, 4)[:, None]
    write_dmat(tmp_path / "m.dmat", matrix, binary=binary)
    np.testing.assert_array_equal(read_dmat(tmp_path / "m.dmat"), matrix)


@pytest.mark.parametrize("binary", [False, True])
def test_dmat_agrees_with_libigl_both_ways(tmp_path, binary):
    igl = pytest.importorskip("igl")
    matrix = np.random.default_rng(3).normal(size=(5, 4))
    ours, theirs = tmp_path / "ours.dmat", tmp_path / "theirs.dmat"
    write_dmat(ours, matrix, binary=binary)
    igl.writeDMAT(str(theirs), matrix, not binary)
    np.testing.assert_array_equal(np.asarray(igl.readDMAT(str(ours))), matrix)
    np.testing.assert_allclose(read_dmat(theirs), matrix, rtol=1e-15)


def test_dmat_reads_the_corpus_binary_weights(corpus_ogre):
    weights = read_dmat(corpus_ogre / "weights.dmat")
    assert weights.shape == (28837, 15)
    np.testing.assert_allclose(weights.sum(axis=1), 1.0, atol=1e-3)


@pytest.mark.parametrize("content, words, line", [
    ("2 3\n1\n2\n3\n4\n5\n", "6 values", None),
    ("2 3\n1\n2\n3\n4\n5\n6\n7\n", "6 values", None),
    ("2 2\n1\n2\nthree\n4\n", "'three'", 4),
    ("2 2\n1\n2\nnan\n4\n", "not a finite", 4),
    ("2 2\n1\ninf\n3\n4\n", "not a finite", 3),
    ("two 2\n1\n", "header", 1),
    ("2\n1 2\n", "header", 1),
    ("", "header", 1),
    (b"0 0\n2 2\n" + b"\x00" * 31, "32 bytes", None),
    (b"0 0\n2 2\n" + b"\x00" * 33, "32 bytes", None),
    (b"0 0\n1 1\n" + np.array([np.nan]).tobytes(), "not a finite", None),
])
def test_dmat_errors(tmp_path, content, words, line):
    path = write(tmp_path, "m.dmat", content)
    with pytest.raises(FormatError) as info:
        read_dmat(path)
    assert words in str(info.value)
    assert info.value.line == line
    assert str(info.value).startswith(str(path))


def test_dmat_writer_refuses_non_matrices():
    with pytest.raises(ValueError):
        format_dmat(np.zeros(3))


# --- BF and names ---------------------------------------------------------------------

def test_bf_with_several_roots_and_extra_columns(tmp_path):
    path = write(tmp_path, "s.bf", "0 -1 0 1 0\n1 0 0 0.5 0 extra\n# comment\n\n"
                 "2 -1 3 0 0\n3 2 1 0 0 7 8\n")
    parents, offsets = read_bf(path)
    assert parents.tolist() == [-1, 0, -1, 2]
    np.testing.assert_array_equal(offsets, [[0, 1, 0], [0, 0.5, 0], [3, 0, 0], [1, 0, 0]])


@pytest.mark.parametrize("content, line, words", [
    ("0 -1 0 0 0\n1 1 0 0 0\n", 2, "its own parent"),
    ("0 -1 0 0 0\n1 2 0 0 0\n2 0 0 0 0\n", 2, "comes after it"),
    ("0 -1 0 0 0\n1 5 0 0 0\n", 2, "out of range"),
    ("0 -2 0 0 0\n", 1, "out of range"),
    ("0 -1 0 x 0\n", 1, "offset"),
    ("0 -1 0 0\n", 1, "jointID parentID"),
    ("0 -1 0 0 0\n3 0 0 0 0\n", 2, "joint ID 3"),
    ("0 -1.5 0 0 0\n", 1, "parent ID"),
])
def test_bf_errors_name_the_line(tmp_path, content, line, words):
    path = write(tmp_path, "s.bf", content)
    with pytest.raises(FormatError) as info:
        read_bf(path)
    assert info.value.line == line
    assert words in str(info.value)


def test_bf_round_trip(tmp_path):
    parents = np.array([-1, 0, 1, -1, 3])
    offsets = np.random.default_rng(4).normal(size=(5, 3))
    write_bf(tmp_path / "s.bf", parents, offsets)
    read_parents, read_offsets = read_bf(tmp_path / "s.bf")
    np.testing.assert_array_equal(read_parents, parents)
    np.testing.assert_array_equal(read_offsets, offsets)


def test_names_skip_blank_lines(tmp_path):
    assert read_names(write(tmp_path, "j.txt", "root\n\n  spine \nhead\n")) == ["root", "spine", "head"]


def test_missing_file_is_a_format_error(tmp_path):
    with pytest.raises(FormatError, match="file not found"):
        read_obj(tmp_path / "nope.obj")


# --- counts, sizes and numbers the files cannot be trusted with -------------------------

@pytest.mark.parametrize("content, words", [
    (b"0 99999999999999999999", "99999999999999999999 rows"),   # found by Hypothesis
    (b"99999999999999999999 0\n", "99999999999999999999 cols"),
    (b"2147483648 1\n", "2147483648 cols"),
    (b"0 3\n", "empty"),
    (b"3 0\n", "empty"),
    (b"0 0\n", "empty"),
    (b"0 0\n \n", "empty"),
    (b"-1 2\n", "negative"),
    (b"0 0\n0 5\n", "empty"),
    (b"0 0\n-1 1\n", "negative"),
    (b"0 0\n99999999999 99999999999999999999\n", "99999999999 cols"),
    (b"0 0\n1 99999999999999999999\n" + b"\x00" * 8, "99999999999999999999 rows"),
    (b"2147483647 1\n1\n", "(2147483647 values), but 1 values follow"),   # the largest size
    (b"1 " + b"9" * 5000 + b"\n1\n", "9999999999"),       # int() refuses 5000 digits
])
def test_dmat_header_sizes_are_refused_in_one_line(tmp_path, content, words):
    path = write(tmp_path, "m.dmat", content)
    with pytest.raises(FormatError) as info:
        read_dmat(path)
    assert words in str(info.value)
    assert "\n" not in str(info.value)
    assert str(info.value).startswith(str(path))


UNICODE_THREE = "\u0663"      # ARABIC-INDIC DIGIT THREE: float() and int() take it as 3
WIDE_ONE = "\uff11"           # FULLWIDTH DIGIT ONE


@pytest.mark.parametrize("text, line, token", [
    ("v -0_3 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", 1, "-0_3"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0_3\n", 4, "0_3"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -0_1\n", 4, "-0_1"),
    (f"v 0 {UNICODE_THREE} 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", 1, UNICODE_THREE),
    (f"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 {WIDE_ONE}\n", 4, WIDE_ONE),
    ("v 0 0 1e5_0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", 1, "1e5_0"),
])
def test_obj_numbers_are_ascii_decimals_without_underscores(tmp_path, text, line, token):
    path = write(tmp_path, "m.obj", text)
    with pytest.raises(FormatError) as info:
        read_obj(path)
    assert info.value.line == line
    assert repr(token) in str(info.value)


@pytest.mark.parametrize("text, line, token", [
    ("0 -1 -0_3 0 0\n", 1, "-0_3"),
    ("0_0 -1 0 0 0\n", 1, "0_0"),
    ("0 -1 0 0 0\n1 0_0 0 0 0\n", 2, "0_0"),
    (f"0 -1 0 0 0\n1 0 {UNICODE_THREE} 0 0\n", 2, UNICODE_THREE),
    (f"0 -1 0 0 0\n{WIDE_ONE} 0 0 0 0\n", 2, WIDE_ONE),
])
def test_bf_numbers_are_ascii_decimals_without_underscores(tmp_path, text, line, token):
    path = write(tmp_path, "s.bf", text)
    with pytest.raises(FormatError) as info:
        read_bf(path)
    assert info.value.line == line
    assert repr(token) in str(info.value)


@pytest.mark.parametrize("content, line, token", [
    ("1 2\n1_0\n2\n", 2, "1_0"),
    ("1 1\n1e1_0\n", 2, "1e1_0"),
    ("1_0 1\n" + "1\n" * 10, 1, "1_0"),
    ("1 1_0\n" + "1\n" * 10, 1, "1_0"),
    (f"1 {WIDE_ONE}\n1\n", 1, WIDE_ONE),
    (f"1 1\n{UNICODE_THREE}\n", 2, UNICODE_THREE),
])
def test_dmat_numbers_are_ascii_decimals_without_underscores(tmp_path, content, line, token):
    path = write(tmp_path, "m.dmat", content)
    with pytest.raises(FormatError) as info:
        read_dmat(path)
    assert info.value.line == line
    assert repr(token) in str(info.value)


def test_signs_and_exponent_forms_still_read(tmp_path):
    vertices, _ = read_obj(write(tmp_path, "m.obj", "v +1 -.5 1.e3\nv 1E-2 -0.3 1e-3\nv 0 1 0\n"
                                 "f 1 +2 003\n"))
    np.testing.assert_array_equal(vertices[:2], [[1, -0.5, 1000], [0.01, -0.3, 0.001]])
    np.testing.assert_array_equal(read_dmat(write(tmp_path, "m.dmat", "+1 2\n+.5\n-1e-3\n")),
                                  [[0.5], [-0.001]])


BOM = "\ufeff"


def test_a_bom_before_the_first_vertex_keeps_it(tmp_path):
    vertices, faces = read_obj(write(tmp_path, "m.obj", BOM + "v 5 6 7\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"))
    assert vertices.tolist() == [[5, 6, 7], [1, 0, 0], [0, 1, 0]]
    assert faces.tolist() == [[0, 1, 2]]


def test_a_bom_is_stripped_by_every_text_reader(tmp_path):
    parents, offsets = read_bf(write(tmp_path, "s.bf", BOM + "0 -1 1 2 3\n1 0 0 1 0\n"))
    assert parents.tolist() == [-1, 0] and offsets[0].tolist() == [1, 2, 3]
    np.testing.assert_array_equal(read_dmat(write(tmp_path, "m.dmat", BOM + "1 2\n4\n5\n")), [[4], [5]])
    binary = (BOM + "0 0\n1 1\n").encode() + np.array([2.5]).tobytes()
    np.testing.assert_array_equal(read_dmat(write(tmp_path, "b.dmat", binary)), [[2.5]])
    assert read_names(write(tmp_path, "j.txt", BOM + "root\nhip\n")) == ["root", "hip"]


def test_a_device_is_refused_without_reading_it(tmp_path):
    link = tmp_path / "mesh.obj"
    link.symlink_to("/dev/zero")
    for reader in (read_obj, read_bf, read_dmat, read_names):
        with pytest.raises(FormatError, match="not a regular file"):
            reader(link)


def test_a_fifo_is_refused_without_waiting_for_a_writer(tmp_path):
    import threading

    fifo = tmp_path / "pose.dmat"
    os.mkfifo(fifo)
    outcome = []

    def read() -> None:
        try:
            read_dmat(fifo)
        except FormatError as e:
            outcome.append(str(e))

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    reader.join(timeout=10)
    if reader.is_alive():   # blocked in open(): let it go before failing
        os.close(os.open(fifo, os.O_WRONLY | os.O_NONBLOCK))
        reader.join(timeout=10)
        pytest.fail("reading a FIFO waited for a writer")
    assert len(outcome) == 1 and "not a regular file" in outcome[0]


def test_files_beyond_the_size_limit_are_refused(tmp_path, monkeypatch):
    from skinrender import files

    monkeypatch.setattr(files, "MAX_FILE_BYTES", 64)
    write(tmp_path, "ok.txt", "a\n" * 32)
    assert read_names(tmp_path / "ok.txt") == ["a"] * 32
    path = write(tmp_path, "big.txt", "a\n" * 32 + "b")
    with pytest.raises(FormatError, match="65 bytes, more than the 64 bytes"):
        read_names(path)


def test_the_size_limit_is_generous():
    from skinrender.files import MAX_FILE_BYTES

    assert MAX_FILE_BYTES >= 2 ** 31


def test_reading_does_not_reserve_the_size_limit(tmp_path):
    # read(MAX_FILE_BYTES + 1) would allocate 2 GiB for every file: a MemoryError where
    # address space is limited. Here 1.5 GiB is, and a small file must still read.
    import subprocess
    import sys

    path = write(tmp_path, "j.txt", "hip\n")
    code = ("import resource\nresource.setrlimit(resource.RLIMIT_AS, (3 << 29, 3 << 29))\n"
            "from skinrender.formats import read_names\n"
            f"print(len(read_names({str(path)!r})))")
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=env, timeout=60)
    assert proc.returncode == 0 and proc.stdout == "1\n", proc.stderr


def test_a_link_inside_the_model_folder_is_followed(tmp_path):
    import shutil

    from skinrender.formats.folder import read_folder

    folder = tmp_path / "model"
    shutil.copytree(ROOT / "assets" / "capsule", folder)
    (folder / "parts").mkdir()
    (folder / "mesh.obj").rename(folder / "parts" / "real.obj")
    (folder / "mesh.obj").symlink_to(Path("parts") / "real.obj")
    model = read_folder(folder)
    assert model.vertices.shape == (2082, 3)
