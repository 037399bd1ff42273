"""A rigid part under a mirroring node (a negative determinant, glTF's winding rule: its
triangles turn the other way) looks exactly like the same geometry mirrored in the file
itself: the same picture, depth, normals, flow and parts, with back faces culled as for
any closed part, and each corner keeping its own colour (flat parts draw per corner)."""

from __future__ import annotations

import numpy as np
import pytest

import skinrender
from skinrender.gltf import GltfBuilder

from .gltf_scenes import add_channel, add_mesh, box, quat_xyzw, write

MIRROR = np.diag([-1.0, 1.0, 1.0])


def colours(vertices: np.ndarray) -> np.ndarray:
    """(V, 4) a colour per corner of the box, all different, from where it is."""
    return np.concatenate([(vertices > 0) * 0.8 + 0.1, np.ones((len(vertices), 1))], axis=1)


def box_scene(folder, mirror: str, smooth: bool):
    """A coloured closed box on a turning node. mirror: "none"; "file": its vertices
    mirrored in x in the file (faces reversed, to stay outward); "node": the node's scale
    mirrors it; "node later": the node's scale mirrors it from the third frame on."""
    vertices, faces = box(0.5)
    colour = colours(vertices)
    if mirror == "file":
        vertices, faces = vertices @ MIRROR, faces[:, ::-1]
    scales = {"none": [[1, 1, 1]] * 2, "file": [[1, 1, 1]] * 2, "node": [[-1, 1, 1]] * 2,
              "node later": [[1, 1, 1], [-1, 1, 1]]}[mirror]
    b = GltfBuilder()
    normals = vertices / np.linalg.norm(vertices, axis=1, keepdims=True) if smooth else None
    extra = {"COLOR_0": b.add_accessor(colour.astype(np.float32))}
    add_mesh(b, vertices, faces, normals, extra=extra, name="box")
    b.json["nodes"] = [{"name": "box", "mesh": 0, "scale": scales[0],
                        "rotation": quat_xyzw([1, 2, 0], 35)}]
    b.json["scenes"] = [{"nodes": [0]}]
    turn = {"name": "turn"}
    add_channel(b, turn, 0, "rotation", [0, 1], [quat_xyzw([1, 2, 0], 35),
                                                 quat_xyzw([1, 2, 0], 95)])
    add_channel(b, turn, 0, "scale", [0, 0.4], scales, "STEP")
    b.json["animations"] = [turn]
    return write(b, folder, mirror.replace(" ", "_"))


OPTIONS = dict(size=(96, 72), fps=4, frames=4, depth=True, mask=True, flow=True,
               normals=True, parts=True)


def assert_same_frames(a, b):
    assert np.array_equal(a.mask, b.mask)
    assert a.mask.mean() > 0.05
    difference = int(np.abs(a.image.astype(int) - b.image).max())
    assert difference <= 1, (a.index, difference)
    np.testing.assert_allclose(a.depth, b.depth, atol=1e-5)
    np.testing.assert_allclose(a.normals, b.normals, atol=1e-4)
    assert np.array_equal(a.parts, b.parts)


@pytest.mark.parametrize("smooth", [False, True], ids=["flat", "smooth"])
def test_a_mirroring_node_draws_as_the_mirrored_geometry(tmp_path, smooth):
    by_node = skinrender.load(box_scene(tmp_path, "node", smooth))
    in_file = skinrender.load(box_scene(tmp_path, "file", smooth))
    assert by_node.parts[0].faces.tolist() != in_file.parts[0].faces.tolist()
    for a, b in zip(skinrender.render(by_node, **OPTIONS),
                    skinrender.render(in_file, **OPTIONS), strict=True):
        assert_same_frames(a, b)
        np.testing.assert_allclose(a.flow_forward, b.flow_forward, atol=1e-3)
        np.testing.assert_allclose(a.flow_backward, b.flow_backward, atol=1e-3)


@pytest.mark.parametrize("smooth", [False, True], ids=["flat", "smooth"])
def test_a_node_that_starts_mirroring_mid_clip_turns_its_triangles_then(tmp_path, smooth):
    later = skinrender.render(skinrender.load(box_scene(tmp_path, "node later", smooth)),
                              **OPTIONS)
    plain = skinrender.render(skinrender.load(box_scene(tmp_path, "none", smooth)), **OPTIONS)
    mirrored = skinrender.render(skinrender.load(box_scene(tmp_path, "file", smooth)),
                                 **OPTIONS)
    for a, before, after in zip(later, plain, mirrored, strict=True):
        assert_same_frames(a, before if a.time < 0.4 else after)
    assert a.time > 0.4
