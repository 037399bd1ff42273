"""The fifth pass over scene files (issue 23, item 4): what a scene file names that cannot
be had is one line at the JSON pointer of the entry at fault, exit 2, nothing written;
a scene of an absurd length is refused before it plans a frame."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

CASES = {
    "a clip the model lacks": ({"model": "fish", "clip": "nope"}, "/characters/0/clip",
                               "'nope' is not a clip of fish"),
    "a body for a model that is no person": ({"model": "ogre", "body": "random"},
                                             "/characters/0/body", "apply to the model"),
    "a file that is no model": ({"model": "scene.json"}, "/characters/0/model",
                                "not a model"),
    "a motion that cannot be retargeted": ({"model": "fish", "motion": "take.bvh"},
                                           "/characters/0/motion", "none of its joints matches"),
}


def scene(tmp_path, document, *args):
    (tmp_path / "scene.json").write_text(json.dumps(document))
    return subprocess.run([sys.executable, "-m", "skinrender", "scene", "scene.json",
                           "--size", "32x24", *args, "-q", "out.gif"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize("case", list(CASES))
def test_what_a_character_names_is_refused_at_its_entry(tmp_path, case):
    from .bvh_helpers import big_bvh

    (tmp_path / "take.bvh").write_text(big_bvh(3, 6))
    character, pointer, words = CASES[case]
    result = scene(tmp_path, {"characters": [character]}, "--frames", "2")
    assert result.returncode == 2, result.stderr
    line, = result.stderr.strip().splitlines()
    assert line.startswith(f"skinrender: error: scene.json: {pointer}: ") and words in line
    assert not (tmp_path / "out.gif").exists()


def test_an_infinite_number_is_named_as_one(tmp_path):
    (tmp_path / "scene.json").write_text('{"characters": [{"model": "ogre", '
                                         '"position": [1e309, 0]}]}')
    result = subprocess.run([sys.executable, "-m", "skinrender", "scene", "scene.json",
                             "out.gif"], cwd=tmp_path, capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 2
    assert "/characters/0/position/0: must be a finite number, not inf" in result.stderr


def test_a_scene_of_an_absurd_length_is_refused_before_it_plans(tmp_path):
    result = scene(tmp_path, {"characters": [{"model": "ogre"}], "duration": 1e12})
    assert result.returncode == 2, result.stderr
    assert "scene.json: /duration: the scene lasts 1e+12 s" in result.stderr
    assert "--frames N" in result.stderr and not (tmp_path / "out.gif").exists()
