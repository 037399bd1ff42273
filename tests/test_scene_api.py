"""``skinrender.Scene`` and ``skinrender.render(scene, ...)``; a batch line naming a scene;
and the scene cameras and crowds rendered: a follow camera keeps its hips in the middle
third, a path camera's frames pass through its keys, a crowd of 15 never overlaps."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import skinrender
from skinrender.cli import main

SIZE = (64, 48)
CORPUS = Path(__file__).resolve().parents[1].parent / "shared" / "corpus"


def test_render_takes_a_scene_and_gives_every_character(tmp_path):
    ogre = skinrender.load("ogre")
    scene = skinrender.Scene([{"model": ogre}, {"model": "ogre", "position": [-0.3, -1.5],
                                                "heading": 40}])
    with skinrender.render(scene, size=SIZE, frames=2, annotations=True, instances=True,
                           backend="osmesa") as frames:
        got = list(frames)
    assert len(got) == 2
    for frame in got:
        assert [c.index for c in frame.characters] == [0, 1]
        assert set(np.unique(frame.instances)) == {0, 1, 2}
        assert frame.joints_world is None           # per character, in a scene of two
    assert got[0].info.characters[1]["position"] == [-0.3, -1.5]
    path = skinrender.write(skinrender.render(scene, size=SIZE, frames=2, instances=True,
                                              backend="osmesa"), tmp_path / "out")
    assert (path / "frame_0001_instances.png").is_file()


def test_a_scene_built_in_code_names_its_bad_field():
    with pytest.raises(skinrender.OptionError, match=r"/characters/0/heading"):
        skinrender.Scene([{"model": "ogre", "heading": "north"}])


def test_a_scene_refuses_the_options_of_one_model():
    scene = skinrender.Scene([{"model": "ogre"}])
    with pytest.raises(skinrender.OptionError, match="clip"):
        skinrender.render(scene, clip=0, size=SIZE)


def test_a_scene_file_read_and_rendered(tmp_path):
    (tmp_path / "s.json").write_text(json.dumps({"characters": [{"model": "capsule"}],
                                                 "fps": 10, "duration": 0.5}))
    scene = skinrender.Scene.read(tmp_path / "s.json")
    frames = skinrender.render(scene, size=SIZE, backend="osmesa")
    assert frames.frames == 5 and float(frames.fps) == 10.0


def test_a_batch_line_names_a_scene(tmp_path):
    (tmp_path / "two.json").write_text(json.dumps(
        {"characters": [{"model": "ogre"}, {"model": "capsule", "position": [1.5, 0]}]}))
    (tmp_path / "out").mkdir()
    (tmp_path / "jobs.jsonl").write_text(json.dumps(
        {"command": "scene", "scene": "two.json", "out": "out/", "size": "64x48",
         "frames": 2, "instances": True, "backend": "osmesa"}) + "\n")
    result = CliRunner().invoke(main, ["batch", str(tmp_path / "jobs.jsonl"), "--workers",
                                       "1"])
    assert result.exit_code == 0, result.output
    assert (tmp_path / "out" / "frame_0001_instances.png").is_file()


@pytest.mark.slow
@pytest.mark.skipif(not (CORPUS / "bvh").is_dir(), reason="no corpus")
def test_a_follow_camera_keeps_the_hips_in_the_middle_third(tmp_path):
    manny = str(CORPUS / "gltf-motion" / "manny_med_mod.gltf")
    scene = skinrender.Scene(
        [{"model": manny, "motion": str(CORPUS / "bvh" / "cmu_05_20_daz.bvh")}],
        camera={"type": "follow", "character": 0, "offset": [0, 1.5, 4], "smoothing": 0.3,
                "fov": 50}, fps=5)
    frames = list(skinrender.render(scene, size=SIZE, annotations=True, backend="osmesa"))
    from skinrender.scene.build import hips_joint

    hips = hips_joint(skinrender.load(manny))
    travelled = np.ptp([f.characters[0].joints_world[hips] for f in frames], axis=0)
    assert np.hypot(travelled[0], travelled[2]) > 1.0            # the take travels
    for frame in frames:
        u, v = frame.camera.project(frame.characters[0].joints_world[hips:hips + 1])[0]
        assert SIZE[0] / 3 <= u <= 2 * SIZE[0] / 3 and SIZE[1] / 3 <= v <= 2 * SIZE[1] / 3


def test_a_path_cameras_frames_pass_through_its_keys():
    from skinrender.rendering.camera import look_at

    keys = [{"time": 0.0, "eye": [0, 1, 5], "target": [0, 1, 0], "fov": 40},
            {"time": 0.5, "eye": [3, 2, 4], "target": [0, 0.8, 0], "fov": 55},
            {"time": 1.0, "eye": [5, 1, 0], "target": [0, 1, 0], "fov": 40}]
    scene = skinrender.Scene([{"model": "ogre"}], camera={"type": "path", "keys": keys},
                             duration=1.0, fps=10)
    frames = list(skinrender.render(scene, size=SIZE, backend="osmesa"))
    for key in keys[:2]:                                 # frames 0 and 5 (1.0 is the end)
        frame = frames[round(key["time"] * 10)]
        assert np.allclose(frame.camera.pose, look_at(key["eye"], key["target"]), atol=1e-9)
        assert frame.camera.yfov == pytest.approx(np.radians(key["fov"]))


@pytest.mark.slow
@pytest.mark.skipif(not (CORPUS / "bvh").is_dir(), reason="no corpus")
def test_a_crowd_of_fifteen_never_overlaps_its_footprints():
    from skinrender.api.scene import scene_loader
    from skinrender.scene.build import scene_timeline
    from skinrender.scene.crowds import resolve
    from skinrender.scene.cast import Cast
    from skinrender.scene.crowds import FOOTPRINT_SHARE, standing_height
    from skinrender.scene.spec import CrowdSpec, SceneSpec

    manny = str(CORPUS / "gltf-motion" / "manny_med_mod.gltf")
    spec = SceneSpec(crowd=CrowdSpec(15, (manny,), str(CORPUS / "bvh"), 4))
    scene = resolve(spec, scene_loader())
    timeline = scene_timeline(scene)
    cast = Cast(scene.characters)
    from skinrender.scene.build import cast_joints, hips_joint

    roots = np.stack([[joints[k][hips_joint(c.model)][[0, 2]]
                       for k, c in enumerate(scene.characters)]
                      for joints in cast_joints(cast, timeline.times())])      # (F, N, 2)
    radii = np.array([FOOTPRINT_SHARE * standing_height(c.model) for c in scene.characters])
    gaps = np.linalg.norm(roots[:, :, None] - roots[:, None, :], axis=-1)
    needed = radii[:, None] + radii[None, :]
    apart = ~np.eye(15, dtype=bool)
    assert (gaps[:, apart] >= needed[apart] - 1e-6).all()
