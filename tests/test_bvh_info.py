"""``skinrender info`` for a BVH file: its joints with their channels, frames, frame time,
duration and the extent of the joints over the motion."""

from __future__ import annotations

import re

import numpy as np
import pytest
from click.testing import CliRunner

from skinrender.cli import main
from skinrender.formats.bvh import parse_bvh

from .bvh_helpers import SIMPLE, reference_positions, replace
from .conftest import CORPUS

BANDAI = CORPUS / "bvh" / "bandai1_run_normal_001.bvh"


def info(path) -> tuple[list[str], str]:
    result = CliRunner().invoke(main, ["info", "--model", str(path)], prog_name="skinrender")
    assert result.exit_code == 0, result.output
    return result.stdout.splitlines(), result.stderr


def test_info_lists_joints_channels_frames_and_the_extent(tmp_path):
    path = tmp_path / "take.bvh"
    path.write_text(SIMPLE)
    lines, _ = info(path)
    assert lines[0].startswith("model     take (") and "BVH motion capture" in lines[0]
    assert lines[1] == "joints    3 (1 root), 2 End Sites"
    assert re.fullmatch(r"\s+0 Hips\s+parent -\s+Xposition Yposition Zposition Zrotation "
                        r"Yrotation Xrotation", lines[2])
    assert re.fullmatch(r"\s+1 Spine\s+parent Hips\s+Zrotation Xrotation Yrotation", lines[3])
    assert "channels  12 a frame" in lines
    assert "frames    3 rows" in lines
    assert "frame time 0.5 s (2 frames per second)" in lines
    assert "duration  1 s ((frames - 1) x frame time)" in lines
    extent = next(line for line in lines if line.startswith("extent"))
    numbers = [float(x) for x in re.findall(r"-?\d+(?:\.\d+)?(?:e-?\d+)?", extent.split("(every")[0])]
    bvh = parse_bvh("take.bvh", SIMPLE.encode())
    joints = np.concatenate([reference_positions(bvh, f) for f in range(3)])
    np.testing.assert_allclose(numbers, np.concatenate([joints.min(axis=0), joints.max(axis=0)]),
                               rtol=1e-5, atol=1e-9)
    assert extent.endswith("(every joint over 3 frames)")


def test_info_tells_when_the_frames_line_disagrees(tmp_path):
    path = tmp_path / "take.bvh"
    path.write_text(replace(26, "Frames: 5"))
    lines, errors = info(path)
    assert "frames    3 rows (the Frames line says 5)" in lines
    assert "the Frames line says 5 but 3 rows follow; using the 3 rows" in errors


@pytest.mark.skipif(not BANDAI.exists(), reason="no shared corpus")
def test_info_describes_the_bandai_run():
    lines, _ = info(BANDAI)
    assert lines[1] == "joints    22 (1 root), 5 End Sites"
    assert sum("Xposition Yposition Zposition Zrotation Xrotation Yrotation" in x
               for x in lines) == 22
    assert "frames    24 rows" in lines and "channels  132 a frame" in lines
    assert any(x.startswith("extent    min (") for x in lines)
