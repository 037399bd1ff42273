"""One object computes a frame's ground truth from the renderer, each output what its own
function gives; the pose window poses each frame once."""

from __future__ import annotations

import numpy as np
import pytest

from skinrender.groundtruth.files import GroundTruth
from skinrender.groundtruth.flow import flow_image
from skinrender.groundtruth.normals import normals_image
from skinrender.groundtruth.parts import default_parts

from .groundtruth_tools import play_run


def test_a_frames_ground_truth_is_computed_from_the_renderer():
    run = play_run("fish", size=(64, 48), orbit=True)
    try:
        labels = default_parts(run.model)
        truth = GroundTruth(run.model, run.renderer, flow=True, normals=True, parts=labels)
        frame = run.frame(4)
        before, after = run.window.posed(3), run.window.posed(5)
        cam = run.cameras[0]
        run.renderer.set_camera(frame.camera)
        run.renderer.render(frame.posed)
        got = truth.compute(frame.posed, frame.camera, (before, run.window.camera(cam, 3)),
                            (after, run.window.camera(cam, 5)))
        with pytest.raises(ValueError):
            truth.compute(frame.posed, frame.camera)
        only = GroundTruth(run.model, run.renderer, normals=True).compute(frame.posed,
                                                                          frame.camera)
    finally:
        run.close()
    assert np.array_equal(got.flow_forward,
                          flow_image(frame.samples, after, run.window.camera(cam, 5)))
    assert np.array_equal(got.flow_backward,
                          flow_image(frame.samples, before, run.window.camera(cam, 3)))
    assert np.array_equal(got.normals, normals_image(frame.samples, run.table, frame.posed))
    assert np.array_equal(got.parts, labels.image(frame.samples))
    assert only.flow_forward is None and only.parts is None
    assert np.array_equal(only.normals, got.normals)



def test_the_pose_window_keeps_a_few_frames_only():
    run = play_run("fish", size=(32, 24))
    try:
        for k in range(-1, 30):
            run.window.posed(k)
            run.window.posed(k + 1)
        assert len(run.window._posed) <= run.window.keep
        assert run.window.posed(29) is run.window.posed(29)
    finally:
        run.close()
