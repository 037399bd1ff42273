"""What an output writes (skinrender/output/targets.py): which names a frame pattern
gives, and whether two patterns give one, checked against Python's own % formatting."""

from __future__ import annotations

import os

import pytest
from hypothesis import given, strategies as st

from skinrender.output.targets import (File, Sequence, clash, common_name, frame_writes,
                                       names_match, split_pattern)


def produces(pattern: str, name: str) -> bool:
    """Does ``pattern % k`` give ``name`` for some k >= 0 (by formatting, not a regex)?"""
    head, _, tail = split_pattern(pattern)
    middle = name[len(head):len(name) - len(tail)] if len(name) >= len(head) + len(tail) \
        else ""
    if not (name.startswith(head) and name.endswith(tail) and middle.isascii()
            and middle.isdigit()):
        return False
    return pattern % int(middle) == name


@pytest.mark.parametrize("first, second, expected", [
    ("frame_%04d.png", "frame_%d.png", "frame_1000.png"),
    ("frame_%04d.png", "frame_%04d.png", "frame_0000.png"),
    ("frame_%04d.png", "frame_%05d.png", "frame_10000.png"),
    ("frame_%04d.png", "frame_%04d_mask.png", None),
    ("a%d.png", "a1%d.png", "a10.png"),           # a%d at 10, a1%d at 0
    ("%d.png", "0%d.png", None),                  # %d gives no leading zero but 0 itself
    ("%03d.png", "0%d.png", "010.png"),
    ("walk_%03d.png", "frame_%04d.png", None),
    ("x%d1", "x1%d", "x11"),
    # No name of the shortest length (100 is not 1%d's), a longer one: 1%d at 100
    ("%d00", "1%d", "1100"),
    ("%d01", "11%d", "11101"),
])
def test_two_patterns_meet_where_some_frame_numbers_give_one_name(first, second, expected):
    assert common_name(first, second) == expected
    assert common_name(second, first) == expected
    if expected is not None:
        assert produces(first, expected) and produces(second, expected)


LITERAL = st.text(alphabet="0a1", max_size=2)
PATTERN = st.builds(lambda head, width, tail: f"{head}%{'0' + str(width) if width else ''}d{tail}",
                    LITERAL, st.integers(0, 3), LITERAL)
NUMBERS = range(1200)


@given(PATTERN, PATTERN)
def test_a_common_name_is_given_by_both_and_none_means_none_is(first, second):
    found = common_name(first, second)
    if found is not None:
        assert produces(first, found) and produces(second, found), found
        return
    for k in NUMBERS:
        assert not produces(second, first % k), (first % k)
        assert not produces(first, second % k), (second % k)


@given(PATTERN, st.integers(0, 10 ** 6))
def test_names_match_is_what_formatting_gives(pattern, k):
    assert names_match(pattern, pattern % k)
    other = str(k).zfill(8)
    assert names_match(pattern, other) == produces(pattern, other)


def test_entries_clash_where_they_land(tmp_path):
    (tmp_path / "fr").mkdir()
    os.symlink("fr", tmp_path / "alias")
    frames = frame_writes(tmp_path / "fr", views=None, depth=True)
    assert frames == (Sequence(str(tmp_path / "fr" / "frame_%04d.png")),
                      Sequence(str(tmp_path / "fr" / "frame_%04d_depth.npy")))
    depth = (File(str(tmp_path / "alias" / "frame_0012_depth.npy")),)
    assert clash(depth, frames)[2] == str(tmp_path / "fr" / "frame_0012_depth.npy")
    assert clash((File(str(tmp_path / "alias" / "frame_12_depth.npy")),), frames) is None
    views = frame_writes(tmp_path / "fr" / "v_%d.png", views=2, annotations="a.json")
    assert [getattr(e, "pattern", None) or e.path for e in views] == [
        str(tmp_path / "fr" / "view0" / "v_%d.png"), str(tmp_path / "fr" / "view1" / "v_%d.png"),
        "a.json"]
    assert clash(views, frames) is None
