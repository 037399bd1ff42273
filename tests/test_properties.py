"""Property tests for the readers: whatever the bytes, only the project's own error type
comes out, and DMAT write-then-read is exact."""

from __future__ import annotations

import os
import tempfile

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from skinrender.errors import SkinrenderError
from skinrender.formats import read_bf, read_dmat, read_names, read_obj
from skinrender.formats.dmat import format_dmat, parse_dmat

SETTINGS = settings(max_examples=300, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])

READERS = {"obj": read_obj, "bf": read_bf, "dmat": read_dmat, "names": read_names}

# Lines built from the words these formats use, so that examples get past the first check.
WORDS = st.sampled_from(["v", "f", "vt", "vn", "#", "0", "1", "-1", "2", "3", "0.5", "-0.25",
                         "1e308", "1e999", "nan", "inf", "-inf", "x", "1/2/3", "2//1", "-2",
                         "0 0", "4 2", "2 1", "1_0", "\t", "\u00a0", "\u0663", "99999999999999999999"])
LINES = st.lists(st.lists(WORDS, max_size=6).map(" ".join), max_size=12).map("\n".join)


def read_bytes_with(reader, data: bytes):
    fd, name = tempfile.mkstemp(suffix=".txt")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        return reader(name)
    finally:
        os.unlink(name)


def only_own_errors(reader, data: bytes) -> None:
    try:
        read_bytes_with(reader, data)
    except SkinrenderError as e:
        assert "\n" not in str(e)


@pytest.mark.parametrize("kind", sorted(READERS))
@SETTINGS
@given(data=st.binary(max_size=300))
def test_arbitrary_bytes(kind, data):
    only_own_errors(READERS[kind], data)


@pytest.mark.parametrize("kind", sorted(READERS))
@SETTINGS
@given(text=LINES)
def test_arbitrary_lines(kind, text):
    only_own_errors(READERS[kind], text.encode("utf-8"))


@SETTINGS
@given(header=st.sampled_from([b"0 0\n3 2\n", b"0 0\n1 1\n", b"0 0\n2 0\n", b"0 0\n"]),
       payload=st.binary(max_size=80))
def test_arbitrary_binary_dmat(header, payload):
    try:
        matrix = parse_dmat("m.dmat", header + payload)
    except SkinrenderError:
        return
    assert np.isfinite(matrix).all()


FINITE = st.floats(allow_nan=False, allow_infinity=False, width=64)
MATRICES = st.tuples(st.integers(0, 6), st.integers(0, 6)).flatmap(
    lambda shape: arrays(np.float64, shape, elements=FINITE))


@pytest.mark.parametrize("binary", [False, True], ids=["ascii", "binary"])
@SETTINGS
@given(matrix=MATRICES)
def test_dmat_round_trip_is_exact(binary, matrix):
    back = parse_dmat("m.dmat", format_dmat(matrix, binary=binary))
    assert back.shape == matrix.shape
    # Bit for bit, signed zeros included.
    assert back.astype("<f8").tobytes() == np.ascontiguousarray(matrix, "<f8").tobytes()
