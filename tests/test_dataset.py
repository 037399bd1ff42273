"""walk and play's dataset outputs: --views, --depth, --mask, --annotations: the files and
their layout, the JSON's exact shape, that the pieces agree with each other and with the
model, several views from one posing, --jobs, usage errors, and publication as one
output."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from skinrender.loading import load_model
from skinrender.rendering.camera import view_direction

from .conftest import CORPUS
from .dataset_tools import (SMALL, camera_matrices, dataset, folder_bytes, frame_files,
                            ray_hits, read_dataset, run)
from .helpers import Skinner, walk_rotations

RECORD_KEYS = {"index", "view", "file", "time", "t", "camera", "joints_world", "joints_camera",
               "joints_pixel", "joints_visible", "bbox_world"}
CAMERA_KEYS = {"fx", "fy", "cx", "cy", "world_to_camera"}


def eye_direction(record, centre):
    """Unit direction from ``centre`` to the camera of a record."""
    _, to_cam = camera_matrices(record)
    eye = -to_cam[:3, :3].T @ to_cam[:3, 3]
    return (eye - centre) / np.linalg.norm(eye - centre)


def test_the_shape_is_exactly_the_documented_one(tmp_path):
    out, data = dataset(tmp_path, "--views", "2")
    model = load_model("ogre")
    assert list(data) == ["image_size", "joint_names", "frames"]
    assert data["image_size"] == [96, 72] and data["joint_names"] == list(model.joint_names)
    joints = model.joint_count
    order = [(r["index"], r["view"]) for r in data["frames"]]
    assert order == [(k, v) for k in range(3) for v in range(2)]
    for r in data["frames"]:
        assert set(r) == RECORD_KEYS and set(r["camera"]) == CAMERA_KEYS
        assert r["file"] == f"view{r['view']}/frame_{r['index']:04d}.png"
        assert (out / r["file"]).is_file()
        assert np.shape(r["camera"]["world_to_camera"]) == (4, 4)
        assert r["camera"]["fx"] == r["camera"]["fy"] == pytest.approx(72 / (2 * np.tan(np.pi / 8)))
        assert (r["camera"]["cx"], r["camera"]["cy"]) == (48.0, 36.0)
        assert np.shape(r["joints_world"]) == np.shape(r["joints_camera"]) == (joints, 3)
        assert np.shape(r["joints_pixel"]) == (joints, 2)
        assert len(r["joints_visible"]) == joints
        assert {type(v) for v in r["joints_visible"]} == {bool}
        low, high = np.array(r["bbox_world"])
        assert (low < high).all()
        # The walk: frame k is clip time k * 2 s / 3, t = sin(phase).
        assert r["time"] == pytest.approx(r["index"] * 2.0 / 3)
        assert r["t"] == pytest.approx(np.sin(2 * np.pi * r["index"] / 3))
    names = sorted(p.relative_to(out).as_posix() for p in out.rglob("*"))
    assert names == sorted([f"view{v}" for v in range(2)] + [
        f"view{v}/frame_{k:04d}{end}" for v in range(2) for k in range(3)
        for end in (".png", "_depth.npy", "_mask.png")])


def test_the_pieces_agree(tmp_path):
    """Each joint's world position through the saved camera gives its saved camera
    coordinates and pixel; the mask is exactly where depth is; the mask is the model in
    the image; the bounds hold the posed mesh."""
    out, data = dataset(tmp_path, "--views", "2")
    model = load_model("ogre")
    rotations = walk_rotations(model, 3)
    for r in data["frames"]:
        k, to_cam = camera_matrices(r)
        world = np.array(r["joints_world"])
        camera = world @ to_cam[:3, :3].T + to_cam[:3, 3]
        assert np.allclose(camera, r["joints_camera"], rtol=0, atol=1e-12)
        projected = camera @ k.T
        assert np.abs(projected[:, :2] / projected[:, 2:] - r["joints_pixel"]).max() < 1e-9
        image, mask, depth = frame_files(out, r)
        assert mask.dtype == np.uint8 and set(np.unique(mask)) <= {0, 255}
        assert np.array_equal(mask == 255, depth > 0) and depth.dtype == np.float32
        drawn = (image != 255).any(axis=2)        # OSMesa: no antialiasing
        assert np.array_equal(drawn, mask == 255)
        vertices, _ = Skinner(model).skin(rotations[r["index"]])
        assert np.allclose(r["joints_world"],
                           Skinner(model).joint_positions(rotations[r["index"]]), atol=1e-12)
        assert np.allclose(r["bbox_world"], [vertices.min(axis=0), vertices.max(axis=0)])


NUDGES = [(0, 0), (0.02, 0), (-0.02, 0), (0, 0.02), (0, -0.02)]   # pixels


def crossings(record, j, vertices, faces):
    """Surfaces that the ray through the centre of joint j's pixel crosses before and
    after the joint's depth, or None where that is not clear cut: a surface within 2 % of
    the joint's depth, or rays nudged by a fiftieth of a pixel crossing other surfaces
    (the centre lies on an edge)."""
    k, to_cam = camera_matrices(record)
    centre = np.floor(record["joints_pixel"][j]) + 0.5
    pixels = np.array([[*(centre + nudge), 1.0] for nudge in NUDGES])
    directions = pixels @ np.linalg.inv(k).T @ to_cam[:3, :3]      # camera z = 1
    eye = -to_cam[:3, :3].T @ to_cam[:3, 3]
    depth, _ = ray_hits(eye, directions, vertices, faces)
    depth = depth / record["joints_camera"][j][2]
    before = (depth < 1).sum(axis=1)
    after = (np.isfinite(depth) & (depth > 1)).sum(axis=1)
    if (before != before[0]).any() or (after != after[0]).any() \
            or (np.abs(depth - 1) < 0.02).any():
        return None
    return int(before[0]), int(after[0])


def joints_against_parity(out, data, model, vertices_of):
    """Every joint inside the body projects inside the mask, and joints_visible says
    whether the ray to the joint's pixel enters no body but the joint's own: checked by
    ray parity on the posed mesh. Returns how many joints were seen and hidden."""
    seen = hidden = 0
    faces = np.concatenate([p.faces + sum(len(q.vertices) for q in model.parts[:i])
                            for i, p in enumerate(model.parts)])
    for r in data["frames"]:
        vertices = vertices_of(r)
        _, mask, _ = frame_files(out, r)
        for j, (pixel, visible) in enumerate(zip(r["joints_pixel"], r["joints_visible"])):
            crossed = crossings(r, j, vertices, faces)
            if crossed is None:
                continue
            before, after = crossed
            inside = after % 2 == 1
            if inside:
                assert mask[int(pixel[1]), int(pixel[0])] == 255
            assert visible == (before == (1 if inside else 0)), (r["index"], r["view"], j)
            seen, hidden = seen + visible, hidden + (not visible)
    return seen, hidden


@pytest.mark.slow
def test_joints_inside_show_in_the_mask_and_visibility_follows_parity(tmp_path):
    model = load_model("ogre")
    out, data = dataset(tmp_path, "--views", "3", frames="2")
    rotations = walk_rotations(model, 2)
    seen, hidden = joints_against_parity(
        out, data, model, lambda r: Skinner(model).skin(rotations[r["index"]])[0])
    assert seen > 40 and hidden > 10


def test_views_are_evenly_around_and_each_frames_the_model(tmp_path):
    out, data = dataset(tmp_path, "--views", "4", "--view", "30,10", frames="1")
    centre = np.array(data["frames"][0]["bbox_world"]).mean(axis=0)
    for r in data["frames"]:
        direction = eye_direction(r, centre)
        assert np.allclose(direction, view_direction(30 + 90 * r["view"], 10), atol=0.05)
        _, mask, _ = frame_files(out, r)
        rows, columns = np.nonzero(mask)
        assert rows.min() > 0 and columns.min() > 0            # whole, not cut off
        assert rows.max() < 71 and columns.max() < 95
        assert max(np.ptp(rows) / 72, np.ptp(columns) / 96) > 0.75   # and framed


def test_a_view_is_azimuth_from_the_front_and_elevation(tmp_path):
    """--view 0,0 looks at the front (+z), 90,0 at the left side (+x), 0,60 from above."""
    for angles, expected in (("0,0", (0, 0, 1)), ("90,0", (1, 0, 0)),
                             ("0,60", (0, np.sin(np.pi / 3), 0.5))):
        _, data = dataset(tmp_path, "--view", angles, frames="1", name="v" + angles[:2])
        r, = data["frames"]
        assert r["file"] == "frame_0000.png"
        _, to_cam = camera_matrices(r)
        eye_axis = -to_cam[2, :3]                       # the camera looks down its z
        assert np.allclose(eye_axis, expected, atol=1e-9), angles


@pytest.mark.slow
def test_view0_is_the_plain_render_and_jobs_give_the_same_dataset(tmp_path):
    """--views renders each frame's views from one posing; view 0 is the default view,
    so its frames are those of a plain run; --jobs 2 writes the same bytes."""
    one, _ = dataset(tmp_path, "--views", "3", name="one")
    two, _ = dataset(tmp_path, "--views", "3", "--jobs", "2", name="two")
    assert folder_bytes(one) == folder_bytes(two)
    assert (tmp_path / "one.json").read_bytes() == (tmp_path / "two.json").read_bytes()
    plain = tmp_path / "plain"
    plain.mkdir()
    assert run("walk", "--frames", "3", *SMALL, str(plain)).exit_code == 0
    view0 = {name[len("view0/"):]: data for name, data in folder_bytes(one).items()
             if name.startswith("view0/") and not name.endswith(("_depth.npy", "_mask.png"))}
    assert view0 == folder_bytes(plain)


def test_an_orbit_starts_at_each_view(tmp_path):
    """--camera orbit with --views: view i turns about the vertical from its direction,
    one turn per clip, at its elevation."""
    _, data = dataset(tmp_path, "--views", "2", "--camera", "orbit", frames="4")
    centre = np.array(data["frames"][0]["bbox_world"]).mean(axis=0)
    for r in data["frames"]:
        start = view_direction(45 + 180 * r["view"], np.degrees(np.arcsin(1 / 3)))
        azimuth = np.radians(45 + 180 * r["view"] + 90 * r["index"])
        expected = view_direction(np.degrees(azimuth), np.degrees(np.arcsin(1 / 3)))
        assert np.allclose(eye_direction(r, centre), expected, atol=0.05)
        if r["index"] == 0:
            assert np.allclose(eye_direction(r, centre), start, atol=0.05)


@pytest.mark.slow
def test_the_issue_command_on_cesium_man(tmp_path, monkeypatch):
    """`play --model CesiumMan.glb --views 4 --depth --mask --annotations ann.json frames/`
    writes a complete, self-consistent dataset (smaller and shorter here)."""
    source = CORPUS / "gltf" / "CesiumMan.glb"
    if not source.exists():
        pytest.skip("the corpus is not here")
    monkeypatch.chdir(tmp_path)
    (tmp_path / "frames").mkdir()
    result = run("play", "--model", str(source), "--views", "4", "--depth", "--mask",
                 "--annotations", "ann.json", "--frames", "3", *SMALL, "frames/")
    assert result.exit_code == 0, result.output
    data = read_dataset(tmp_path / "ann.json")
    model = load_model(str(source))
    assert data["joint_names"] == list(model.joint_names)
    assert len(data["frames"]) == 12
    for r in data["frames"]:
        assert r["t"] is None
        assert r["time"] == pytest.approx(r["index"] * model.clips[0].duration / 3)
        image, mask, depth = frame_files(tmp_path / "frames", r)
        assert np.array_equal(mask == 255, depth > 0) and (mask == 255).mean() > 0.02
        k, to_cam = camera_matrices(r)
        camera = np.array(r["joints_world"]) @ to_cam[:3, :3].T + to_cam[:3, 3]
        projected = camera @ k.T
        assert np.abs(projected[:, :2] / projected[:, 2:] - r["joints_pixel"]).max() < 1e-9
    from skinrender.posing import Poser

    poser = Poser(model)
    clip = model.clips[0]

    def vertices_of(r):
        pose = clip.sample(model.skeleton, np.array([r["time"]]))
        return np.concatenate([p.vertices for p in poser.pose_frame(poser.world(pose), pose, 0)])

    seen, hidden = joints_against_parity(tmp_path / "frames", data, model, vertices_of)
    assert seen > 0 and hidden > 0


def test_each_frame_is_posed_once_for_all_its_views(monkeypatch):
    from skinrender.scene.frames import render_frames
    from skinrender.looks import View
    from skinrender.scene.single import walk_shot
    from skinrender.posing import Poser
    from skinrender.rendering.camera import VIEW_DIRECTION, views_around

    calls = []
    real = Poser.pose_frame
    monkeypatch.setattr(Poser, "pose_frame", lambda self, *a: (calls.append(1), real(self, *a))[1])
    model = load_model("capsule")
    counts = []
    for views in (1, 4):
        calls.clear()
        directions = tuple(map(tuple, views_around(VIEW_DIRECTION, views)))
        frames = list(render_frames(walk_shot(model, 3, 1.0, View((32, 24), "osmesa",
                                                                   directions=directions))))
        assert [(f.index, f.view) for f in frames] == [(k, v) for k in range(3)
                                                       for v in range(views)]
        counts.append(len(calls))
    assert counts[0] == counts[1]


def test_the_default_view_is_azimuth_45_elevation_asin_one_third():
    from skinrender.rendering.camera import VIEW_DIRECTION

    assert np.allclose(view_direction(45, np.degrees(np.arcsin(1 / 3))),
                       VIEW_DIRECTION / np.linalg.norm(VIEW_DIRECTION), atol=1e-15)


def test_play_of_the_walk_clip_gives_t(tmp_path):
    _, data = dataset(tmp_path, "--clip", "walk", command="play", model="capsule", frames="4")
    assert [r["t"] for r in data["frames"]] == pytest.approx([0, 1, 0, -1], abs=1e-12)
    assert [r["time"] for r in data["frames"]] == pytest.approx([0, 0.5, 1, 1.5])


def readme_snippet() -> str:
    """The manual's indented Python block that reads a frame and draws its joints."""
    text = (Path(__file__).resolve().parent.parent / "docs" / "datasets.md").read_text()
    start = text.index("\n    import json\n") + 1
    end = text.index("\n\n", text.index("world = M[:3, :3].T", start))
    return "\n".join(line[4:] for line in text[start:end].splitlines())


def test_the_readme_snippet_reads_a_dataset(tmp_path, monkeypatch):
    out, data = dataset(tmp_path, "--views", "2", model="capsule", frames="2", name="frames")
    (tmp_path / "frames.json").rename(tmp_path / "ann.json")
    monkeypatch.chdir(tmp_path)
    names = {}
    exec(compile(readme_snippet(), "docs/datasets.md", "exec"), names)
    record = data["frames"][0]
    assert np.allclose([names["u"], names["v"]], record["joints_pixel"][0])
    # The pixel taken back to the world projects onto that pixel's centre, at its depth.
    back = names["M"][:3, :3] @ names["world"] + names["M"][:3, 3]
    assert np.isclose(back[2], names["depth"][names["i"], names["j"]])
    assert np.allclose((names["K"] @ (back / back[2]))[:2], [names["j"] + 0.5, names["i"] + 0.5])
    drawn = np.asarray(Image.open(tmp_path / "joints.png").convert("RGB"))
    image, _, _ = frame_files(out, record)
    for (u, v), seen in zip(record["joints_pixel"], record["joints_visible"]):
        assert tuple(drawn[int(v), int(u)]) == ((0, 255, 0) if seen else (255, 0, 0))
    assert (drawn != image).any(axis=2).mean() < 0.05
