"""Broken BVH files, each built from the simple take by one change: every command that
takes a model reports one line naming the file and (where there is one) the line, exits
1, and writes nothing (an existing output stays as it was)."""

from __future__ import annotations

import os

import pytest
from click.testing import CliRunner

from skinrender.cli import main

from .bvh_helpers import SIMPLE, replace

ROWS = SIMPLE.split("Frame Time: 0.5\n")[1]
HEAD = SIMPLE.split("MOTION\n")[0]


def rows(text: str) -> str:
    return SIMPLE.split("Frame Time: 0.5\n")[0] + "Frame Time: 0.5\n" + text


# (case, file content, the location the message starts with, words it holds)
BROKEN = [
    ("no-motion", HEAD, "take.bvh: ", "no MOTION section"),
    ("not-hierarchy", "HIERARCHYY\n" + SIMPLE.split("\n", 1)[1], "take.bvh:1:", "not HIERARCHY"),
    ("empty", "", "take.bvh: ", "no MOTION section"),
    ("short-row", rows(ROWS.replace("10 20 30 5 0 0", "10 20 30 5 0")), "take.bvh:28:",
     "row 1 of MOTION has 11 values; the HIERARCHY's channels need 12"),
    ("long-row", rows(ROWS.replace("-30 10", "-30 10 7")), "take.bvh:30:", "row 3 of MOTION has 13"),
    ("word", rows(ROWS.replace("-10 40", "-10 abc")), "take.bvh:29:", "'abc' is not a number"),
    ("underscore", rows(ROWS.replace("-10 40", "-10 4_0")), "take.bvh:29:", "'4_0' is not a number"),
    ("glued-numbers", rows(ROWS.replace("-10 40", "-10-40 7")), "take.bvh:29:",
     "'-10-40' is not a number"),
    ("unicode-digit", rows(ROWS.replace("-10 40", "-10 \u0664")), "take.bvh:29:", "is not a number"),
    ("nan", rows(ROWS.replace("-10 40", "-10 nan")), "take.bvh:29:", "'nan' is not a finite number"),
    ("overflow", rows(ROWS.replace("-10 40", "-10 1e999")), "take.bvh:29:", "not a finite number"),
    ("huge", rows(ROWS.replace("-10 40", "-10 1e300")), "take.bvh:29:", "beyond the limit of 1e+12"),
    ("unknown-channel", replace(9, "CHANNELS 3 Zrotation Xrotation Xscale"), "take.bvh:9:",
     "unknown channel 'Xscale' (BVH channels are Xposition"),
    ("channel-twice", replace(9, "CHANNELS 3 Zrotation Xrotation Zrotation"), "take.bvh:9:",
     "channel Zrotation twice in 'Spine'"),
    ("channel-count", replace(9, "CHANNELS 4 Zrotation Xrotation Yrotation"), "take.bvh:9:",
     "CHANNELS 4 lists 3 channels"),
    ("seven-channels", replace(9, "CHANNELS 7 Zrotation"), "take.bvh:9:", "0 to 6"),
    ("close-without-open", replace(24, "}\n}"), "take.bvh:25:", "'}' without an open joint"),
    ("unclosed", replace(24, None), "take.bvh:24:", "'Hips' (line 2) is not closed: 1 '}' missing"),
    ("open-without-joint", replace(3, "{\n{"), "take.bvh:4:", "'{' without a ROOT"),
    ("joint-outside-root", "HIERARCHY\nJOINT Spine\n{\nOFFSET 0 1 0\nCHANNELS 0\n}\nMOTION\n"
     "Frames: 0\nFrame Time: 1\n", "take.bvh:2:", "JOINT outside any ROOT"),
    ("root-inside", replace(6, "  ROOT Spine"), "take.bvh:6:", "ROOT inside another joint"),
    ("offset-short", replace(8, "OFFSET 0 1"), "take.bvh:8:", "OFFSET needs 3 numbers"),
    ("offset-word", replace(8, "OFFSET 0 one 0"), "take.bvh:8:", "'one' is not a number"),
    ("offset-missing", replace(8, None), "take.bvh:8:", "the CHANNELS of 'Spine' before its OFFSET"),
    ("channels-in-end-site", replace(12, "OFFSET 0 0.5 0\nCHANNELS 0"), "take.bvh:13:",
     "CHANNELS in an End Site"),
    ("joint-in-end-site", replace(12, "OFFSET 0 0.5 0\nJOINT Tip"), "take.bvh:13:",
     "JOINT inside an End Site"),
    ("end-without-site", replace(10, "    End"), "take.bvh:10:", "'End' without 'Site'"),
    ("no-root", "HIERARCHY\nMOTION\nFrames: 0\nFrame Time: 1\n", "take.bvh:2:", "no ROOT"),
    ("frames-word", replace(26, "Frames: many"), "take.bvh:26:", "'many' is not a whole number"),
    ("frames-missing", replace(26, None), "take.bvh:26:", "expected 'Frames: N' after MOTION"),
    ("frame-time-zero", replace(27, "Frame Time: 0"), "take.bvh:27:", "must be above 0"),
    ("frame-time-word", replace(27, "Frame Time: fast"), "take.bvh:27:", "'fast' is not a number"),
    ("not-utf8", replace(6, "  JOINT Sp\udcffine").encode("utf-8", "surrogateescape"),
     "take.bvh:6:", "UTF-8"),
    ("reach", replace(8, "OFFSET 0 9e11 0", replace(17, "OFFSET 0 9e11 0",
                                                    rows(ROWS.replace("0 1 0 0 0 0", "0 9e11 0 0 0 0")))),
     "take.bvh:6:", "joint 'Spine' can stand 1.8e+12"),
]


def run(*args):
    return CliRunner().invoke(main, list(args), prog_name="skinrender")


@pytest.fixture
def broken(tmp_path, request):
    case, content, where, words = request.param
    path = tmp_path / "take.bvh"
    path.write_bytes(content if isinstance(content, bytes) else content.encode())
    return tmp_path, where, words


def one_line(result, where: str, words: str) -> None:
    assert result.exit_code == 1, result.output
    lines = result.output.strip().splitlines()
    errors = [line for line in lines if not line.startswith("skinrender: note:")]
    assert len(errors) == 1, result.output
    assert errors[0].startswith(f"skinrender: error: {where}"), errors[0]
    assert words in errors[0], errors[0]
    assert "Traceback" not in result.output


def test_the_corpus_of_broken_files_has_many_kinds():
    assert len({case for case, *_ in BROKEN}) >= 15


@pytest.mark.parametrize("broken", BROKEN, ids=[c[0] for c in BROKEN], indirect=True)
def test_export_of_a_broken_file_is_one_line_and_writes_nothing(broken, monkeypatch):
    folder, where, words = broken
    monkeypatch.chdir(folder)
    result = run("export", "--model", "take.bvh", "out.bvh")
    one_line(result, where, words)
    assert sorted(os.listdir(folder)) == ["take.bvh"]


@pytest.mark.parametrize("broken", BROKEN[::4], ids=[c[0] for c in BROKEN[::4]], indirect=True)
@pytest.mark.parametrize("command", [["play"], ["pose"], ["info"], ["export"]])
def test_every_command_reports_it_and_keeps_an_existing_output(broken, monkeypatch, command):
    folder, where, words = broken
    monkeypatch.chdir(folder)
    out = {"play": "out.gif", "pose": "out.png", "export": "out.glb"}.get(command[0])
    if out:
        (folder / out).write_bytes(b"an earlier output")
    result = run(*command, "--model", "take.bvh", *([out] if out else []), "--size", "64x48") \
        if command[0] in ("play", "pose") else run(*command, "--model", "take.bvh",
                                                    *([out] if out else []))
    one_line(result, where, words)
    if out:
        assert (folder / out).read_bytes() == b"an earlier output"
    assert len(os.listdir(folder)) == 1 + bool(out)


def test_a_fifo_is_refused_without_waiting(tmp_path, monkeypatch):
    os.mkfifo(tmp_path / "take.bvh")
    monkeypatch.chdir(tmp_path)
    one_line(run("info", "--model", "take.bvh"), "take.bvh: ", "not a regular file")


def test_a_huge_frames_count_allocates_nothing():
    import resource

    from skinrender.formats.bvh import parse_bvh

    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    bvh = parse_bvh("take.bvh", replace(26, "Frames: 4000000000000").encode())
    assert bvh.frame_count == 3 and "4000000000000" in bvh.notices[0]
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before < 50_000   # kB
