"""The same command gives the same bytes, every output kind, across processes (issue 16,
item 9): GIF, MP4, WebM, PNG frames, a dataset (PNG, depth .npy, masks, annotations
JSON, views), pose PNG and OBJ, export .glb and .gltf/.bin, the compare sheet; run twice
in fresh processes with different PYTHONHASHSEEDs (a str set's order) and, by address
space layout, different object ids (the order of pyrender's sets of lights); on OSMesa,
and on EGL where it is there.

pyrender keeps a scene's lights (and meshes) in sets and binds them to the shader's light
arrays in the sets' iteration order: summed in another order, a pixel came out one level
apart in some runs. skinrender's renderer gives the scene collections that keep the
order the nodes were added in.
"""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from skinrender.rendering.lights import Light, Lighting

from .conftest import ROOT

HELPER = os.path.join(os.path.dirname(__file__), "determinism_outputs.py")


def test_the_scene_binds_lights_and_meshes_in_the_order_they_were_added():
    """Many lights of each kind, so that a set's order (by the nodes' ids) would almost
    never be the order they were added in."""
    from skinrender.rendering import Renderer

    lights = tuple(Light(f"{kind}{i}", kind, 0.1, azimuth=7.0 * i, elevation=5.0)
                   for i in range(12) for kind in ("point", "directional"))
    renderer = Renderer([], (32, 24), "osmesa", lighting=Lighting("many", lights, 0.2))
    try:
        import pyrender

        scene = renderer.scene
        nodes = [node for _, node in renderer._lights]
        points = [n for n in nodes if isinstance(n.light, pyrender.PointLight)]
        directional = [n for n in nodes if isinstance(n.light, pyrender.DirectionalLight)]
        assert list(scene.point_light_nodes) == points
        assert list(scene.directional_light_nodes) == directional
        # What pyrender's renderer iterates to bind the lights and their shadow maps:
        assert list(scene.light_nodes) == points + directional
        meshes = [scene.add(pyrender.Mesh.from_points(((0, 0, 0),))) for _ in range(12)]
        assert list(scene.mesh_nodes) == meshes
        scene.remove_node(meshes[3])
        assert list(scene.mesh_nodes) == meshes[:3] + meshes[4:]
    finally:
        renderer.close()


def egl_works() -> bool:
    proc = subprocess.run([sys.executable, "-c", "from skinrender.rendering import "
                           "choose_backend; choose_backend('egl')"], cwd=ROOT,
                          capture_output=True, timeout=60)
    return proc.returncode == 0


def files(folder) -> dict[str, bytes]:
    found = {}
    for root, _, names in os.walk(folder):
        for name in names:
            path = os.path.join(root, name)
            with open(path, "rb") as f:
                found[os.path.relpath(path, folder)] = f.read()
    return found


@pytest.mark.slow        # two fresh processes, side by side, run every command (3.5 s)
@pytest.mark.parametrize("backend", ["osmesa", "egl"])
def test_every_output_kind_is_byte_identical_across_processes(tmp_path, backend):
    if backend == "egl" and not egl_works():
        pytest.skip("no EGL here")
    which = "all" if backend == "osmesa" else "renders"
    procs = []
    for run, seed in (("a", "1"), ("b", "2")):
        env = dict(os.environ, PYTHONHASHSEED=seed, PYOPENGL_PLATFORM=backend)
        procs.append(subprocess.Popen([sys.executable, HELPER, str(tmp_path / run), backend,
                                       which], cwd=ROOT, env=env, stderr=subprocess.PIPE,
                                      text=True))
    for proc in procs:
        _, stderr = proc.communicate(timeout=300)
        assert proc.returncode == 0, stderr
    first, second = files(tmp_path / "a"), files(tmp_path / "b")
    expected = {"walk.gif", "pose.png", "compare.png",
                "frames/frame_0001.png", "dataset/view1/frame_0001_depth.npy",
                "dataset/view0/frame_0000_mask.png", "dataset.json"}
    if which == "all":
        expected |= {"walk.mp4", "walk.webm", "pose.obj", "capsule.glb", "fish.gltf",
                     "fish.bin"}
    assert expected <= first.keys() and first.keys() == second.keys(), sorted(first)
    differ = sorted(name for name in first if first[name] != second[name])
    assert differ == [], f"{backend}: differ between the two runs: {differ}"
