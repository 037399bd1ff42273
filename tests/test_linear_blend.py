"""LinearBlend (both its dense-BLAS and sparse-gather paths) against libigl's LBS matrix."""

from __future__ import annotations

import numpy as np
import pytest

from skinrender.skinning import Influences, LinearBlend, normalize_rows

igl = pytest.importorskip("igl")


def random_rig(vertices=300, joints=12, influences=4, seed=0):
    rng = np.random.default_rng(seed)
    rest = rng.normal(size=(vertices, 3))
    normals = normalize_rows(rng.normal(size=(vertices, 3)))
    normals[5] = 0.0                                  # a vertex no face uses
    weights = np.zeros((vertices, joints))
    picked = np.argsort(rng.random((vertices, joints)), axis=1)[:, :influences]
    np.put_along_axis(weights, picked, rng.random((vertices, influences)) + 0.05, axis=1)
    weights /= weights.sum(axis=1, keepdims=True)
    transforms = rng.normal(size=(joints, 3, 4))
    return rest, normals, weights, transforms


@pytest.mark.parametrize("dense", [True, False], ids=["dense", "sparse"])
def test_matches_libigl(dense):
    rest, normals, weights, transforms = random_rig()
    blend = LinearBlend(rest, normals, Influences.from_dense(weights), len(transforms))
    if not dense:
        blend.dense_weights = None
    posed, turned = blend(transforms)
    # libigl: M = lbs_matrix(V, W) is (V, 4J); T stacks each joint's (3, 4) transposed.
    m = igl.lbs_matrix(rest, weights)
    t = np.concatenate([a.T for a in transforms])
    np.testing.assert_allclose(posed, m @ t, rtol=0, atol=1e-12)
    # Normals: the blended linear part applied to the rest normal, renormalized.
    linear = np.einsum("vj,jab->vab", weights, transforms[:, :, :3])
    expected = normalize_rows(np.einsum("vab,vb->va", linear, normals))
    np.testing.assert_allclose(turned, expected, rtol=0, atol=1e-12)
    assert np.all(turned[5] == 0.0)


def test_dense_path_chosen_for_small_skeletons():
    rest, normals, weights, transforms = random_rig(joints=12, influences=4)
    assert LinearBlend(rest, normals, Influences.from_dense(weights), 12).dense_weights is not None
    rest, normals, weights, transforms = random_rig(joints=80, influences=1)
    assert LinearBlend(rest, normals, Influences.from_dense(weights), 80).dense_weights is None
