"""Golden images of the bundled capsule, rendered with OSMesa at GOLDEN_SIZE."""

from __future__ import annotations

import pytest

from skinrender.animation import blend_pose, pose_rotations
from skinrender.loading import load_model
from .helpers import still

from .conftest import GOLDEN_SIZE


@pytest.fixture(scope="module")
def capsule():
    return load_model("capsule")


@pytest.mark.parametrize("pose", [1, 2, 3])
def test_capsule_pose(golden, capsule, pose):
    golden(f"capsule_pose{pose}", still(capsule, pose_rotations(capsule.key_poses, pose),
                                               GOLDEN_SIZE, "osmesa"))


def test_capsule_half_step(golden, capsule):
    golden("capsule_t+0.5", still(capsule, blend_pose(capsule.key_poses, 0.5),
                                         GOLDEN_SIZE, "osmesa"))


def test_golden_check_catches_a_changed_picture(golden, capsule, request):
    """The comparison must fail for the wrong pose, else the goldens prove nothing."""
    if request.config.getoption("--update-golden"):
        pytest.skip("updating")
    wrong = still(capsule, pose_rotations(capsule.key_poses, 3), GOLDEN_SIZE, "osmesa")
    with pytest.raises(pytest.fail.Exception, match="differs from"):
        golden("capsule_pose2", wrong)
