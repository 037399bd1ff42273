"""Mocap on people without sliding feet (issue 24, items 1 and 4 together): real takes of
../shared/corpus retargeted onto a short and a tall person built by ``--model human``
skate far less with foot locking (on by default) than without (tests/retarget_measures.py
measures the skating from world positions alone)."""

from __future__ import annotations

import pytest

import skinrender
from skinrender.retarget import RetargetClip, motion_clip

from .conftest import CORPUS
from .retarget_measures import skating

PEOPLE = {"short": "height=0.0,age=0.45,proportions=0.3",
          "tall": "height=1.0,age=0.6,proportions=0.7"}
TAKES = ("cmu_131_01_max", "bandai1_run_normal_001")


@pytest.fixture(scope="module")
def people():
    return {name: skinrender.load("human", body=body) for name, body in PEOPLE.items()}


def test_the_short_person_is_shorter(people):
    short, tall = (people[n].annotations["body"]["stature"] for n in ("short", "tall"))
    assert short < 0.85 * tall


@pytest.mark.slow
@pytest.mark.parametrize("take", TAKES)
@pytest.mark.parametrize("person", list(PEOPLE))
def test_skating_falls_on_a_short_and_a_tall_person(people, person, take):
    path = CORPUS / "bvh" / f"{take}.bvh"
    if not path.exists():
        pytest.skip(f"{path} is not here")
    model, source = people[person], skinrender.load(path)
    unlocked, match = motion_clip(model, source, foot_lock=False)
    locked, _ = motion_clip(model, source)
    assert isinstance(locked, RetargetClip) and not match.exact
    before = skating(model, source, unlocked, source.clips[0], match)
    after = skating(model, source, locked, source.clips[0], match)
    assert before["planted"] > 0.05
    for side in ("left", "right"):
        assert before[side] > 0.05, before          # legs a second: the feet skate
        assert after[side] < before[side] / 5, (side, before, after)
