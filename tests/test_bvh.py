"""BVH in: the reader's tolerance, the semantics (against a plain-loop reading), the clip,
and BVH out (the writer, and export's joints) read back."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from skinrender.formats.bvh_model import load_bvh, model_from_bvh
from skinrender.errors import FormatError
from skinrender.formats.bvh import parse_bvh, read_bvh
from skinrender.formats.bvh_write import format_bvh, preorder, write_bvh
from skinrender.quaternions import slerp

from .bvh_helpers import (SIMPLE, SIMPLE_ROWS, big_bvh, reference_positions, replace,
                          skinrender_positions)
from .conftest import CORPUS

BVH_CORPUS = CORPUS / "bvh"
CORPUS_FILES = sorted(BVH_CORPUS.glob("*.bvh")) if BVH_CORPUS.is_dir() else []


def parse(text: str | bytes, name: str = "take.bvh"):
    return parse_bvh(name, text.encode() if isinstance(text, str) else text)


def positions_agree(bvh, model=None) -> None:
    """skinrender's posed joints at every key equal the plain-loop reading's."""
    model = model or model_from_bvh(bvh, name="take")
    times = np.arange(bvh.frame_count) * bvh.frame_time
    ours = skinrender_positions(model, times)
    theirs = np.array([reference_positions(bvh, f) for f in range(bvh.frame_count)])
    size = max(float(np.ptp(theirs.reshape(-1, 3), axis=0).max()), 1e-300)
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-12 * size)


# --- reading what real files do ------------------------------------------------------------

def test_the_simple_file_reads_as_written():
    bvh = parse(SIMPLE)
    assert bvh.names == ("Hips", "Spine", "LeftLeg")
    assert bvh.parents.tolist() == [-1, 0, 0]
    np.testing.assert_array_equal(bvh.offsets, [[0, 0, 0], [0, 1, 0], [0.2, -1, 0]])
    assert bvh.channels[1] == ("Zrotation", "Xrotation", "Yrotation")
    assert [j for j, _ in bvh.end_sites] == [1, 2]
    assert bvh.frame_time == 0.5 and bvh.motion.shape == (SIMPLE_ROWS, 12)
    assert bvh.lines == (2, 6, 15) and not bvh.notices


@pytest.mark.parametrize("ending", ["\n", "\r\n", "\r"])
def test_line_endings_tabs_and_trailing_spaces(ending):
    text = SIMPLE.replace("  ", "\t").replace("\n", " \t" + ending)
    bvh = parse(text)
    np.testing.assert_array_equal(bvh.motion, parse(SIMPLE).motion)
    assert bvh.lines == (2, 6, 15)


def test_mixed_line_endings_keep_line_numbers():
    lines = SIMPLE.split("\n")
    text = "".join(line + ("\r\n", "\n", "\r")[i % 3] for i, line in enumerate(lines))
    assert parse(text).lines == (2, 6, 15)
    broken = text.replace("Xrotation Yrotation Zrotation", "Xrotation Yrotation Xscale")
    with pytest.raises(FormatError, match=r"^take.bvh:18: unknown channel 'Xscale'"):
        parse(broken)


def test_frame_time_without_a_leading_zero_names_with_punctuation_and_blank_rows():
    text = replace(26, "Frame Time:\t.0083333", replace(6, "  JOINT mixamorig:Spine-1 (upper) {",
                                                       replace(7, None)))
    text = text.replace("\n0.5 1 0", "\n\n   \n0.5 1 0") + "\n\n"
    bvh = parse(text)
    assert bvh.names[1] == "mixamorig:Spine-1 (upper)"
    assert bvh.frame_time == 0.0083333 and bvh.frame_count == SIMPLE_ROWS


def test_keywords_and_channels_in_any_case_and_a_name_after_end_site():
    text = SIMPLE.replace("CHANNELS 3 Zrotation", "channels 3 ZROTATION").replace(
        "End Site", "end site tip").replace("MOTION", "Motion")
    assert parse(text).channels[1] == ("Zrotation", "Xrotation", "Yrotation")


@pytest.mark.parametrize("declared", ["2", "5", "0", "999999999999999999999999999999"])
def test_a_frames_count_that_disagrees_uses_the_rows_with_a_notice(declared):
    bvh = parse(replace(26, f"Frames: {declared}"))
    assert bvh.frame_count == SIMPLE_ROWS
    assert bvh.notices == (f"the Frames line says {declared[:40]} but 3 rows follow; using the "
                           "3 rows",)


def test_no_rows_is_a_skeleton_without_a_clip():
    bvh = parse(SIMPLE.split("0 1 0 0")[0])
    assert bvh.frame_count == 0 and bvh.notices
    model = model_from_bvh(bvh)
    assert model.clips == () and len(model.parts[0].faces)


def test_several_roots_and_joints_without_channels_or_end_sites():
    text = replace(24, "}\nROOT Other\n{\n  OFFSET 5 0 0\n  CHANNELS 0\n  JOINT Leaf\n  {\n"
                   "    OFFSET 0 1 0\n    CHANNELS 1 Yposition\n  }\n}")
    text = text.replace("\n0 1 0 0 0 0 10 20 30 5 0 0", "\n0 1 0 0 0 0 10 20 30 5 0 0 2")
    text = text.replace("\n0.5 1 0 90 0 0 -10 40 0 0 45 0", "\n0.5 1 0 90 0 0 -10 40 0 0 45 0 3")
    text = text.replace("\n1 1.5 0 180 10 0 0 0 170 60 -30 10", "\n1 1.5 0 180 10 0 0 0 170 60 -30 10 4")
    bvh = parse(text)
    assert bvh.parents.tolist() == [-1, 0, 0, -1, 3]
    positions_agree(bvh)
    # Leaf's one position channel replaces its whole OFFSET: x and z are 0, as Blender has it.
    model = model_from_bvh(bvh)
    np.testing.assert_allclose(skinrender_positions(model, [0.5])[0, 4], [5, 3, 0])


ORDERS = ["".join(p) for p in itertools.permutations("XYZ")]


@pytest.mark.parametrize("order", ORDERS)
def test_every_rotation_order_applies_as_written(order):
    channels = " ".join(f"{axis}rotation" for axis in order)
    text = replace(9, f"CHANNELS 3 {channels}", replace(18, f"CHANNELS 4 Yposition {channels}"))
    bvh = parse(text.replace(" 5 0 0\n", " -1 5 0 0\n").replace(" 0 45 0\n", " -1.5 0 45 0\n")
                .replace(" 60 -30 10\n", " -0.5 60 -30 10\n"))
    assert bvh.channels[1] == tuple(f"{axis}rotation" for axis in order)
    positions_agree(bvh)


def test_six_channels_in_any_order_and_partial_rotations():
    text = SIMPLE.replace("CHANNELS 3 Zrotation Xrotation Yrotation",
                          "CHANNELS 6 Yrotation Zposition Xrotation Yposition Zrotation Xposition")
    text = text.replace("CHANNELS 3 Xrotation Yrotation Zrotation", "CHANNELS 1 Zrotation")
    rows = ["0 1 0 0 0 0 10 0.1 20 0.2 30 0.3 5", "0.5 1 0 90 0 0 -10 1 40 2 0 3 0",
            "1 1.5 0 180 10 0 0 0 0 0 170 0 60"]
    text = text.split("Frame Time: 0.5\n")[0] + "Frame Time: 0.5\n" + "\n".join(rows) + "\n"
    positions_agree(parse(text))


@pytest.mark.skipif(not CORPUS_FILES, reason="no shared corpus")
@pytest.mark.parametrize("path", CORPUS_FILES, ids=lambda p: p.stem)
def test_corpus_files_pose_as_the_plain_reading_says(path):
    bvh = read_bvh(path)
    rows = np.linspace(0, bvh.frame_count - 1, 6).astype(int)
    model = model_from_bvh(bvh)
    ours = skinrender_positions(model, rows * bvh.frame_time)
    theirs = np.array([reference_positions(bvh, f) for f in rows])
    size = float(np.ptp(theirs.reshape(-1, 3), axis=0).max())
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-9 * size)
    assert not bvh.notices


@pytest.mark.skipif(not CORPUS_FILES, reason="no shared corpus")
def test_bandai_position_channels_replace_the_offsets_not_add_to_them():
    bvh = read_bvh(BVH_CORPUS / "bandai1_run_normal_001.bvh")
    model = model_from_bvh(bvh)
    hips = skinrender_positions(model, [0.0])[0, bvh.names.index("Hips")]
    assert 80 < hips[1] < 100      # 94 from the OFFSET, not 188


# --- the clip --------------------------------------------------------------------------------

def test_the_clip_is_named_after_the_file_and_keyed_at_each_frame(tmp_path):
    path = tmp_path / "jump take.bvh"
    path.write_text(SIMPLE)
    model = load_bvh(path)
    clip = model.clips[0]
    assert model.kind == "bvh" and clip.name == "jump take" == model.name
    assert clip.duration == (SIMPLE_ROWS - 1) * 0.5
    for channel in clip.channels:
        np.testing.assert_array_equal(channel.times, [0.0, 0.5, 1.0])
        assert channel.interpolation == "LINEAR"
    assert {(c.node, c.path) for c in clip.channels} == {
        (0, "translation"), (0, "rotation"), (1, "rotation"), (2, "rotation")}


def test_between_frames_rotations_slerp_and_positions_interpolate():
    model = model_from_bvh(parse(SIMPLE))
    pose = model.clips[0].sample(model.skeleton, np.array([0.0, 0.5, 0.2]))
    u = 0.2 / 0.5
    np.testing.assert_allclose(pose.rotations[2], slerp(pose.rotations[0], pose.rotations[1], u),
                               atol=1e-12)
    np.testing.assert_allclose(pose.translations[2, 0],
                               (1 - u) * pose.translations[0, 0] + u * pose.translations[1, 0])


def test_quaternion_signs_are_continuous_from_frame_to_frame():
    rows = "\n".join(f"0 0 0 {angle} 0 0 0 0 0 0 0 0" for angle in range(0, 1440, 10))
    text = SIMPLE.split("Frames: 3")[0] + f"Frames: 144\nFrame Time: 0.1\n{rows}\n"
    clip = model_from_bvh(parse(text)).clips[0]
    q = next(c for c in clip.channels if c.node == 0 and c.path == "rotation").values
    assert (np.einsum("fi,fi->f", q[1:], q[:-1]) > 0).all()


# --- speed and size --------------------------------------------------------------------------

def test_a_larger_file_reads_whole():
    bvh = parse(big_bvh(200, 60))
    assert len(bvh.names) == 60 and bvh.motion.shape == (200, 6 + 3 * 59)
    assert len(bvh.end_sites) == 5
    positions_agree(bvh)


# --- writing -------------------------------------------------------------------------------

def test_format_then_parse_gives_the_same_file_content(tmp_path):
    bvh = parse(SIMPLE)
    path = tmp_path / "out.bvh"
    write_bvh(path, bvh)
    again = read_bvh(path)
    for field in ("names", "channels", "end_sites", "frame_time"):
        assert getattr(again, field) == getattr(bvh, field)
    np.testing.assert_array_equal(again.motion, bvh.motion)
    np.testing.assert_array_equal(again.offsets, bvh.offsets)
    assert path.read_bytes() == format_bvh(again)         # deterministic, a fixed point
    assert list(tmp_path.iterdir()) == [path]


def test_names_that_a_line_cannot_hold_are_made_writable():
    bvh = parse(SIMPLE)
    odd = type(bvh)(**{**bvh.__dict__, "names": ("my hips", "", "Left{Leg}")})
    assert parse(format_bvh(odd)).names == ("my_hips", "joint1", "Left_Leg_")


def test_preorder_lists_each_subtree_after_its_joint():
    assert preorder(np.array([-1, 0, 1, 0, -1, 4, 2])).tolist() == [0, 1, 2, 6, 3, 4, 5]
