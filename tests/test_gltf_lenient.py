"""glTF files that break rules the engines do not need play with a notice (a skin's
skeleton that is no common root, keys out of order); files with nothing to draw are one
line for info, pose and play; numbers beyond 1e12 are refused when read, at their JSON
pointer; a .gltf with much white space before its JSON loads."""

from __future__ import annotations

import numpy as np
import pytest

from skinrender.errors import FormatError
from skinrender.gltf import GltfBuilder
from skinrender.loading import load_model

from .conftest import CORPUS
from .gltf_scenes import add_channel, add_mesh, quat_xyzw, write
from .gltf_tools import skinned_builder
from .test_bad_input import invoke
from .test_gltf_features import QUAD, QUAD_FACES


def one_line_failure(result, *expected: str) -> str:
    """Exit 1, no traceback, the last stderr line the error (notes may come before it)."""
    assert result.exit_code == 1, result.output
    assert result.exception is None or isinstance(result.exception, SystemExit), \
        repr(result.exception)
    lines = result.stderr.strip().splitlines()
    assert all(line.startswith("skinrender: note: ") for line in lines[:-1]), lines
    assert lines[-1].startswith("skinrender: error: "), lines
    for text in expected:
        assert text in lines[-1], (text, lines[-1])
    return lines[-1]


COMMANDS = {"info": lambda path, out: ["info", "--model", str(path)],
            "pose": lambda path, out: ["pose", "--model", str(path), str(out / "p.png")],
            "play": lambda path, out: ["play", "--model", str(path), "--frames", "2", "--size",
                                       "64x48", "-q", str(out / "p.gif")]}


# --- white space before the JSON ------------------------------------------------------------

def test_a_gltf_with_white_space_before_its_json_loads(tmp_path):
    """JSON allows any white space before the object; the container looked at 64 bytes."""
    path = tmp_path / "spaced.gltf"
    path.write_text(" \t\r\n" * 40 + skinned_builder().to_gltf_embedded())
    assert len(load_model(path).parts) == 1
    path.write_text(" " * 100 + "[1]")
    with pytest.raises(FormatError, match="starts with neither the GLB magic"):
        load_model(path)


# --- a skin's skeleton ----------------------------------------------------------------------

def test_a_skeleton_that_is_no_common_root_is_a_notice(tmp_path):
    """The skeleton is a hint; three.js and Blender ignore it, and so the pose is the
    same as without it."""
    b = skinned_builder()
    reference = load_model(write(b, tmp_path, "plain"))
    b.json["skins"][0]["skeleton"] = 2          # knee: the hip joint is not under it
    model = load_model(write(b, tmp_path, "hint"))
    assert model.notices == ("/skins/0/skeleton: node 2 is not a common root of the skin's "
                             "joints (joint node 1 is not under it); ignored, as three.js "
                             "and Blender do",)
    from .test_gltf_scene import posed_parts

    clip = model.clips[0]
    for a, b_ in zip(posed_parts(model, clip, 0.4), posed_parts(reference, reference.clips[0], 0.4)):
        assert np.array_equal(a, b_)
    result = invoke(*COMMANDS["pose"](tmp_path / "hint.glb", tmp_path))
    assert result.exit_code == 0, result.output
    assert "skinrender: note: " in result.stderr and "not a common root" in result.stderr


# --- keys out of order ----------------------------------------------------------------------

def keyed_file(folder, times, values, interpolation="LINEAR", name="keys"):
    """A quad on a node whose translation one sampler animates."""
    b = GltfBuilder()
    add_mesh(b, QUAD, QUAD_FACES)
    b.json["nodes"] = [{"mesh": 0}]
    clip = {"name": "move"}
    add_channel(b, clip, 0, "translation", times, values, interpolation)
    b.json["animations"] = [clip]
    return write(b, folder, name)


def translation_at(model, times) -> np.ndarray:
    return model.clips[0].sample(model.skeleton, np.asarray(times, float)).translations[:, 0]


SAMPLED = [-1.0, 0.0, 0.25, 0.5, 0.8, 1.0, 1.7, 2.0, 3.0]


def test_keys_out_of_order_are_sorted_with_their_values(tmp_path):
    ordered = keyed_file(tmp_path, [0, 0.5, 1, 2], [[0, 0, 0], [1, 0, 0], [1, 2, 0], [3, 0, 0]],
                         name="ordered")
    shuffled = keyed_file(tmp_path, [1, 0, 2, 0.5], [[1, 2, 0], [0, 0, 0], [3, 0, 0], [1, 0, 0]])
    model = load_model(shuffled)
    assert model.notices == ("/animations/0/samplers/0: keyframe times out of order; sorted "
                             "(as Blender reads them)",)
    assert np.array_equal(translation_at(model, SAMPLED),
                          translation_at(load_model(ordered), SAMPLED))
    assert model.clips[0].duration == 2.0


def test_cubic_spline_keys_move_with_their_tangents(tmp_path):
    keys = {0.0: ([0, 0, 0], [0, 0, 0], [1, 0, 0]), 1.0: ([0, 1, 0], [2, 0, 0], [0, 0, 1]),
            2.0: ([1, 1, 1], [0, 3, 0], [0, 0, 0])}

    def values(order):
        return [v for t in order for v in keys[t]]

    ordered = keyed_file(tmp_path, [0, 1, 2], values([0.0, 1.0, 2.0]), "CUBICSPLINE", "ordered")
    shuffled = keyed_file(tmp_path, [2, 0, 1], values([2.0, 0.0, 1.0]), "CUBICSPLINE")
    assert np.allclose(translation_at(load_model(shuffled), SAMPLED),
                       translation_at(load_model(ordered), SAMPLED), rtol=0, atol=1e-12)


def test_keys_at_one_time_keep_the_last(tmp_path):
    """A zero-length interval has nothing to interpolate: the last key in file order at
    that time stays (Blender replaces a key set again at the same frame)."""
    doubled = keyed_file(tmp_path, [0, 1, 1, 2], [[0, 0, 0], [5, 0, 0], [1, 0, 0], [2, 0, 0]])
    single = keyed_file(tmp_path, [0, 1, 2], [[0, 0, 0], [1, 0, 0], [2, 0, 0]], name="single")
    model = load_model(doubled)
    assert model.notices == ("/animations/0/samplers/0: 1 key at a time that a later key has "
                             "too; the last one kept",)
    assert np.array_equal(translation_at(model, SAMPLED),
                          translation_at(load_model(single), SAMPLED))
    result = invoke(*COMMANDS["play"](doubled, tmp_path))
    assert result.exit_code == 0, result.output


# --- nothing to draw ------------------------------------------------------------------------

def scene_file(folder, name, mode=None, mesh=True):
    """A scene of one node (with a points or lines mesh, or none) and a clip moving it,
    so that play gets as far as drawing."""
    b = GltfBuilder()
    if mesh:
        add_mesh(b, QUAD, None if mode is not None else QUAD_FACES, mode=mode)
        b.json["nodes"] = [{"mesh": 0}]
    else:
        b.json["nodes"] = [{"name": "empty"}]
    b.json["scenes"] = [{"nodes": [0]}]
    clip = {"name": "move"}
    add_channel(b, clip, 0, "translation", [0, 1], [[0, 0, 0], [1, 0, 0]])
    b.json["animations"] = [clip]
    return write(b, folder, name)


@pytest.mark.parametrize("what", ["empty", "points", "lines"])
@pytest.mark.parametrize("command", list(COMMANDS))
def test_nothing_to_draw_is_one_line(tmp_path, what, command):
    path = scene_file(tmp_path, what, mode={"empty": None, "points": 0, "lines": 1}[what],
                      mesh=what != "empty")
    line = one_line_failure(invoke(*COMMANDS[command](path, tmp_path)), str(path),
                            "nothing to draw: no triangles in the default scene and no skin")
    assert not (tmp_path / "p.png").exists() and not (tmp_path / "p.gif").exists(), line


def test_an_animation_only_file_is_described_and_drawn_as_bones(tmp_path):
    path = CORPUS / "gltf-motion" / "Med_MovementBasic.glb"
    if not path.exists():
        pytest.skip(f"{path} is not here")
    model = load_model(path)
    assert [part.source for part in model.parts] == ["bones"] and len(model.clips) == 11
    assert "no mesh to draw; its skeleton is drawn as bones" in model.notices
    result = invoke(*COMMANDS["info"](path, tmp_path))
    assert result.exit_code == 0, result.output
    assert "parts     1 (drawn primitives, in draw order)" in result.output
    assert "clips     11" in result.output and "Traceback" not in result.output
    for command in ("pose", "play"):
        result = invoke(*COMMANDS[command](path, tmp_path))
        assert result.exit_code == 0, result.output


# --- the 1e12 limit ---------------------------------------------------------------------------

LIMIT = "is beyond the limit of 1e+12 in magnitude"


def test_a_huge_position_is_refused_by_every_command_at_its_pointer(tmp_path):
    """3e38 (near float32's largest) used to pass info and pose and fail play with a
    numerical failure naming neither file nor field."""
    b = skinned_builder()
    positions = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 3e38, 0]], np.float32)
    b.json["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = b.add_accessor(
        positions, min_max=True)
    path = write(b, tmp_path, "huge")
    for command in COMMANDS:
        one_line_failure(invoke(*COMMANDS[command](path, tmp_path)),
                         f"{path}: /meshes/0/primitives/0/attributes/POSITION: vertex 3: "
                         f"3e+38 {LIMIT}")


def edited(tmp_path, name, edit):
    b = skinned_builder()
    edit(b)
    return write(b, tmp_path, name)


def big(b, shape):
    return b.add_accessor(np.full(shape, 2e12, np.float32))


@pytest.mark.parametrize("name, edit, pointer", [
    ("translation", lambda b: b.json["nodes"][1].update(translation=[0, -1.5e12, 0]),
     "/nodes/1/translation: component 1: -1.5e+12"),
    ("scale", lambda b: b.json["nodes"][2].update(scale=[1, 1, 1e13]),
     "/nodes/2/scale: component 2: 1e+13"),
    ("matrix", lambda b: b.json["nodes"][0].update(
        matrix=[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 5e12, 0, 0, 1]),
     "/nodes/0/matrix: component 12: 5e+12"),
    ("morph delta", lambda b: b.json["meshes"][0]["primitives"][0]["targets"][0].update(
        POSITION=big(b, (4, 3))), "/meshes/0/primitives/0/targets/0/POSITION: vertex 0"),
    ("inverse bind", lambda b: b.json["skins"][0].update(inverseBindMatrices=b.add_accessor(
        np.array([np.eye(4), np.diag([1, 1, 1, 1.0]) + np.eye(4, k=3) * 3e12], np.float32))),
     "/skins/0/inverseBindMatrices: matrix 1: 3e+12"),
    ("animated translation", lambda b: b.json["animations"][0]["samplers"][1].update(
        output=big(b, (3, 3))), "/animations/0/samplers/1/output: key 0: 2e+12"),
])
def test_huge_numbers_are_refused_where_they_are(tmp_path, name, edit, pointer):
    path = edited(tmp_path, name.replace(" ", "_"), edit)
    with pytest.raises(FormatError) as info:
        load_model(path)
    assert str(info.value).startswith(f"{path}: {pointer}") and str(info.value).endswith(LIMIT)


def test_numbers_at_the_limit_load(tmp_path):
    path = edited(tmp_path, "edge", lambda b: b.json["nodes"][1].update(
        translation=[0, 1e12, 0]))
    assert load_model(path).skeleton.translations[1, 1] == 1e12
