"""Quaternions, forward kinematics, linear blend skinning and the walk."""

from __future__ import annotations

import numpy as np
import pytest

from skinrender.animation import blend_pose, pose_rotations, walk_parameters
from skinrender.errors import SkinrenderError
from skinrender.quaternions import (axis_angle_to_quaternion, matrix_to_quaternion,
                                    normalize_quaternions, quaternion_multiply,
                                    quaternion_to_matrix, slerp)
from skinrender.rig import forward_kinematics
from skinrender.skinning import Influences, linear_blend_skinning, vertex_normals

from .helpers import chain_transforms


def random_quaternions(rng, *shape):
    return normalize_quaternions(rng.normal(size=shape + (4,)))


def rotation_z(degrees):
    return axis_angle_to_quaternion([0, 0, 1], np.radians(degrees))


# --- quaternions ----------------------------------------------------------------------

def test_quaternion_matrix_round_trip_and_product():
    rng = np.random.default_rng(0)
    a, b = random_quaternions(rng, 20), random_quaternions(rng, 20)
    ma, mb = quaternion_to_matrix(a), quaternion_to_matrix(b)
    np.testing.assert_allclose(ma @ np.swapaxes(ma, -1, -2), np.broadcast_to(np.eye(3), ma.shape), atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(ma), 1.0)
    np.testing.assert_allclose(quaternion_to_matrix(quaternion_multiply(a, b)), ma @ mb, atol=1e-12)
    back = matrix_to_quaternion(ma)
    np.testing.assert_allclose(np.abs(np.sum(back * a, axis=-1)), 1.0, atol=1e-12)


def test_quaternion_order_is_w_x_y_z():
    # 90 degrees about z maps x to y.
    m = quaternion_to_matrix(np.array([np.cos(np.pi / 4), 0, 0, np.sin(np.pi / 4)]))
    np.testing.assert_allclose(m @ [1, 0, 0], [0, 1, 0], atol=1e-12)


def test_slerp_endpoints_midpoint_and_shorter_arc():
    a, b = rotation_z(0), rotation_z(120)
    np.testing.assert_allclose(slerp(a, b, 0.0), a, atol=1e-12)
    np.testing.assert_allclose(slerp(a, b, 1.0), b, atol=1e-12)
    np.testing.assert_allclose(slerp(a, b, 0.5), rotation_z(60), atol=1e-12)
    # -b is the same rotation; the shorter arc still goes through 60 degrees, not 240.
    mid = slerp(a, -b, 0.5)
    np.testing.assert_allclose(quaternion_to_matrix(mid), quaternion_to_matrix(rotation_z(60)), atol=1e-12)
    # Nearly equal quaternions do not divide by zero.
    assert np.all(np.isfinite(slerp(a, a, 0.3)))


def test_slerp_has_constant_angular_speed():
    a, b = rotation_z(10), rotation_z(100)
    t = np.linspace(0, 1, 11)
    angles = 2 * np.degrees(np.arctan2(slerp(a, b, t)[:, 3], slerp(a, b, t)[:, 0]))
    np.testing.assert_allclose(angles, 10 + 90 * t, atol=1e-9)


# --- forward kinematics ---------------------------------------------------------------

def test_fk_two_joint_chain_by_hand():
    parents = np.array([-1, 0])
    offsets = np.array([[1.0, 2.0, 3.0], [0.0, 1.0, 0.0]])
    rotations = np.stack([rotation_z(90), rotation_z(90)])
    world = forward_kinematics(parents, offsets, rotations)
    # Root: at (1, 2, 3), rotated 90 degrees about z.
    np.testing.assert_allclose(world[0, :3, 3], [1, 2, 3], atol=1e-12)
    # Child: offset (0, 1, 0) turned by the root's 90 degrees to (-1, 0, 0).
    np.testing.assert_allclose(world[1, :3, 3], [0, 2, 3], atol=1e-12)
    # Its frame has turned 180 degrees: x -> -x.
    np.testing.assert_allclose(world[1, :3, :3] @ [1, 0, 0], [-1, 0, 0], atol=1e-12)


def test_fk_is_batched_and_skinning_transforms_are_identity_at_rest():
    rng = np.random.default_rng(1)
    parents = np.array([-1, 0, 1, 0, -1])
    offsets = rng.normal(size=(5, 3))
    rest = random_quaternions(rng, 5)
    frames = random_quaternions(rng, 3, 5)
    world = forward_kinematics(parents, offsets, frames)
    for k in range(3):
        np.testing.assert_allclose(world[k], forward_kinematics(parents, offsets, frames[k]))
    np.testing.assert_allclose(chain_transforms(parents, offsets, rest, rest),
                               np.tile(np.eye(4)[:3], (5, 1, 1)), atol=1e-12)


# --- skinning -------------------------------------------------------------------------

def loop_lbs(vertices, weights, transforms):
    """The textbook formula, one vertex at a time."""
    out = np.zeros_like(vertices)
    for v in range(len(vertices)):
        m = sum(weights[v, j] * transforms[j] for j in range(transforms.shape[0]))
        out[v] = m[:, :3] @ vertices[v] + m[:, 3]
    return out


def random_rig(rng, joints=6, vertices=200, influences=4):
    parents = np.array([-1] + [int(rng.integers(0, j)) for j in range(1, joints)])
    offsets = rng.normal(size=(joints, 3))
    weights = np.zeros((vertices, joints))
    for v in range(vertices):
        chosen = rng.choice(joints, size=min(influences, joints), replace=False)
        weights[v, chosen] = rng.random(len(chosen))
    weights /= weights.sum(axis=1, keepdims=True)
    return parents, offsets, weights, rng.normal(size=(vertices, 3))


@pytest.mark.parametrize("seed", range(3))
def test_lbs_matches_a_per_vertex_loop(seed):
    rng = np.random.default_rng(seed)
    parents, offsets, weights, vertices = random_rig(rng)
    transforms = chain_transforms(parents, offsets, random_quaternions(rng, len(parents)),
                                  random_quaternions(rng, len(parents)))
    posed, _ = linear_blend_skinning(vertices, np.zeros_like(vertices), transforms,
                                     Influences.from_dense(weights))
    np.testing.assert_allclose(posed, loop_lbs(vertices, weights, transforms), atol=1e-5)


def test_lbs_matches_libigl_lbs_matrix():
    igl = pytest.importorskip("igl")
    rng = np.random.default_rng(7)
    parents, offsets, weights, vertices = random_rig(rng, joints=5, vertices=100)
    transforms = chain_transforms(parents, offsets, np.tile([1.0, 0, 0, 0], (5, 1)),
                                  random_quaternions(rng, 5))
    M = igl.lbs_matrix(vertices, weights)                       # (V, 4J)
    T = np.concatenate([t.T for t in transforms])              # (4J, 3), libigl's stacking
    posed, _ = linear_blend_skinning(vertices, np.zeros_like(vertices), transforms,
                                     Influences.from_dense(weights))
    np.testing.assert_allclose(posed, M @ T, atol=1e-9)


def test_influences_keep_all_weights():
    rng = np.random.default_rng(3)
    _, _, weights, _ = random_rig(rng, joints=8, vertices=50, influences=3)
    influences = Influences.from_dense(weights)
    assert influences.joints.shape == (50, 3)
    assert np.all(np.diff(influences.weights, axis=1) <= 0)     # strongest first
    np.testing.assert_allclose(influences.to_dense(8), weights)


def test_normals_follow_the_pose():
    # A single joint turning 90 degrees about z turns every normal with it.
    vertices = np.array([[1.0, 0, 0], [0, 1, 0], [0, 0, 1]])
    normals = vertices.copy()
    transforms = chain_transforms(np.array([-1]), np.zeros((1, 3)), np.array([[1.0, 0, 0, 0]]),
                                  rotation_z(90)[None])
    posed, posed_normals = linear_blend_skinning(vertices, normals, transforms,
                                                 Influences.from_dense(np.ones((3, 1))))
    np.testing.assert_allclose(posed_normals, [[0, 1, 0], [-1, 0, 0], [0, 0, 1]], atol=1e-12)
    np.testing.assert_allclose(posed, posed_normals, atol=1e-12)


def test_vertex_normals_point_outward_on_a_tetrahedron():
    vertices = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [5, 5, 5]], float)
    faces = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    normals = vertex_normals(vertices, faces)
    centre = vertices[:4].mean(axis=0)
    assert np.all(np.sum(normals[:4] * (vertices[:4] - centre), axis=1) > 0)
    np.testing.assert_allclose(np.linalg.norm(normals[:4], axis=1), 1.0)
    np.testing.assert_array_equal(normals[4], 0.0)               # unreferenced vertex


# --- the walk -------------------------------------------------------------------------

def test_walk_parameters_loop_over_one_cycle():
    t = walk_parameters(8)
    np.testing.assert_allclose(t, np.sin(2 * np.pi * np.arange(8) / 8))
    np.testing.assert_allclose(walk_parameters(8, cycles=2), np.sin(4 * np.pi * np.arange(8) / 8))


def three_poses():
    rest = np.tile([1.0, 0, 0, 0], (2, 1))
    forward = np.stack([rotation_z(0), rotation_z(80)])
    backward = np.stack([rotation_z(0), rotation_z(-40)])
    return np.stack([rest, forward, backward])


def angle_of(q):
    return 2 * np.degrees(np.arctan2(q[..., 3], q[..., 0]))


def test_positive_t_goes_to_pose_2_and_negative_t_to_pose_3():
    poses = three_poses()
    np.testing.assert_allclose(angle_of(blend_pose(poses, 0.5)[1]), 40)
    np.testing.assert_allclose(angle_of(blend_pose(poses, -0.5)[1]), -20)
    np.testing.assert_allclose(blend_pose(poses, 0.0), poses[0])
    np.testing.assert_allclose(blend_pose(poses, 1.0), poses[1], atol=1e-12)
    np.testing.assert_allclose(blend_pose(poses, -1.0), poses[2], atol=1e-12)
    batch = blend_pose(poses, np.array([0.5, -0.5]))
    np.testing.assert_allclose(angle_of(batch[:, 1]), [40, -20])


def test_two_pose_models_use_the_absolute_value():
    poses = three_poses()[:2]
    np.testing.assert_allclose(blend_pose(poses, -0.5), blend_pose(poses, 0.5))


def test_pose_numbers_count_from_one():
    poses = three_poses()
    np.testing.assert_array_equal(pose_rotations(poses, 1), poses[0])
    np.testing.assert_array_equal(pose_rotations(poses, 3), poses[2])
    with pytest.raises(SkinrenderError, match="1..3"):
        pose_rotations(poses, 4)
    with pytest.raises(SkinrenderError, match="rest pose"):
        blend_pose(poses[:1], 0.5)
