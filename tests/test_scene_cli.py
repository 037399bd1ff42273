"""``skinrender scene``: a scene file (or a crowd) to every output play writes; the
instance images, the per-character annotations and COCO file; a bad scene file as one
line with its JSON pointer (exit 2, nothing written); the same bytes with --jobs 2, for
the same seed, and from the scene file that --write-scene saves."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

from skinrender.cli import main


SMALL = ["--size", "64x48", "--backend", "osmesa", "--quiet"]
CORPUS = Path(__file__).resolve().parents[1].parent / "shared" / "corpus"
pytestmark = pytest.mark.filterwarnings("ignore:__array__ implementation:DeprecationWarning")


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args], prog_name="skinrender")


def write(path: Path, document) -> Path:
    path.write_text(json.dumps(document), encoding="utf-8")
    return path


TWO = {"characters": [{"model": "ogre"},
                      {"model": "ogre", "position": [-0.3, -1.5], "heading": 40, "start": 0.3}]}


def files(folder: Path) -> dict:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def test_a_scene_of_one_writes_the_bytes_of_play(tmp_path):
    scene = write(tmp_path / "one.json", {"characters": [{"model": "ogre"}]})
    for name, args in (("play", ["play", "--model", "ogre"]), ("scene", ["scene", scene])):
        result = run(*args, "--frames", 3, *SMALL, "--depth", "--mask", "--annotations",
                     tmp_path / f"{name}.json", f"{tmp_path / name}/")
        assert result.exit_code == 0, result.output
    assert files(tmp_path / "play") == files(tmp_path / "scene")
    play = json.loads((tmp_path / "play.json").read_text())
    scene = json.loads((tmp_path / "scene.json").read_text())
    assert scene["characters"][0]["model"].endswith("ogre")
    for a, b in zip(play["frames"], scene["frames"]):
        assert b["joints_world"] == a["joints_world"]
        assert b["characters"][0]["joints_visible"] == a["joints_visible"]


def test_two_characters_instances_annotations_and_coco(tmp_path):
    from pycocotools.coco import COCO

    scene = write(tmp_path / "two.json", TWO)
    out = tmp_path / "frames"
    out.mkdir()
    result = run("scene", scene, "--frames", 2, *SMALL, "--instances", "--amodal", "--mask",
                 "--floor", "--annotations", tmp_path / "ann.json", "--coco",
                 tmp_path / "coco.json", out)
    assert result.exit_code == 0, result.output
    annotations = json.loads((tmp_path / "ann.json").read_text())
    assert [c["index"] for c in annotations["characters"]] == [0, 1]
    coco = COCO(str(tmp_path / "coco.json"))
    for record in annotations["frames"]:
        png = out / record["file"]
        instances = np.asarray(Image.open(png.with_name(png.stem + "_instances.png")))
        assert instances.dtype == np.uint16 and set(np.unique(instances)) == {0, 1, 2}
        mask = np.asarray(Image.open(png.with_name(png.stem + "_mask.png"))) > 0
        assert (mask == (instances > 0)).all()       # the union, the floor not in it
        assert "joints_world" not in record            # per character in a scene of two
        for c in record["characters"]:
            amodal = np.asarray(Image.open(png.with_name(png.stem + f"_amodal_{c['index']}.png")))
            assert c["pixels"] == int((instances == c["index"] + 1).sum())
            assert c["visible_fraction"] == pytest.approx(c["pixels"] / (amodal > 0).sum())
        image = next(i for i in coco.dataset["images"] if i["file_name"].endswith(record["file"]))
        found = coco.loadAnns(coco.getAnnIds(imgIds=[image["id"]]))
        assert sorted(a["track_id"] for a in found) == [0, 1]
        for a in found:
            assert (coco.annToMask(a) == (instances == a["track_id"] + 1)).all()
            flags = np.array(a["keypoints"][2::3])
            visible = record["characters"][a["track_id"]]["joints_visible"]
            assert ((flags == 2) == np.array(visible)).all()


def test_jobs_two_write_the_bytes_of_one(tmp_path):
    scene = write(tmp_path / "two.json", TWO)
    for jobs in (1, 2):
        result = run("scene", scene, "--frames", 3, *SMALL, "--instances", "--jobs", jobs,
                     f"{tmp_path / f'j{jobs}'}/")
        assert result.exit_code == 0, result.output
    assert files(tmp_path / "j1") == files(tmp_path / "j2")


@pytest.mark.parametrize("document, pointer", [
    ({"characters": [{"model": "ogre", "speed": 0}]}, "/characters/0/speed"),
    ({"characters": [{"model": "ogre", "positon": [1, 2]}]}, "/characters/0/positon"),
    ({"characters": [{"model": "ogre", "position": [1]}]}, "/characters/0/position"),
    ({"characters": [{"clip": 0}]}, "/characters/0/model"),
    ({"characters": []}, "/characters"),
    ({"characters": [{"model": "ogre"}], "camera": {"type": "zoom"}}, "/camera/type"),
    ({"characters": [{"model": "ogre"}], "fps": 0}, "/fps"),
    ({"characters": [{"model": "ogre"}], "set": "room.fbx"}, "/set/file"),
    ({"characters": [{"model": "ogre"}], "set": "room.obj"}, "/set/file"),
    ({"characters": [{"model": "ogre", "motion_clip": 1}]}, "/characters/0/motion_clip"),
    ({"characters": [{"model": "nowhere.glb"}]}, "/characters/0/model"),
    ({"characters": [{"model": "ogre", "motion": "none.bvh"}]}, "/characters/0/motion"),
    ({"characters": [{"model": "ogre"}], "camera": {"type": "follow", "character": 3}},
     "/camera/character"),
])
def test_a_bad_scene_file_is_one_line_with_its_pointer(tmp_path, document, pointer):
    scene = write(tmp_path / "bad.json", document)
    result = run("scene", scene, *SMALL, tmp_path / "out")
    assert result.exit_code == 2
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and f"bad.json: {pointer}: " in lines[0], result.output
    assert not (tmp_path / "out").exists()


def test_not_json_is_one_line_too(tmp_path):
    scene = tmp_path / "bad.json"
    scene.write_text('{"characters": [', encoding="utf-8")
    result = run("scene", scene, *SMALL, tmp_path / "out.gif")
    assert result.exit_code == 2 and "bad.json" in result.output
    assert len(result.output.strip().splitlines()) == 1 and not (tmp_path / "out.gif").exists()


def test_relative_paths_resolve_against_the_scene_files_folder(tmp_path, monkeypatch):
    folder = tmp_path / "scenes"
    folder.mkdir()
    capsule = Path(__file__).resolve().parents[1] / "assets" / "capsule"
    if not capsule.exists():
        pytest.skip("no capsule folder in assets")
    (folder / "models").symlink_to(capsule)
    scene = write(folder / "s.json", {"characters": [{"model": "models"}]})
    monkeypatch.chdir(tmp_path)
    result = run("scene", scene, "--frames", 1, *SMALL, f"{tmp_path / 'out'}/")
    assert result.exit_code == 0, result.output


def test_a_gif_of_a_scene(tmp_path):
    scene = write(tmp_path / "two.json", TWO)
    result = run("scene", scene, "--frames", 2, *SMALL, tmp_path / "two.gif")
    assert result.exit_code == 0, result.output
    assert Image.open(tmp_path / "two.gif").n_frames == 2


def test_a_set_is_drawn_and_hides_joints_but_is_no_instance(tmp_path):
    # A wall 0.9 high in front of the ogre's legs (+z is towards the camera's side).
    (tmp_path / "wall.obj").write_text(
        "v -1.5 0 0.6\nv 2 0 0.6\nv 2 0.9 0.6\nv -1.5 0.9 0.6\nf 1 2 3\nf 1 3 4\n")
    scene = write(tmp_path / "s.json", {"characters": [{"model": "ogre"}], "set": "wall.obj"})
    result = run("scene", scene, "--frames", 1, *SMALL, "--instances", "--depth", "--mask",
                 "--annotations", tmp_path / "a.json", f"{tmp_path / 'out'}/")
    assert result.exit_code == 0, result.output
    out = tmp_path / "out"
    instances = np.asarray(Image.open(out / "frame_0000_instances.png"))
    depth = np.load(out / "frame_0000_depth.npy")
    assert ((depth > 0) & (instances == 0)).any()          # the wall: depth, no instance
    assert set(np.unique(instances)) == {0, 1}
    record = json.loads((tmp_path / "a.json").read_text())["frames"][0]
    names = json.loads((tmp_path / "a.json").read_text())["joint_names"]
    visible = dict(zip(names, record["joints_visible"]))
    heights = dict(zip(names, (p[1] for p in record["joints_world"])))
    low = [n for n in names if heights[n] < 0.5]           # knees, ankles, toes
    high = [n for n in names if heights[n] > 1.3 and n.startswith(("head", "neck"))]
    assert len(low) >= 4 and not any(visible[n] for n in low)    # behind the wall
    assert high and all(visible[n] for n in high)                # above it


def crowd_args(tmp_path, seed, *extra):
    return ["scene", "--crowd", 3, "--models", "ogre,capsule", "--seed", seed, "--frames", 2,
            *SMALL, "--instances", *extra]


def test_the_same_seed_gives_the_same_bytes_and_the_written_scene_renders_them(tmp_path):
    first = run(*crowd_args(tmp_path, 5, "--write-scene", tmp_path / "drawn.json"),
                f"{tmp_path / 'a'}/")
    assert first.exit_code == 0, first.output
    again = run(*crowd_args(tmp_path, 5), f"{tmp_path / 'b'}/")
    assert again.exit_code == 0, again.output
    assert files(tmp_path / "a") == files(tmp_path / "b")
    drawn = json.loads((tmp_path / "drawn.json").read_text())
    assert len(drawn["characters"]) == 3 and "crowd" not in drawn
    replay = run("scene", tmp_path / "drawn.json", "--frames", 2, *SMALL, "--instances",
                 f"{tmp_path / 'c'}/")
    assert replay.exit_code == 0, replay.output
    assert files(tmp_path / "a") == files(tmp_path / "c")


@pytest.mark.skipif(not (CORPUS / "gltf-motion").is_dir(), reason="no corpus")
def test_a_models_folder_passes_over_animation_only_files(tmp_path):
    from skinrender.api.scene import scene_loader
    from skinrender.scene.crowds import model_choices

    chosen = model_choices([str(CORPUS / "gltf-motion")], scene_loader())
    assert chosen == [str(CORPUS / "gltf-motion" / "manny_med_mod.gltf")]


def test_the_schema_and_the_checks_agree():
    """The schema lists exactly the fields the checks take, and the example scene and
    every scene these tests write pass both."""
    jsonschema = pytest.importorskip("jsonschema")
    from skinrender.scene import spec

    root = Path(__file__).resolve().parents[1]
    schema = json.loads((root / "skinrender" / "scene" / "scene.schema.json").read_text())
    defs = schema["$defs"]
    assert set(schema["properties"]) == set(spec.TOP_FIELDS)
    assert set(defs["character"]["properties"]) == set(spec.CHARACTER_FIELDS)
    assert set(defs["set"]["properties"]) == set(spec.SET_FIELDS)
    assert set(defs["crowd"]["properties"]) == set(spec.CROWD_FIELDS)
    example = json.loads((root / "examples" / "scene.json").read_text())
    for document in (example, TWO):
        jsonschema.validate(document, schema)
        spec.check_scene(document)
    for bad in ({"characters": [{"model": "ogre", "speed": 0}]},
                {"characters": [{"model": "ogre", "clip": 0, "motion": "a.bvh"}]},
                {"characters": [{"model": "ogre"}], "set": {"file": "room.fbx"}}):
        with pytest.raises(jsonschema.ValidationError):
            jsonschema.validate(bad, schema)
        with pytest.raises(spec.SceneFileError):
            spec.check_scene(bad)


def test_a_fixed_camera_is_the_annotated_camera_with_its_field_of_view(tmp_path):
    from skinrender.rendering.camera import look_at

    eye, target = [3.0, 1.5, 4.0], [0.0, 0.9, 0.0]
    scene = write(tmp_path / "s.json", dict(TWO, camera={"type": "fixed", "eye": eye,
                                                         "target": target, "fov": 30}))
    result = run("scene", scene, "--frames", 2, *SMALL, "--flow", "--annotations",
                 tmp_path / "a.json", f"{tmp_path / 'out'}/")
    assert result.exit_code == 0, result.output
    frames = json.loads((tmp_path / "a.json").read_text())["frames"]
    expected = np.diag([1.0, -1.0, -1.0, 1.0]) @ np.linalg.inv(look_at(eye, target))
    focal = 48 / (2 * np.tan(np.radians(15.0)))
    for record in frames:
        assert np.allclose(record["camera"]["world_to_camera"], expected, atol=1e-9)
        assert record["camera"]["fy"] == pytest.approx(focal)
    # A fixed camera and a still set: the flow is the characters' motion alone, and the
    # joints project where the annotations say through this camera.
    flow = np.load(tmp_path / "out" / "frame_0000_flow_forward.npy")
    assert np.isfinite(flow).all() and np.abs(flow).max() > 0


def test_flow_normals_and_parts_of_a_scene(tmp_path):
    scene = write(tmp_path / "two.json", TWO)
    out = tmp_path / "out"
    result = run("scene", scene, "--frames", 2, *SMALL, "--flow", "--normals", "--parts",
                 "--instances", f"{out}/")
    assert result.exit_code == 0, result.output
    instances = np.asarray(Image.open(out / "frame_0001_instances.png"))
    parts = np.asarray(Image.open(out / "frame_0001_parts.png"))
    normals = np.load(out / "frame_0001_normals.npy")
    assert ((parts > 0) == (instances > 0)).all()
    assert ((np.abs(normals).sum(axis=-1) > 0) == (instances > 0)).all()
    # The two ogres share their part names: the same labels on both.
    assert set(np.unique(parts[instances == 1])) & set(np.unique(parts[instances == 2]))


def test_a_set_receives_the_key_lights_shadow(tmp_path):
    """The ogre's shadow on a ground quad: the set's pixels darker where the ogre stands
    than in the same shot with the ogre shrunk to nothing (one fixed camera for both)."""
    (tmp_path / "ground.obj").write_text(
        "v -4 0 -4\nv 4 0 -4\nv 4 0 4\nv -4 0 4\nf 1 3 2\nf 1 4 3\n")
    camera = {"type": "fixed", "eye": [3.5, 2.5, 4.5], "target": [0, 0.6, 0], "fov": 50}
    pictures = {}
    for name, scale in (("ogre", 1.0), ("none", 0.001)):
        scene = write(tmp_path / f"{name}.json", {
            "characters": [{"model": "ogre", "scale": scale}], "set": "ground.obj",
            "camera": camera})
        result = run("scene", scene, "--frames", 1, "--size", "96x72", "--backend", "osmesa",
                     "--quiet", "--instances", f"{tmp_path / name}/")
        assert result.exit_code == 0, result.output
        folder = tmp_path / name
        pictures[name] = (np.asarray(Image.open(folder / "frame_0000.png")).astype(float),
                          np.asarray(Image.open(folder / "frame_0000_instances.png")))
    (lit, lit_ids), (bare, bare_ids) = pictures["ogre"], pictures["none"]
    ground = (lit_ids == 0) & (bare_ids == 0) & (bare.sum(axis=-1) < 3 * 250)
    darker = (bare - lit).sum(axis=-1)[ground]
    assert (darker > 30).sum() > 20             # a shadow of some size
    assert (darker > -3).all()                  # and nothing lighter


def test_a_written_scene_names_the_same_files_from_another_folder(tmp_path, monkeypatch):
    capsule = Path(__file__).resolve().parents[1] / "assets" / "capsule"
    monkeypatch.chdir(capsule.parent)
    (tmp_path / "elsewhere").mkdir()
    drawn = tmp_path / "elsewhere" / "drawn.json"
    result = run("scene", "--crowd", 2, "--models", "capsule,./capsule", "--seed", 1,
                 "--frames", 1, *SMALL, "--write-scene", drawn, f"{tmp_path / 'a'}/")
    assert result.exit_code == 0, result.output
    monkeypatch.chdir(tmp_path)
    replay = run("scene", drawn, "--frames", 1, *SMALL, f"{tmp_path / 'b'}/")
    assert replay.exit_code == 0, replay.output
    assert files(tmp_path / "a") == files(tmp_path / "b")


def test_human_characters_take_their_body_and_seed(tmp_path):
    from skinrender.people.paths import data_file

    if not data_file().is_dir():
        pytest.skip("the human data is not set up (make setup)")
    scene = write(tmp_path / "people.json", {"characters": [
        {"model": "human", "body": "random", "seed": 1},
        {"model": "human", "body": "random", "seed": 2, "position": [1.2, 0]},
        {"model": "human", "body": "random", "seed": 1, "position": [-1.2, 0]}]})
    result = run("scene", scene, "--frames", 1, *SMALL, "--instances", "--annotations",
                 tmp_path / "a.json", f"{tmp_path / 'out'}/")
    assert result.exit_code == 0, result.output
    top = json.loads((tmp_path / "a.json").read_text())["characters"]
    assert all("body" in c for c in top)
    assert top[0]["body"] == top[2]["body"] != top[1]["body"]     # the seed draws the body
    instances = np.asarray(Image.open(tmp_path / "out" / "frame_0000_instances.png"))
    assert set(np.unique(instances)) == {0, 1, 2, 3}


def takes_folder(tmp_path: Path, with_good: bool = True) -> Path:
    """A folder of BVH takes: three of a skeleton no model here maps onto, and (with_good)
    the ogre's own walk exported as BVH."""
    import skinrender

    from .bvh_helpers import big_bvh

    folder = tmp_path / "takes"
    folder.mkdir()
    for i in range(3):
        (folder / f"odd{i}.bvh").write_text(big_bvh(3, 6, seed=i))
    if with_good:
        skinrender.export(skinrender.load("ogre"), folder / "walk.bvh")
    return folder


def test_a_crowd_passes_over_a_take_its_model_cannot_play_with_a_note(tmp_path):
    folder = takes_folder(tmp_path)
    result = run("scene", "--crowd", 3, "--models", "ogre", "--motions", folder, "--seed", 3,
                 "--frames", 2, *SMALL, "--write-scene", tmp_path / "drawn.json",
                 f"{tmp_path / 'out'}/")
    assert result.exit_code == 0, result.output
    drawn = json.loads((tmp_path / "drawn.json").read_text())["characters"]
    assert [Path(c["motion"]).name for c in drawn] == ["walk.bvh"] * 3
    notes = [line for line in result.stderr.splitlines() if line.startswith("skinrender: note")]
    assert notes and all("cannot" in n or "none of its joints" in n for n in notes)
    assert all(n.endswith("a character drawn to play it plays walk.bvh instead") for n in notes)
    assert len(set(notes)) == len(notes) and not any("--map" in n for n in notes)  # once each
    assert len(list((tmp_path / "out").glob("frame_*.png"))) == 2


def test_a_crowd_none_of_whose_takes_fits_is_one_line_and_writes_nothing(tmp_path):
    folder = takes_folder(tmp_path, with_good=False)
    result = run("scene", "--crowd", 2, "--models", "ogre", "--motions", folder, "--seed", 1,
                 "--frames", 2, *SMALL, f"{tmp_path / 'out'}/")
    assert result.exit_code == 1
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"skinrender: error: {folder}: none of its 3 "
                                                   "motions can be retargeted onto ogre")
    assert "--map" not in lines[0]                # a crowd has no joint map to pass
    assert not (tmp_path / "out").exists()
