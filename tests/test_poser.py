"""The Poser's joint positions, for one frame and for several."""

from __future__ import annotations

import numpy as np

from skinrender.loading import load_model
from skinrender.posing import Poser


def test_joint_positions_keep_the_frames_first_for_several_frames():
    model = load_model("fish")
    poser = Poser(model)
    rng = np.random.default_rng(3)
    world = np.tile(np.eye(4), (5, len(model.skeleton.names), 1, 1))
    world[..., :3, 3] = rng.normal(size=(5, len(model.skeleton.names), 3))
    several = poser.joint_positions(world)
    assert several.shape == (5, len(model.joints), 3)
    for f in range(5):
        np.testing.assert_array_equal(several[f], poser.joint_positions(world[f]))
        np.testing.assert_array_equal(several[f], world[f][model.joints, :3, 3])
