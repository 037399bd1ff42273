"""A batch worker's kept OpenGL context (skinrender/rendering/contexts.py): the same
images as fresh contexts at any size, each job's GPU objects freed, memory flat."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from skinrender.looks import View, draw_parts
from skinrender.loading import load_model
from skinrender.scene.single import bind_pose_shot, render_frames
from skinrender.posing import Poser
from skinrender.rendering import Renderer, contexts, egl_available, osmesa_available

from .conftest import ROOT

JOBS = 60
SLACK_MB = 8.0    # without the program cache on a kept context OSMesa grew 175 MB here


@pytest.fixture
def kept():
    contexts.keep()
    yield
    contexts.keep(False)


def test_a_kept_context_is_handed_on_and_a_closed_renderers_objects_are_freed(kept):
    from OpenGL import GL

    model = load_model("fish")                       # textured: a texture to free too
    shot = bind_pose_shot(model, View(size=(64, 48), backend="osmesa"))
    poser = Poser(model)
    pose = shot.clip.sample(model.skeleton, shot.timeline.times([0]))
    posed = poser.pose_frame(poser.world(pose), pose, 0)
    renderer = Renderer(draw_parts(model, shot.view), (64, 48), "osmesa")
    renderer.render(posed)
    context = renderer._renderer
    buffers = [b for part in renderer._buffers for b in part.primitive._buffers]
    textures = [t._texid for mesh in context._renderer._meshes for p in mesh.primitives
                for t in p.material.textures]
    assert buffers and textures
    GL_TRUE = 1
    assert all(GL.glIsBuffer(b) == GL_TRUE for b in buffers)
    renderer.close()
    second = Renderer(draw_parts(model, shot.view), (80, 60), "osmesa")
    try:
        assert second._renderer is context              # the same context, lent again
        context._platform.make_current()
        assert not any(GL.glIsBuffer(b) for b in buffers)
        assert not any(GL.glIsTexture(t) for t in textures)
        assert second.render(posed).shape == (60, 80, 3)
    finally:
        second.close()


def test_without_keeping_every_renderer_has_its_own_context():
    model = load_model("capsule")
    view = View(size=(32, 24), backend="osmesa")
    first = Renderer(draw_parts(model, view), view.size, "osmesa")
    second = Renderer(draw_parts(model, view), view.size, "osmesa")
    try:
        assert first._renderer is not second._renderer
    finally:
        first.close()
        second.close()
    assert next(render_frames(bind_pose_shot(model, view))).image.shape == (24, 32, 3)


@pytest.mark.slow
@pytest.mark.parametrize("backend", ["osmesa", "egl"])
def test_a_kept_context_renders_like_fresh_ones_job_after_job_with_flat_memory(backend):
    if not (osmesa_available() if backend == "osmesa" else egl_available()):
        pytest.skip(f"no {backend} here")
    proc = subprocess.run([sys.executable, str(ROOT / "tests" / "batch_contexts_check.py"),
                           backend, str(JOBS)], cwd=ROOT, capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
    found = json.loads(proc.stdout)
    assert found["differing"] == [], f"jobs rendered unlike a fresh context: {found}"
    rss = found["rss_mb"]
    assert rss[str(JOBS)] - rss["10"] < SLACK_MB, f"{backend}: RSS {rss}"
