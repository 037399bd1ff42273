"""The renderer's pieces: camera framing, clip planes at any scale, back-face culling, and
backend choice."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from skinrender.errors import SkinrenderError
from skinrender.formats.folder import read_folder
from skinrender.loading import load_model, model_from_folder, resolve_model
from skinrender.posing import PosedPart
from skinrender.rendering import (VIEW_DIRECTION, YFOV, DrawFrame, Renderer, choose_backend,
                                  encloses_volume, fit_distance, homework_part,
                                  is_closed_oriented, look_at)
from skinrender.skinning import vertex_normals

from .conftest import GOLDEN_SIZE
from .helpers import mesh, still, with_mesh


def project(points, eye, target, aspect):
    """Normalized device x, y in [-1, 1] of points seen from eye looking at target."""
    local = (points - eye) @ look_at(eye, target)[:3, :3]
    depth = -local[:, 2]
    tan_y = np.tan(YFOV / 2)
    return local[:, 0] / (depth * tan_y * aspect), local[:, 1] / (depth * tan_y)


@pytest.mark.parametrize("scale", [1e-9, 0.01, 1.0, 300.0, 1e9])
def test_fit_distance_frames_every_point_tightly(scale):
    points = np.random.default_rng(0).normal(size=(500, 3)) * [1, 3, 0.5] * scale
    centre = np.zeros(3)
    direction = VIEW_DIRECTION / np.linalg.norm(VIEW_DIRECTION)
    distance = fit_distance(points, centre, direction, aspect=4 / 3, fill=0.9)
    x, y = project(points, centre + distance * direction, centre, 4 / 3)
    extent = max(np.abs(x).max(), np.abs(y).max())
    assert extent == pytest.approx(0.9, abs=1e-9)    # inside the frame, and no farther away


def moved(folder: str, scale: float, shift: float):
    """A model folder's model scaled about the origin, then shifted by (shift, shift, shift)."""
    data = read_folder(resolve_model(folder))
    offsets = data.offsets * scale
    offsets[data.parents < 0] += shift
    return model_from_folder(dataclasses.replace(data, vertices=data.vertices * scale + shift,
                                                 offsets=offsets))


SMALL = (96, 72)


@pytest.fixture(scope="module")
def capsule_still():
    model = load_model("capsule")
    image = still(model, model.key_poses[1], SMALL, "osmesa")
    assert (image.min(axis=2) < 250).mean() > 0.05      # the capsule does show
    return model, image


@pytest.mark.parametrize("scale, shift", [(1e-3, 0), (0.01, 0), (2e5, 0), (1e6, 0),
                                          (1, 1e6), (1e-3, 1e3), (1e6, -1e9)])
def test_any_scale_and_place_renders_as_the_original(capsule_still, scale, shift):
    """Near and far fit the model, and it is drawn relative to the camera: no blank or
    holed image when tiny or huge, no float32 jitter far from the origin."""
    model, expected = capsule_still
    image = still(moved("capsule", scale, shift), model.key_poses[1], SMALL, "osmesa")
    diff = np.abs(image.astype(int) - expected)
    off, rms = float((diff.max(axis=2) > 48).mean()), float(np.sqrt((diff ** 2).mean()))
    assert off <= 0.002 and rms < 1.0, f"{off:.2%} of pixels differ, RMS {rms:.1f}"


@pytest.mark.parametrize("scale, shift", [(1e-3, 0.0), (1.0, 0.0), (1e6, 1e9), (1e-3, -5e3)])
def test_draw_frame_holds_the_points_in_numbers_near_one(scale, shift):
    points = np.random.default_rng(1).normal(size=(400, 3)) * scale + shift
    centre = points.mean(axis=0)
    direction = VIEW_DIRECTION / np.linalg.norm(VIEW_DIRECTION)
    eye = centre + fit_distance(points, centre, direction, 4 / 3) * direction
    frame = DrawFrame.fitted(points, look_at(eye, centre))
    local = frame.local(points)
    assert 0.5 <= np.linalg.norm(local, axis=1).max() <= 2.0
    depth = -local @ frame.pose[:3, 2]
    assert frame.near < depth.min() and depth.max() < frame.far
    assert frame.far / frame.near < 20                  # a tight range: depth precision
    assert np.log2(frame.unit) == np.round(np.log2(frame.unit))   # exact division


def test_closed_oriented_surfaces_are_recognized():
    capsule = mesh(load_model("capsule")).faces
    assert is_closed_oriented(capsule)
    assert is_closed_oriented(mesh(load_model("ogre")).faces)
    assert not is_closed_oriented(capsule[1:])                          # a hole
    assert not is_closed_oriented(np.vstack([capsule[:1, ::-1], capsule[1:]]))  # one flipped
    assert not is_closed_oriented(np.vstack([capsule, capsule[:1]]))     # a duplicate face
    assert not is_closed_oriented(np.zeros((0, 3), int))


def test_open_meshes_are_drawn_from_both_sides(tmp_path):
    """A single triangle seen from behind is still drawn; culled, it would vanish."""
    vertices = np.array([[-1.0, -1, 0], [1, -1, 0], [0, 1, 0]])
    faces = np.array([[0, 2, 1]])                       # its front faces -z, away from us
    normals = vertex_normals(vertices, faces)
    with Renderer([homework_part(faces, vertices)], (64, 48), "osmesa") as renderer:
        assert not renderer.culls_back_faces
        renderer.set_camera(look_at(np.array([0.0, 0, 4]), np.zeros(3)))
        image = renderer.render([PosedPart(vertices, faces, normals)])
    assert (image.min(axis=2) < 250).mean() > 0.1


def test_culling_changes_no_pixel_of_a_closed_mesh():
    model = load_model("capsule")
    rotations = model.key_poses[1]
    culled = still(model, rotations, GOLDEN_SIZE, "osmesa")
    # The same mesh with one face removed is open, so it is drawn double-sided; that face
    # is at the bottom pole, hidden from the camera.
    opened = with_mesh(model, faces=mesh(model).faces[1:])
    both_sides = still(opened, rotations, GOLDEN_SIZE, "osmesa")
    assert np.abs(culled.astype(int) - both_sides).max() <= 2


def test_unknown_backend_and_switching_are_errors():
    with pytest.raises(SkinrenderError, match="unknown backend"):
        choose_backend("vulkan")
    current = choose_backend("auto")                     # the tests run on OSMesa
    import OpenGL.GL  # noqa: F401  (OpenGL is now bound to that backend)

    other = "egl" if current == "osmesa" else "osmesa"
    with pytest.raises(SkinrenderError, match="cannot switch"):
        choose_backend(other)


def test_inward_wound_closed_meshes_are_drawn_from_both_sides():
    model = load_model("capsule")
    inward = mesh(model).faces[:, ::-1]
    assert not homework_part(inward, mesh(model).vertices).cull
    assert homework_part(mesh(model).faces, mesh(model).vertices).cull


def test_rendering_does_not_load_the_interactive_viewer(tmp_path):
    """pyrender's Viewer needs pyglet and X11: an offscreen render never imports them."""
    import subprocess
    import sys

    from .conftest import ROOT

    code = ("import sys\nfrom skinrender.cli import main\n"
            "try:\n    main(['pose', '--model', 'capsule', '--size', '32x24', '--backend', "
            f"'osmesa', {str(tmp_path / 'p.png')!r}], prog_name='skinrender')\n"
            "except SystemExit as e:\n    assert e.code == 0, e.code\n"
            "print('pyrender' in sys.modules, 'pyglet' in sys.modules)")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          cwd=ROOT, timeout=120)
    assert proc.stdout.split() == ["True", "False"], proc.stderr


def test_outward_winding_is_recognized_far_from_the_origin():
    """From the origin, a mesh 1e6 away sums triple products of 1e18 whose sign is noise;
    a wrong answer drew the ogre double-sided, and its shadow map from the wrong side."""
    part = mesh(load_model("capsule"))
    for shift in (0.0, 1e6, 1e9):
        assert encloses_volume(part.vertices + shift, part.faces)
        assert not encloses_volume(part.vertices + shift, part.faces[:, ::-1])


def test_opengl_imported_first_without_a_platform_is_one_line():
    """A script that imports OpenGL (or pyrender) before skinrender, with no
    PYOPENGL_PLATFORM, gets one error saying what to do, not a traceback."""
    import os
    import subprocess
    import sys

    env = {k: v for k, v in os.environ.items() if k != "PYOPENGL_PLATFORM"}
    script = ("import OpenGL.GL\nimport skinrender\nfrom skinrender.errors import "
              "SkinrenderError\ntry:\n    skinrender.render('capsule', size=(32, 24), "
              "frames=1).__next__()\nexcept SkinrenderError as e:\n    print('ERROR', e)\n")
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          env=env, timeout=120)
    assert "Traceback" not in proc.stderr, proc.stderr
    assert proc.stdout.startswith("ERROR OpenGL was imported in this process before "
                                  "skinrender chose its platform (PYOPENGL_PLATFORM is unset)")
    # A bare `import OpenGL` (to set its flags) chooses no platform yet: skinrender does.
    bare = ("import OpenGL\nOpenGL.ERROR_CHECKING = False\nimport skinrender\nframe = next("
            "iter(skinrender.render('capsule', size=(32, 24), frames=1)))\n"
            "print(frame.image.shape)\n")
    proc = subprocess.run([sys.executable, "-c", bare], capture_output=True, text=True,
                          env=env, timeout=120)
    assert proc.returncode == 0 and proc.stdout.strip() == "(24, 32, 3)", proc.stderr
