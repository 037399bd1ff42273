"""Dual quaternion skinning: the math against rigid transforms and LBS, sign invariance,
the twisted capsule's cross-sections, and golden images of DQS poses."""

from __future__ import annotations

import numpy as np
import pytest

from .conftest import GOLDEN_SIZE
from skinrender.dual_quaternions import (blend_dual_quaternions, dual_quaternion_from_transform,
                                         dual_quaternion_skinning, dual_quaternion_to_transform)
from skinrender.loading import load_model
from .helpers import Skinner, mesh, still
from skinrender.quaternions import axis_angle_to_quaternion, normalize_quaternions, \
    quaternion_to_matrix
from skinrender.skinning import Influences, linear_blend_skinning, normalize_rows

RADIUS, LENGTH = 0.3, 2.0     # the capsule's cylinder: y = 0..LENGTH


def random_rigid(rng, count: int) -> np.ndarray:
    """(count, 3, 4) random rotations with random translations."""
    rotations = quaternion_to_matrix(normalize_quaternions(rng.normal(size=(count, 4))))
    return np.concatenate([rotations, rng.normal(size=(count, 3, 1))], axis=-1)


def random_influences(rng, vertices: int, joints: int, k: int) -> Influences:
    weights = rng.random((vertices, joints)) * (rng.random((vertices, joints)) < 0.6)
    weights[np.arange(vertices), rng.integers(0, joints, vertices)] += 0.1
    dense = np.zeros_like(weights)
    order = np.argsort(-weights, axis=1)[:, :k]
    np.put_along_axis(dense, order, np.take_along_axis(weights, order, axis=1), axis=1)
    return Influences.from_dense(dense / dense.sum(axis=1, keepdims=True))


def rigid_apply(transform: np.ndarray, points: np.ndarray) -> np.ndarray:
    return points @ transform[:, :3].T + transform[:, 3]


@pytest.fixture
def rng():
    return np.random.default_rng(4)


@pytest.fixture
def rest(rng):
    return rng.normal(size=(200, 3)), normalize_rows(rng.normal(size=(200, 3)))


def test_round_trip_of_rigid_transforms(rng):
    transforms = random_rigid(rng, 20)
    dq = dual_quaternion_from_transform(transforms)
    assert np.allclose(np.linalg.norm(dq[:, 0], axis=-1), 1)
    assert np.allclose(np.sum(dq[:, 0] * dq[:, 1], axis=-1), 0)   # a unit dual quaternion
    assert np.allclose(dual_quaternion_to_transform(dq), transforms)
    assert np.allclose(dual_quaternion_to_transform(-dq), transforms)


def test_identity_transforms_leave_the_mesh_alone(rng, rest):
    vertices, normals = rest
    transforms = np.tile(np.eye(4)[:3], (6, 1, 1))
    posed, posed_normals = dual_quaternion_skinning(vertices, normals, transforms,
                                                    random_influences(rng, 200, 6, 3))
    assert np.allclose(posed, vertices)
    assert np.allclose(posed_normals, normals)


def test_one_influence_per_vertex_equals_lbs(rng, rest):
    vertices, normals = rest
    transforms = random_rigid(rng, 7)
    joints = rng.integers(0, 7, (200, 1))
    influences = Influences(joints=joints, weights=np.ones((200, 1)))
    dqs = dual_quaternion_skinning(vertices, normals, transforms, influences)
    lbs = linear_blend_skinning(vertices, normals, transforms, influences)
    assert np.allclose(dqs[0], lbs[0])
    assert np.allclose(dqs[1], lbs[1])
    own = transforms[joints[:, 0]]
    assert np.allclose(dqs[0], np.einsum("vij,vj->vi", own[:, :, :3], vertices) + own[:, :, 3])


def test_one_rigid_transform_for_all_joints_is_that_transform(rng, rest):
    vertices, normals = rest
    transform = random_rigid(rng, 1)[0]
    influences = random_influences(rng, 200, 5, 4)
    assert influences.weights.shape[1] > 1
    posed, posed_normals = dual_quaternion_skinning(vertices, normals,
                                                    np.tile(transform, (5, 1, 1)), influences)
    assert np.allclose(posed, rigid_apply(transform, vertices))
    assert np.allclose(posed_normals, normals @ transform[:, :3].T)


def test_pure_translations_blend_linearly(rng, rest):
    vertices, normals = rest
    transforms = np.tile(np.eye(4)[:3], (5, 1, 1))
    transforms[:, :, 3] = rng.normal(size=(5, 3))
    influences = random_influences(rng, 200, 5, 3)
    posed, posed_normals = dual_quaternion_skinning(vertices, normals, transforms, influences)
    expected = vertices + np.einsum("vk,vkc->vc", influences.weights,
                                    transforms[influences.joints][:, :, :, 3])
    assert np.allclose(posed, expected)
    assert np.allclose(posed_normals, normals)


def test_normals_rotate_with_the_joint():
    quarter_turn = quaternion_to_matrix(axis_angle_to_quaternion([0, 0, 1], np.pi / 2))
    transforms = np.concatenate([quarter_turn, [[5.0], [0.0], [0.0]]], axis=-1)[None]
    influences = Influences(joints=np.zeros((2, 1), int), weights=np.ones((2, 1)))
    normals = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    _, posed_normals = dual_quaternion_skinning(np.zeros((2, 3)), normals, transforms,
                                                influences)
    assert np.allclose(posed_normals, [[0, 1, 0], [0, 0, 1]])


def test_flipping_any_input_quaternion_changes_nothing(rng, rest):
    transforms = random_rigid(rng, 6)
    influences = random_influences(rng, 200, 6, 4)
    dq = dual_quaternion_from_transform(transforms)
    expected = dual_quaternion_to_transform(blend_dual_quaternions(dq, influences))
    for _ in range(5):
        signs = np.where(rng.random(6) < 0.5, -1.0, 1.0)
        flipped = blend_dual_quaternions(dq * signs[:, None, None], influences)
        assert np.allclose(dual_quaternion_to_transform(flipped), expected)


def test_blends_the_short_way_whatever_the_signs():
    """+170° and -170° about z, half each, is 180°; without the hemisphere step the stored
    quaternions (w >= 0) would average to no rotation at all."""
    turns = quaternion_to_matrix(axis_angle_to_quaternion([[0, 0, 1]] * 2,
                                                          np.radians([170.0, -170.0])))
    transforms = np.concatenate([turns, np.zeros((2, 3, 1))], axis=-1)
    influences = Influences(joints=np.array([[0, 1]]), weights=np.array([[0.5, 0.5]]))
    posed, _ = dual_quaternion_skinning(np.array([[1.0, 0.0, 0.0]]), np.array([[1.0, 0, 0]]),
                                        transforms, influences)
    assert np.allclose(posed, [[-1.0, 0.0, 0.0]])


def test_skinner_ignores_the_sign_of_local_rotations():
    model = load_model("capsule")
    skinner = Skinner(model, "dqs")
    signs = np.array([1.0, -1.0, 1.0, -1.0])[:, None]
    expected = skinner.skin(model.key_poses[3])
    flipped = skinner.skin(model.key_poses[3] * signs)
    assert np.allclose(flipped[0], expected[0]) and np.allclose(flipped[1], expected[1])
    assert np.allclose(skinner.skin(model.key_poses[0])[0], mesh(model).vertices)


def cross_section_ratios(model, posed: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per ring of cylinder vertices (fixed rest height): min and max distance from the
    ring's posed centroid, over the rest radius. Returns two (rings,) arrays."""
    rest = mesh(model).vertices
    on_cylinder = np.isclose(np.hypot(rest[:, 0], rest[:, 2]), RADIUS) & \
        (rest[:, 1] > -1e-9) & (rest[:, 1] < LENGTH + 1e-9)
    index = np.flatnonzero(on_cylinder)
    heights, ring = np.unique(np.round(rest[index, 1], 9), return_inverse=True)
    assert len(heights) > 40 and np.all(np.bincount(ring) == np.bincount(ring)[0])
    points = posed[index[np.argsort(ring, kind="stable")]].reshape(len(heights), -1, 3)
    distance = np.linalg.norm(points - points.mean(axis=1, keepdims=True), axis=-1) / RADIUS
    return distance.min(axis=1), distance.max(axis=1)


def test_twisted_capsule_pinches_with_lbs_but_not_with_dqs():
    model = load_model("capsule")
    twist = model.key_poses[3]
    lbs_min, _ = cross_section_ratios(model, Skinner(model, "lbs").skin(twist)[0])
    dqs_min, dqs_max = cross_section_ratios(model, Skinner(model, "dqs").skin(twist)[0])
    assert lbs_min.min() < 0.9           # the candy wrapper: measured 0.866 (cos 30°)
    assert dqs_min.min() > 0.98 and dqs_max.max() < 1.02


def test_twisted_capsule_normals_stay_radial_with_dqs():
    model = load_model("capsule")
    posed, normals = Skinner(model, "dqs").skin(model.key_poses[3])
    rest = mesh(model).vertices
    ring = np.isclose(np.hypot(rest[:, 0], rest[:, 2]), RADIUS) & np.isclose(rest[:, 1], 1.0)
    radial = posed[ring] - posed[ring].mean(axis=0)
    assert np.allclose(normals[ring], radial / np.linalg.norm(radial, axis=1, keepdims=True),
                       atol=1e-6)


@pytest.mark.parametrize("pose, method", [(4, "lbs"), (4, "dqs"), (2, "dqs")])
def test_golden_capsule_poses(golden, pose, method):
    model = load_model("capsule")
    image = still(model, model.key_poses[pose - 1], GOLDEN_SIZE, backend="osmesa",
                         method=method)
    golden(f"capsule_pose{pose}_{method}", image)


@pytest.mark.parametrize("joints, k", [(6, 3), (80, 2)], ids=["dense", "sparse"])
def test_fast_dqs_matches_the_matrix_route(joints, k):
    """Rotating by the blended quaternions directly (both blend paths) equals building each
    vertex's rigid matrix from its blended dual quaternion and applying that."""
    from skinrender.dual_quaternions import DualQuaternionBlend
    from skinrender.skinning import apply_vertex_transforms

    rng = np.random.default_rng(5)
    rotations = quaternion_to_matrix(normalize_quaternions(rng.normal(size=(joints, 4))))
    transforms = np.concatenate([rotations, rng.normal(size=(joints, 3, 1))], axis=2)
    weights = np.zeros((300, joints))
    for v in range(300):
        weights[v, rng.choice(joints, k, replace=False)] = rng.random(k) + 0.05
    influences = Influences.from_dense(weights / weights.sum(axis=1, keepdims=True))
    vertices = rng.normal(size=(300, 3))
    normals = normalize_rows(rng.normal(size=(300, 3)))
    blend = DualQuaternionBlend(vertices, normals, influences, joints)
    assert (blend.dense_weights is None) == (joints == 80)
    posed, posed_normals = blend(transforms)
    matrices = dual_quaternion_to_transform(
        blend_dual_quaternions(dual_quaternion_from_transform(transforms), influences))
    expected, expected_normals = apply_vertex_transforms(matrices, vertices, normals)
    np.testing.assert_allclose(posed, expected, atol=1e-10)
    np.testing.assert_allclose(posed_normals, expected_normals, atol=1e-10)
