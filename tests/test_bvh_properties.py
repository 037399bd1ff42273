"""Property tests of the BVH reader (derandomized in the suite, many more under make fuzz):
a mangled take is read or refused with a FormatError, never another exception; and the
fast bulk reading of the MOTION rows accepts exactly what the token-by-token pass does,
with the same numbers."""

from __future__ import annotations

import numpy as np
from hypothesis import example, given
from hypothesis import strategies as st

from skinrender.formats.bvh_model import model_from_bvh
from skinrender.errors import FormatError
from skinrender.formats.bvh import _numbers, _rows_one_by_one, parse_bvh

from .bvh_helpers import SIMPLE

WORDS = st.sampled_from(["ROOT", "JOINT", "End", "Site", "OFFSET", "CHANNELS", "{", "}",
                         "MOTION", "Frames:", "Frame", "Time:", "Xrotation", "Zposition",
                         "Xscale", "3", "6", "7", "0", "-1", "0.5", "nan", "1e999", "1_0",
                         "\u0663", ".", "", "HIERARCHY", "Hips", "a:b"])
TOKENS = st.one_of(
    st.floats().map(repr), st.integers(-1000, 1000).map(str),
    st.text(alphabet="0123456789+-.eE_", min_size=1, max_size=8),
    st.sampled_from(["1e12", "-1e12", "1.0000001e12", "1e-320", "\u0663", "0x10", "1,5",
                     "inf", "-nan", "1e", "+.5", "5.", "1d5", "\u00a01", "1\x00", "1\x01"]))
SPACES = st.sampled_from([" ", "  ", "\t", " \t", "\x0b", "\x0c"])   # (CR: made LF first)


@st.composite
def mangled(draw):
    lines = SIMPLE.split("\n")
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, len(lines) - 1))
        action = draw(st.sampled_from(["word", "delete", "copy", "insert"]))
        words = lines[i].split()
        if action == "word" and words:
            words[draw(st.integers(0, len(words) - 1))] = draw(st.one_of(WORDS, TOKENS))
            lines[i] = " ".join(words)
        elif action == "delete":
            del lines[i]
        elif action == "copy":
            lines.insert(i, lines[i])
        else:
            lines.insert(i, " ".join(draw(st.lists(st.one_of(WORDS, TOKENS), max_size=4))))
    return "\n".join(lines)


@given(mangled())
@example(SIMPLE.replace("CHANNELS 3 Xrotation Yrotation Zrotation", "CHANNELS 0"))
@example(SIMPLE.replace("}\nMOTION", "}\n}\nMOTION"))
def test_a_mangled_take_is_read_or_refused_in_one_line(text):
    try:
        bvh = parse_bvh("take.bvh", text.encode("utf-8", "surrogatepass"))
    except FormatError as e:
        assert "\n" not in str(e) and str(e).startswith("take.bvh")
        return
    model = model_from_bvh(bvh)
    assert np.isfinite(model.parts[0].vertices).all()
    for clip in model.clips:
        for channel in clip.channels:
            assert np.isfinite(channel.values).all()


ROWS = st.lists(st.lists(st.tuples(TOKENS, SPACES), min_size=1, max_size=4), min_size=1,
                max_size=4)


@given(ROWS)
@example([[("1", " "), ("2", " ")], [("3", " "), ("4-5", " ")]])
@example([[("1_0", " ")]])
@example([[("1\u00a02", " ")]])
def test_the_bulk_reading_agrees_with_the_token_by_token_pass(rows):
    text = "\n".join("".join(token + space for token, space in row) for row in rows)
    body = text.encode("utf-8")
    lines = body.split(b"\n")
    width = len(lines[0].split()) if lines and lines[0].split() else 1
    fast = _numbers(body)
    try:
        slow = _rows_one_by_one("take.bvh", lines, width, 1)
    except FormatError:
        slow = None
    if fast is not None and fast.shape[1] == width:
        assert slow is not None, text
        np.testing.assert_array_equal(fast, slow)    # nan == nan here, as both read it
