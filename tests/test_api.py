"""The Python API: the same pixels, depth and masks as the command line for the same
options, every option documented and checked by name, the renderer kept for an iterator's
life and released when it ends, and write() for renders, lists, single frames and posed
meshes."""

from __future__ import annotations

import inspect
import json
from dataclasses import fields
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

import skinrender
from skinrender.api.options import OptionError, RenderOptions
from skinrender.cli import main

SMALL = dict(size=(64, 48), backend="osmesa")


def cli(*args: str):
    result = CliRunner().invoke(main, list(args), prog_name="skinrender")
    assert result.exit_code == 0, result.output
    return result


def png(path) -> np.ndarray:
    return np.asarray(Image.open(path))


@pytest.fixture(scope="module")
def capsule():
    return skinrender.load("capsule")


@pytest.mark.parametrize("model, options, args", [
    ("capsule", dict(frames=3, views=2, view=(30, 10), depth=True, mask=True,
                     annotations=True),
     ["walk", "--frames", "3", "--views", "2", "--view", "30,10", "--depth", "--mask"]),
    ("fish", dict(clip="idle", frames=2, depth=True, mask=True, ssaa=2, floor=True),
     ["play", "--clip", "idle", "--frames", "2", "--depth", "--mask", "--ssaa", "2",
      "--floor"]),
], ids=["walk", "play"])
def test_the_api_gives_the_commands_pixels_depth_and_masks(tmp_path, model, options, args):
    out = tmp_path / "cli"
    annotations = ["--annotations", str(tmp_path / "cli.json")] \
        if options.get("annotations") else []
    cli(*args, *annotations, "--model", model, "--size", "64x48", "--backend", "osmesa",
        f"{out}/")
    frames = list(skinrender.render(model, **options, **SMALL))
    assert len(frames) == options["frames"] * options.get("views", 1)
    for frame in frames:
        folder = out / f"view{frame.view}" if "views" in options else out
        name = f"frame_{frame.index:04d}"
        assert np.array_equal(frame.image, png(folder / f"{name}.png"))
        assert np.array_equal(frame.depth, np.load(folder / f"{name}_depth.npy"))
        assert np.array_equal(frame.mask * np.uint8(255), png(folder / f"{name}_mask.png"))
        assert frame.mask.dtype == bool and np.array_equal(frame.mask, frame.depth > 0)
    if options.get("annotations"):
        records = json.loads((tmp_path / "cli.json").read_text())["frames"]
        for frame, record in zip(frames, records):
            assert (frame.index, frame.view) == (record["index"], record["view"])
            assert np.allclose(frame.joints_world, record["joints_world"], rtol=0, atol=0)
            assert frame.joints_visible.tolist() == record["joints_visible"]
            assert np.allclose(frame.camera.world_to_camera,
                               record["camera"]["world_to_camera"], rtol=0, atol=0)
            assert np.allclose(frame.joints_pixel, record["joints_pixel"], rtol=0, atol=1e-12)
            assert (frame.camera.fx, frame.camera.cx) == (record["camera"]["fx"],
                                                          record["camera"]["cx"])


def test_write_puts_the_same_files_as_the_command(tmp_path):
    cli("walk", "--model", "capsule", "--frames", "3", "--size", "64x48", "--backend",
        "osmesa", "--depth", "--annotations", str(tmp_path / "cli.json"), f"{tmp_path}/cli/")
    frames = skinrender.render("capsule", frames=3, depth=True, annotations=True, **SMALL)
    skinrender.write(frames, f"{tmp_path}/api/", annotations=tmp_path / "api.json")
    names = sorted(p.name for p in (tmp_path / "cli").iterdir())
    assert names == sorted(p.name for p in (tmp_path / "api").iterdir())
    for name in names:
        if name.endswith(".png"):
            assert np.array_equal(png(tmp_path / "cli" / name), png(tmp_path / "api" / name))
        else:
            assert (tmp_path / "cli" / name).read_bytes() == (tmp_path / "api" / name).read_bytes()
    assert json.loads((tmp_path / "cli.json").read_text()) == \
        json.loads((tmp_path / "api.json").read_text())


def test_a_gif_from_the_api_is_the_commands(tmp_path):
    cli("walk", "--model", "capsule", "--frames", "4", "--fps", "12.5", "--size", "64x48",
        "--backend", "osmesa", str(tmp_path / "cli.gif"))
    skinrender.write(skinrender.render("capsule", frames=4, fps=12.5, **SMALL),
                     tmp_path / "api.gif")
    assert (tmp_path / "cli.gif").read_bytes() == (tmp_path / "api.gif").read_bytes()


def test_every_option_is_a_documented_keyword():
    signature = inspect.signature(skinrender.render)
    doc = inspect.getdoc(skinrender.render)
    for option in fields(RenderOptions):
        parameter = signature.parameters[option.name]
        assert parameter.kind is inspect.Parameter.KEYWORD_ONLY
        assert parameter.annotation is not inspect.Parameter.empty, option.name
        assert f"- {option.name}:" in doc or f", {option.name}:" in doc \
            or f"``{option.name}``" in doc or f"{option.name}: " in doc, option.name
    defaults = RenderOptions()
    for option in fields(RenderOptions):
        default = signature.parameters[option.name].default
        assert RenderOptions.checked(**{option.name: default}) == defaults, option.name


def test_the_public_surface_is_documented():
    for name in skinrender.__all__:
        value = getattr(skinrender, name)
        if name == "__version__":
            continue
        assert inspect.getdoc(value), f"skinrender.{name} has no docstring"
        if inspect.isfunction(value):
            assert "Example:" in inspect.getdoc(value), f"skinrender.{name} has no example"


def test_importing_skinrender_loads_neither_numpy_nor_opengl():
    import subprocess
    import sys

    code = ("import sys, skinrender; assert callable(skinrender.render); "
            "print(sorted(m for m in sys.modules if m.split('.')[0] in "
            "('numpy', 'pyrender', 'OpenGL')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "[]"


@pytest.mark.parametrize("options, names, words", [
    (dict(size=(0, 10)), ("size",), "1 to 8192"),
    (dict(size="80x"), ("size",), "not a size"),
    (dict(fps=0), ("fps",), "0.01 to 240"),
    (dict(fps="30000/0"), ("fps",), "not a frame rate"),
    (dict(views=0), ("views",), "range"),
    (dict(view=(0, 90)), ("view",), "elevation"),
    (dict(method="dq"), ("method",), "'lbs', 'dqs'"),
    (dict(ssaa=4), ("ssaa",), "'1', '2', '3'"),
    (dict(size=(8000, 8000), ssaa=3), ("ssaa",), "at most 16384"),
    (dict(t=2), ("t",), "range"),
    (dict(pose=1, t=0.5), ("pose", "t"), "at most one"),
    (dict(at=1.0, pose=2), ("pose", "at"), "at most one"),
    (dict(motion_clip=1), ("motion_clip",), "needs motion"),
    (dict(motion="take.bvh", clip="Run"), ("clip", "motion"), "exclude each other"),
    (dict(motion="take.bvh", pose=2), ("pose", "motion"), "a still of the motion"),
    (dict(motion=3), ("motion",), "not a model or a path"),
    (dict(foot_lock=False), ("foot_lock",), "needs motion"),
    (dict(motion="take.bvh", foot_lock="no"), ("foot_lock",), "True or False"),
    (dict(pose=2, frames=3), ("frames",), "not to a still"),
    (dict(skeleton="yes"), ("skeleton",), "True or False"),
    (dict(cycles=float("nan")), ("cycles",), "finite"),
    (dict(colour="red"), ("colour",), "no such option"),
])
def test_a_bad_option_is_named(options, names, words):
    with pytest.raises(OptionError) as error:
        RenderOptions.checked(**options)
    assert error.value.names == names and words in error.value.problem


def test_what_the_model_must_have_is_checked_before_drawing(capsule):
    with pytest.raises(OptionError, match="not a clip of capsule; its clips are 0: walk"):
        skinrender.render(capsule, clip="run")
    with pytest.raises(OptionError, match="capsule has poses 1..4, not 7"):
        skinrender.render(capsule, pose=7)
    with pytest.raises(OptionError, match="not a joint of capsule"):
        skinrender.render(capsule, weights="knee")
    with pytest.raises(OptionError, match="cycles"):
        skinrender.render(capsule, clip="walk", cycles=2)


def test_the_walk_is_the_default_and_a_still_is_one_frame(capsule):
    walk = skinrender.render(capsule, **SMALL)
    assert (walk.frames, walk.views, len(walk), walk.fps) == (60, 1, 60, 30)
    walk.close()
    assert [f.index for f in skinrender.render(capsule, frames=3, **SMALL)] == [0, 1, 2]
    for still in (dict(pose=2), dict(t=-0.5), dict(clip="walk", at=0.5), dict(pose="rest")):
        frames = list(skinrender.render(capsule, **still, **SMALL))
        assert len(frames) == 1 and frames[0].image.shape == (48, 64, 3), still
    fish = skinrender.render("fish", **SMALL)      # no key poses: its first clip
    assert fish.frames == round(fish.model.clips[0].duration * 30)
    fish.close()


def test_the_renderer_lives_as_long_as_the_iterator(monkeypatch, capsule):
    from skinrender.rendering import contexts

    made, released = [], []
    real_offscreen, real_release = contexts.offscreen, contexts.release
    monkeypatch.setattr(contexts, "offscreen",
                        lambda *a: made.append(1) or real_offscreen(*a))
    monkeypatch.setattr(contexts, "release",
                        lambda r: released.append(1) or real_release(r))
    frames = skinrender.render(capsule, frames=4, **SMALL)
    assert (made, released) == ([], [])            # nothing drawn before the first frame
    first = next(frames)
    assert (len(made), released) == (1, [])
    assert next(frames).index == first.index + 1   # the same renderer goes on
    frames.close()
    assert (len(made), len(released)) == (1, 1)
    assert list(frames) == []
    assert len(list(skinrender.render(capsule, frames=3, **SMALL))) == 3
    assert (len(made), len(released)) == (2, 2)    # released when it ended
    with skinrender.render(capsule, frames=3, **SMALL) as frames:
        next(frames)
    assert (len(made), len(released)) == (3, 3)


def test_write_takes_lists_single_frames_and_images(tmp_path, capsule):
    frames = list(skinrender.render(capsule, frames=3, mask=True, **SMALL))
    skinrender.write(frames[1:], tmp_path / "two")
    assert sorted(p.name for p in (tmp_path / "two").iterdir()) == [
        "frame_0000.png", "frame_0000_mask.png", "frame_0001.png", "frame_0001_mask.png"]
    assert np.array_equal(png(tmp_path / "two" / "frame_0000.png"), frames[1].image)
    skinrender.write(frames[2], tmp_path / "one.png")
    assert np.array_equal(png(tmp_path / "one.png"), frames[2].image)
    skinrender.write([f.image for f in frames], tmp_path / "images.gif", fps=10)
    assert Image.open(tmp_path / "images.gif").n_frames == 3
    with pytest.raises(OptionError, match="PNG frames need a folder or a pattern"):
        skinrender.write(frames, tmp_path / "many.png")
    with pytest.raises(OptionError, match="too fast for a GIF"):
        skinrender.write(frames, tmp_path / "fast.gif", fps=60)
    assert not (tmp_path / "many.png").exists() and not (tmp_path / "fast.gif").exists()


def test_mesh_gives_the_obj_and_the_joints_of_the_pose_command(tmp_path, capsule):
    cli("pose", "--model", "capsule", "--pose", "2", str(tmp_path / "cli.obj"))
    cli("pose", "--model", "capsule", "--pose", "2", str(tmp_path / "cli.json"))
    posed = skinrender.mesh(capsule, pose=2)
    skinrender.write(posed, tmp_path / "api.obj")
    skinrender.write(posed, tmp_path / "api.json")
    assert (tmp_path / "cli.obj").read_bytes() == (tmp_path / "api.obj").read_bytes()
    data = json.loads((tmp_path / "cli.json").read_text())
    assert data == json.loads((tmp_path / "api.json").read_text())
    assert set(data) == {"joint_names", "joints_world", "joints_rotation", "time"}
    frame, = skinrender.render(capsule, pose=2, annotations=True, **SMALL)
    assert np.allclose(data["joints_world"], frame.joints_world, rtol=0, atol=1e-12)
    assert data["joint_names"] == list(capsule.joint_names)


def test_the_joints_rotations_turn_the_bones(capsule):
    """Each joint's world rotation carries its children's rest offsets to where they are."""
    from skinrender.quaternions import quaternion_to_matrix

    posed = skinrender.mesh(capsule, pose=4)
    rotations = quaternion_to_matrix(np.array(posed.joints_rotation))
    assert np.allclose(np.linalg.norm(posed.joints_rotation, axis=1), 1.0)
    parents = capsule.joint_parents
    offsets = capsule.skeleton.translations
    for child in np.flatnonzero(parents >= 0):
        parent = parents[child]
        expected = posed.joints_world[parent] + rotations[parent] @ offsets[child]
        assert np.allclose(posed.joints_world[child], expected, atol=1e-9)


def test_export_checks_its_output_first(tmp_path, capsule):
    with pytest.raises(OptionError, match="unknown output type"):
        skinrender.export(capsule, tmp_path / "capsule.fbx")
    with pytest.raises(OptionError, match="range"):
        skinrender.export(capsule, tmp_path / "capsule.glb", frames=0)
    written = skinrender.export(capsule, tmp_path / "capsule.gltf", frames=4)
    assert [p.name for p in written] == ["capsule.bin", "capsule.gltf"]
    assert [c.name for c in skinrender.load(tmp_path / "capsule.gltf").clips][:2] == \
        ["walk", "pose1"]


def test_the_pytorch_dataset_of_the_docs_runs():
    """docs/python.md's IterableDataset, run with a stand-in for torch (not a dependency):
    it yields one (image, mask) pair per frame, as tensors from numpy."""
    import sys
    import types

    text = (Path(__file__).resolve().parent.parent / "docs" / "python.md").read_text()
    code = text.split("```python\n# dataset.py\n", 1)[1].split("```", 1)[0]
    assert len(code.strip().splitlines()) <= 20
    torch = types.ModuleType("torch")
    torch.utils = types.ModuleType("torch.utils")
    torch.utils.data = types.ModuleType("torch.utils.data")
    torch.utils.data.IterableDataset = type("IterableDataset", (), {})
    torch.utils.data.get_worker_info = lambda: None
    torch.from_numpy = lambda array: ("tensor", array)
    saved = {name: sys.modules.get(name) for name in ("torch", "torch.utils",
                                                      "torch.utils.data")}
    sys.modules.update({"torch": torch, "torch.utils": torch.utils,
                        "torch.utils.data": torch.utils.data})
    try:
        namespace = {}
        exec(compile(code, "docs/python.md", "exec"), namespace)
        dataset = namespace["Frames"]("capsule", frames=3, size=(64, 48), backend="osmesa")
        items = list(dataset)
    finally:
        for name, module in saved.items():
            if module is None:
                sys.modules.pop(name, None)
            else:
                sys.modules[name] = module
    assert len(items) == 3
    for image, mask in items:
        assert image[0] == "tensor" and image[1].shape == (3, 48, 64)
        assert mask[1].shape == (48, 64) and mask[1].any()


def test_up_z_turns_the_world_upright():
    """--up z: +z becomes up and -y the front, for skinned and rigid parts and joints."""
    from skinrender.posing import UP_AXES

    turn = UP_AXES["z"][:3, :3]
    assert np.allclose(turn @ [0, 0, 1], [0, 1, 0]) and np.allclose(turn @ [0, -1, 0], [0, 0, 1])
    for name in ("capsule", "fish"):
        plain, upright = (skinrender.mesh(name, up=up) for up in ("y", "z"))
        assert np.allclose(upright.vertices, plain.vertices @ turn.T, atol=1e-12)
        assert np.allclose(upright.joints_world, plain.joints_world @ turn.T, atol=1e-12)
        assert np.array_equal(upright.faces, plain.faces)
    frame, = skinrender.render("capsule", pose=2, up="z", mask=True, **SMALL)
    plain, = skinrender.render("capsule", pose=2, mask=True, **SMALL)
    assert frame.mask.any() and not np.array_equal(frame.mask, plain.mask)
