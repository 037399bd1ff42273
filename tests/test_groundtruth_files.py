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


def truth_of(name, k=4, size=(96, 72)):
    """A frame's ground truth computed both ways (GPU, and the float64 CPU reference),
    with what the CPU functions give for it."""
    run = play_run(name, size=size, orbit=True)
    try:
        labels = default_parts(run.model)
        truth = GroundTruth(run.model, run.renderer, flow=True, normals=True, parts=labels)
        frame = run.frame(k)
        before, after = run.window.posed(k - 1), run.window.posed(k + 1)
        cam = run.cameras[0]
        run.renderer.set_camera(frame.camera)
        run.renderer.render(frame.posed)
        neighbours = ((before, run.window.camera(cam, k - 1)),
                      (after, run.window.camera(cam, k + 1)))
        gpu = truth.compute(frame.posed, frame.camera, *neighbours)
        cpu = truth.exact(frame.posed, frame.camera, *neighbours)
        with pytest.raises(ValueError):
            truth.compute(frame.posed, frame.camera)
        only = GroundTruth(run.model, run.renderer, normals=True).compute(frame.posed,
                                                                          frame.camera)
    finally:
        run.close()
    reference = dict(forward=flow_image(frame.samples, *neighbours[1]),
                     backward=flow_image(frame.samples, *neighbours[0]),
                     normals=normals_image(frame.samples, run.table, frame.posed),
                     parts=labels.image(frame.samples))
    return gpu, cpu, only, reference


def test_the_cpu_reference_is_the_ground_truth_functions():
    gpu, cpu, only, reference = truth_of("fish")
    assert np.array_equal(cpu.flow_forward, reference["forward"])
    assert np.array_equal(cpu.flow_backward, reference["backward"])
    assert np.array_equal(cpu.normals, reference["normals"])
    assert np.array_equal(cpu.parts, reference["parts"])
    assert only.flow_forward is None and only.parts is None
    assert np.array_equal(only.normals, gpu.normals)


@pytest.mark.parametrize("name", ["fish", "ogre", "Fox"])
def test_the_gpu_computes_what_the_float64_reference_does(name):
    """The GPU's flow, normals and parts (interpolated by the rasterizer, in float32)
    against the exact float64 reading of the same pixels: the same pixels covered, the
    same parts, flow within a thousandth of a pixel almost everywhere."""
    from .conftest import CORPUS

    if name == "Fox":
        name = CORPUS / "gltf" / "Fox.glb"
        if not name.exists():
            pytest.skip("the Fox is not in ../shared/corpus")
    gpu, cpu, _, _ = truth_of(str(name))
    covered = np.any(cpu.normals != 0, axis=2)
    assert covered.sum() > 300
    assert np.array_equal(np.any(gpu.normals != 0, axis=2), covered)
    assert np.array_equal(gpu.parts, cpu.parts)
    for what in ("flow_forward", "flow_backward"):
        error = np.abs(getattr(gpu, what) - getattr(cpu, what))[covered].max(axis=1)
        assert np.quantile(error, 0.999) < 1e-3 and error.max() < 0.1, (what, error.max())
        assert np.all(getattr(gpu, what)[~covered] == 0)
    error = np.linalg.norm(gpu.normals - cpu.normals, axis=2)[covered]
    assert np.quantile(error, 0.999) < 1e-4 and error.max() < 0.02, error.max()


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
