"""Property tests for the readers and the quaternion normalization: whatever the bytes,
only the project's own error type comes out, what a reader accepts follows its format
(numbers are ASCII decimals, every ``v`` line is a vertex), DMAT write-then-read is exact,
and any finite non-zero quaternion normalizes to a finite unit one.

``make test`` runs these with the "ci" profile of conftest.py (the same examples every
run); ``make fuzz`` with the "fuzz" profile (many more, from random seeds). Every failing
example fuzzing ever found is kept below as an ``@example``.
"""

from __future__ import annotations

import os
import re
import tempfile
import warnings

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from skinrender.errors import SkinrenderError
from skinrender.formats import read_bf, read_dmat, read_names, read_obj
from skinrender.formats.dmat import format_dmat, parse_dmat
from skinrender.quaternions import normalize_quaternions

READERS = {"obj": read_obj, "bf": read_bf, "dmat": read_dmat, "names": read_names}

# Lines built from the words these formats use, so that examples get past the first check.
WORDS = st.sampled_from(["v", "f", "vt", "vn", "#", "0", "1", "-1", "2", "3", "0.5", "-0.25",
                         "1e308", "1e999", "1e12", "1e13", "nan", "inf", "-inf", "x", "1/2/3",
                         "2//1", "-2", "0 0", "4 2", "2 1", "1_0", "-0_3", "+1", ".5", "\t",
                         "\u00a0", "\u0663", "\uff11", "\ufeff", "\ufeffv", "\r",
                         "99999999999999999999", "-99999999999999999999"])
LINES = st.lists(st.lists(WORDS, max_size=6).map(" ".join), max_size=12).map("\n".join)
# Text with a byte-order mark in front, as some editors save it.
BOM_LINES = LINES.map(lambda text: "\ufeff" + text)

# Files shaped like each format, with odd numbers and separators in their fields.
NUMBERS = st.one_of(
    st.floats().map(repr), st.integers(-10, 10).map(str), st.integers().map(str),
    st.text(alphabet="0123456789+-.eE_", min_size=1, max_size=8),
    st.sampled_from(["1e12", "-1e12", "1.0000001e12", "1e-320", "٣", "１", "0x10", "1,5"]),
    st.text(max_size=3))
SPACE = st.sampled_from([" ", " ", " ", "\t", "  ", "\u00a0", "\x0b", "\x1c", "\u3000"])


def joined(words: list[str], spaces: list[str]) -> str:
    return "".join(w + s for w, s in zip(words, spaces + [""] * len(words))).rstrip(" ")


def line_of(keyword: str | None, fields) -> st.SearchStrategy[str]:
    head = [] if keyword is None else [keyword]
    return st.tuples(fields, st.lists(SPACE, max_size=8)).map(
        lambda f: joined(head + list(f[0]), f[1]))


CORNERS = st.tuples(st.one_of(st.integers(-5, 8).map(str), NUMBERS),
                    st.sampled_from(["", "/1", "//2", "/1/1", "/"])).map("".join)
OBJ_TEXT = st.lists(st.one_of(line_of("v", st.lists(NUMBERS, min_size=2, max_size=5)),
                              line_of("f", st.lists(CORNERS, max_size=5)),
                              line_of(None, st.lists(WORDS, max_size=3))),
                    max_size=10).map("\n".join)
BF_TEXT = st.lists(st.tuples(st.integers(-2, 6).map(str), NUMBERS, NUMBERS, NUMBERS),
                   max_size=8).map(lambda rows: "\n".join(
                       f"{j} {p} {x} {y} {z}" for j, (p, x, y, z) in enumerate(rows)))
DMAT_TEXT = st.tuples(st.one_of(st.integers(0, 3).map(str), NUMBERS),
                      st.one_of(st.integers(0, 3).map(str), NUMBERS),
                      st.lists(NUMBERS, max_size=9)).map(
                          lambda h: f"{h[0]} {h[1]}\n" + "\n".join(h[2]))
SHAPED = {"obj": OBJ_TEXT, "bf": BF_TEXT, "dmat": DMAT_TEXT}

# Examples that once broke a reader (each found by Hypothesis, kept so that `make test`
# runs them every time).
FOUND = [
    b"0 99999999999999999999",     # DMAT: zero columns, 0 values, reshape refused the size
]

# The formats' number syntax (C's strtod and strtol, decimal): ASCII digits only.
FLOAT = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?", re.ASCII)
INTEGER = re.compile(r"[+-]?\d+", re.ASCII)


def read_bytes_with(reader, data: bytes):
    fd, name = tempfile.mkstemp(suffix=".txt")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        return reader(name)
    finally:
        os.unlink(name)


def read_or_none(reader, data: bytes):
    """The reader's result, or None after a one-line SkinrenderError; nothing else (no
    other exception, no warning) may come out."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            return read_bytes_with(reader, data)
        except SkinrenderError as e:
            assert "\n" not in str(e)
            return None


def statements(data: bytes, keyword: str | None) -> list[list[str]]:
    """The words of each ``keyword`` line, comments cut, as the OBJ and BF specs read them."""
    text = data.decode("utf-8").removeprefix("\ufeff")
    found = []
    for line in text.splitlines():
        words = line.split("#", 1)[0].split()
        if words and (keyword is None or words[0] == keyword):
            found.append(words)
    return found


def conforms(kind: str, data: bytes, result) -> None:
    """What a reader accepted follows its format."""
    if kind == "obj":
        vertices, faces = result
        v_lines = statements(data, "v")
        assert len(vertices) == len(v_lines)          # no v line dropped or invented
        for words in v_lines:
            assert all(FLOAT.fullmatch(w) for w in words[1:4]), words
        for words in statements(data, "f"):
            assert all(INTEGER.fullmatch(w.split("/")[0]) for w in words[1:]), words
        assert np.isfinite(vertices).all() and (np.abs(vertices) <= 1e12).all()
        assert ((faces >= 0) & (faces < len(vertices))).all()
    elif kind == "bf":
        parents, offsets = result
        rows = statements(data, None)
        assert len(parents) == len(rows)
        for words in rows:
            assert INTEGER.fullmatch(words[0]) and INTEGER.fullmatch(words[1]), words
            assert all(FLOAT.fullmatch(w) for w in words[2:5]), words
        assert np.isfinite(offsets).all() and (np.abs(offsets) <= 1e12).all()
    elif kind == "dmat":
        assert result.size > 0 and np.isfinite(result).all()
        first, _, body = data.removeprefix(b"\xef\xbb\xbf").partition(b"\n")
        header = first.split()
        if not all(INTEGER.fullmatch(w.decode()) for w in header):
            pytest.fail(f"header {first!r} accepted")
        if [int(w) for w in header] != [0, 0]:     # ASCII: every value a decimal number
            values = body.decode("utf-8").split()
            assert all(FLOAT.fullmatch(w) for w in values), values


def check(kind: str, data: bytes) -> None:
    result = read_or_none(READERS[kind], data)
    if result is not None:
        conforms(kind, data, result)


@pytest.mark.parametrize("kind", sorted(READERS))
@given(data=st.binary(max_size=300))
@example(data=FOUND[0])
def test_arbitrary_bytes(kind, data):
    check(kind, data)


@pytest.mark.parametrize("kind", sorted(READERS))
@given(text=st.one_of(LINES, BOM_LINES))
@example(text=FOUND[0].decode())
@example(text="\ufeffv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3")    # the BOM dropped vertex 1
@example(text="v -0_3 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3")       # read as -3
@example(text="0 -1 -0_3 0 0")
@example(text="1 1\n1_0")                                    # read as 10
@example(text="v 0 0 1e308\nv 1 0 0\nv 0 1 0\nf 1 2 3")
def test_arbitrary_lines(kind, text):
    check(kind, text.encode("utf-8"))


@pytest.mark.parametrize("kind", ["bf", "dmat", "obj"])
@given(data=st.data())
def test_files_shaped_like_the_format(kind, data):
    text = data.draw(st.one_of(SHAPED[kind], SHAPED[kind].map(lambda t: "\ufeff" + t)))
    check(kind, text.encode("utf-8"))


@given(header=st.sampled_from([b"0 0\n3 2\n", b"0 0\n1 1\n", b"0 0\n2 0\n", b"0 0\n",
                               b"0 0\n0 99999999999999999999\n", b"0 0\n-1 2\n"]),
       payload=st.binary(max_size=80))
def test_arbitrary_binary_dmat(header, payload):
    try:
        matrix = parse_dmat("m.dmat", header + payload)
    except SkinrenderError:
        return
    assert matrix.size > 0 and np.isfinite(matrix).all()


FINITE = st.floats(allow_nan=False, allow_infinity=False, width=64)
MATRICES = st.tuples(st.integers(1, 6), st.integers(1, 6)).flatmap(
    lambda shape: arrays(np.float64, shape, elements=FINITE))


@pytest.mark.parametrize("binary", [False, True], ids=["ascii", "binary"])
@given(matrix=MATRICES)
def test_dmat_round_trip_is_exact(binary, matrix):
    back = parse_dmat("m.dmat", format_dmat(matrix, binary=binary))
    assert back.shape == matrix.shape
    # Bit for bit, signed zeros included.
    assert back.astype("<f8").tobytes() == np.ascontiguousarray(matrix, "<f8").tobytes()


QUATERNIONS = arrays(np.float64, 4, elements=FINITE).filter(lambda q: q.any())


@given(q=QUATERNIONS)
@example(q=np.array([1e200, 1e200, 0.0, 0.0]))      # overflowed to a zero quaternion
@example(q=np.array([-1e308, 1e308, 1e308, -1e308]))
@example(q=np.array([1e-200, 0.0, 1e-200, 0.0]))    # underflowed to 0/0
@example(q=np.array([0.0, 0.0, 5e-324, 0.0]))        # the smallest subnormal
def test_any_finite_quaternion_normalizes(q):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        unit = normalize_quaternions(q)
    assert np.isfinite(unit).all()
    assert abs(np.sum(unit * unit) - 1.0) < 1e-12
    # The same direction: unit is q scaled by a positive factor.
    big = int(np.argmax(np.abs(q)))
    assert np.sign(unit[big]) == np.sign(q[big])
    np.testing.assert_allclose(unit / unit[big], q / q[big], rtol=1e-12, atol=1e-15)


def test_ordinary_quaternions_normalize_to_the_same_bits_as_before():
    # Scaling by a power of two is exact: q / |q| unchanged wherever it did not overflow.
    q = np.random.default_rng(5).normal(size=(2000, 4)) * 10.0 ** np.arange(-50, 50, 0.05)[:, None]
    assert normalize_quaternions(q).tobytes() == (q / np.linalg.norm(q, axis=-1, keepdims=True)).tobytes()


def test_a_zero_quaternion_is_refused():
    with pytest.raises(ValueError, match="zero quaternion"):
        normalize_quaternions(np.array([[1.0, 0, 0, 0], [0.0, 0, 0, 0]]))


def test_make_test_runs_the_same_examples_every_time(request):
    ci = settings.get_profile("ci")
    assert ci.derandomize and ci.database is None and ci.deadline is None
    fuzz = settings.get_profile("fuzz")
    assert not fuzz.derandomize and fuzz.database is not None
    assert fuzz.max_examples >= 10 * ci.max_examples
    if request.config.getoption("hypothesis_profile") is None:   # not `make fuzz`
        assert settings.default.derandomize and settings.default.database is None
