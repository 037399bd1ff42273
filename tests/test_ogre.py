"""The bundled ogre: its surface, rig, weights and poses, checked from the committed files."""

from __future__ import annotations

import numpy as np
import pytest

from skinrender.animation import blend_pose, pose_rotations
from skinrender.loading import load_model
from .helpers import Skinner, dense_weights, mesh, still

from .conftest import GOLDEN_SIZE

SIDE_JOINTS = ["ear", "clavicle", "shoulder", "elbow", "wrist", "fingers", "thumb",
               "hip", "knee", "ankle", "toes"]
CENTRE_JOINTS = ["root", "pelvis", "spine1", "spine2", "neck", "head", "jaw", "belly"]
ARM = ["clavicle", "shoulder", "elbow", "wrist", "fingers", "thumb"]
LEG = ["hip", "knee", "ankle", "toes"]


@pytest.fixture(scope="module")
def ogre():
    return load_model("ogre")


@pytest.fixture(scope="module")
def names(ogre):
    return list(ogre.joint_names)


def columns(names, *joints):
    return [names.index(j) for j in joints]


def twin(name: str) -> str:
    swap = {"_l": "_r", "_r": "_l"}
    return name[:-2] + swap[name[-2:]] if name[-2:] in swap else name


def posed(ogre, rotations):
    return Skinner(ogre).skin(rotations)[0]


# --- surface --------------------------------------------------------------------------

def test_surface_is_one_closed_manifold_outward_sphere(ogre):
    import trimesh
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    surface = trimesh.Trimesh(mesh(ogre).vertices, mesh(ogre).faces, process=False)
    assert surface.is_watertight and surface.is_winding_consistent
    assert surface.volume > 0.3                      # outward: positive signed volume
    edges = surface.edges_unique
    graph = coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])),
                       shape=(len(mesh(ogre).vertices),) * 2)
    assert connected_components(graph, directed=False)[0] == 1
    # Connected, closed, every edge twice: V - E + F = 2 means no handles or pinches.
    assert len(mesh(ogre).vertices) - len(edges) + len(mesh(ogre).faces) == 2
    assert surface.area_faces.min() > 1e-8           # no degenerate triangles
    assert np.unique(mesh(ogre).faces).size == len(mesh(ogre).vertices)


def test_size_and_stance(ogre):
    v = mesh(ogre).vertices
    assert 10_000 <= len(v) <= 30_000
    assert abs(v[:, 1].min()) < 0.005             # the feet stand on y = 0
    assert 1.9 < v[:, 1].max() < 2.1
    # Long arms: the knuckles hang at or below the knees.
    rest = Skinner(ogre).joint_positions(ogre.key_poses[0])
    names = list(ogre.joint_names)
    knee = rest[names.index("knee_l"), 1]
    hand = v[(v[:, 0] > 0.55) & (v[:, 1] < 0.8)]
    assert hand[:, 1].min() < knee


def test_joints_lie_inside_the_body(ogre):
    import igl

    rest = Skinner(ogre).joint_positions(ogre.key_poses[0])
    winding = igl.winding_number(mesh(ogre).vertices, mesh(ogre).faces, rest)
    assert np.all(winding > 0.5)


def front_most(v: np.ndarray, x: tuple, y: tuple) -> float:
    """Largest z of the face-side vertices (z > 0.2) with x and y in the given ranges."""
    inside = (v[:, 0] > x[0]) & (v[:, 0] < x[1]) & (v[:, 1] > y[0]) & (v[:, 1] < y[1])
    return float(v[inside & (v[:, 2] > 0.2), 2].max())


@pytest.mark.parametrize("side", [1.0, -1.0])
def test_eyes_sit_in_sockets_under_the_brow(ogre, side):
    v = mesh(ogre).vertices * np.array([side, 1.0, 1.0])
    column = (0.095, 0.115)                        # straight through an eye
    eye = front_most(v, column, (1.70, 1.72))
    socket = front_most(v, column, (1.745, 1.765))  # between the eye and the brow
    brow = front_most(v, column, (1.78, 1.80))
    assert socket < eye - 0.01 and socket < brow - 0.01
    assert brow > eye - 0.005                      # the brow overhangs the eye


def test_tusks_jut_up_from_the_jaw(names, ogre):
    v = mesh(ogre).vertices
    dominant = np.array(names)[dense_weights(ogre).argmax(axis=1)]
    for side in (1.0, -1.0):
        tip = (side * v[:, 0] > 0.15) & (v[:, 1] > 1.68) & (v[:, 2] > 0.5)
        assert tip.sum() > 5                        # up in front of the upper lip ...
        assert set(dominant[tip]) == {"jaw"}        # ... and carried by the jaw


@pytest.mark.parametrize("side", "lr")
def test_hands_have_three_free_fingers(names, ogre, side):
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    v, f = mesh(ogre).vertices, mesh(ogre).faces
    x = v[:, 0] if side == "l" else -v[:, 0]
    below_palm = f[np.all((x[f] > 0.5) & (v[f, 1] < 0.38), axis=1)]
    used, corners = np.unique(below_palm, return_inverse=True)
    corners = corners.reshape(-1, 3)
    edges = np.concatenate([corners[:, [0, 1]], corners[:, [1, 2]]])
    graph = coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(len(used),) * 2)
    count, labels = connected_components(graph, directed=False)
    assert count == 3                               # three fingers, not a mitten
    assert np.bincount(labels).min() > 50
    dominant = np.array(names)[dense_weights(ogre)[used].argmax(axis=1)]
    assert set(dominant) == {f"fingers_{side}"}


# --- rig ------------------------------------------------------------------------------

def test_joint_names_and_mirror_pairs(names, ogre):
    assert len(names) == 30 and len(set(names)) == 30
    expected = set(CENTRE_JOINTS) | {f"{j}_{s}" for j in SIDE_JOINTS for s in "lr"}
    assert set(names) == expected
    for j, name in enumerate(names):
        parent = ogre.skeleton.parents[j]
        assert parent < j
        if parent >= 0:   # a left chain hangs off the left twin of its parent's twin
            assert names[ogre.skeleton.parents[names.index(twin(name))]] == twin(names[parent])


def test_rest_skeleton_is_symmetric(names, ogre):
    rest = Skinner(ogre).joint_positions(ogre.key_poses[0])
    mirrored = rest[[names.index(twin(n)) for n in names]] * np.array([-1.0, 1.0, 1.0])
    np.testing.assert_allclose(rest, mirrored, atol=1e-12)
    assert np.all(rest[columns(names, *[f"{j}_l" for j in SIDE_JOINTS]), 0] > 0)


# --- weights --------------------------------------------------------------------------

def test_weight_invariants(ogre):
    w = dense_weights(ogre)
    assert w.min() >= 0.0
    np.testing.assert_allclose(w.sum(axis=1), 1.0, atol=1e-9)
    assert (w > 0).sum(axis=1).max() <= 4


def test_arms_and_legs_never_share_a_vertex(names, ogre):
    arms = columns(names, *[f"{j}_{s}" for j in ARM[1:] for s in "lr"])
    legs = columns(names, *[f"{j}_{s}" for j in LEG for s in "lr"], "pelvis")
    on_arm = (dense_weights(ogre)[:, arms] > 0).any(axis=1)
    assert on_arm.sum() > 1000
    assert not (dense_weights(ogre)[on_arm][:, legs] > 0).any()


def test_sides_stay_apart(names, ogre):
    right = columns(names, *[n for n in names if n.endswith("_r")])
    left = columns(names, *[n for n in names if n.endswith("_l")])
    x = mesh(ogre).vertices[:, 0]
    assert not (dense_weights(ogre)[x > 0.2][:, right] > 0).any()
    assert not (dense_weights(ogre)[x < -0.2][:, left] > 0).any()


@pytest.mark.parametrize("side", "lr")
def test_each_region_is_dominated_by_its_own_joints(names, ogre, side):
    v = mesh(ogre).vertices
    own = v[:, 0] > 0 if side == "l" else v[:, 0] < 0
    dominant = np.array(names)[dense_weights(ogre).argmax(axis=1)]
    regions = {  # region of the surface -> the joints that may dominate it
        "hand": ((np.abs(v[:, 0]) > 0.55) & (v[:, 1] < 0.6),
                 {f"{j}_{side}" for j in ("wrist", "fingers", "thumb")}),
        "forearm": ((np.abs(v[:, 0]) > 0.5) & (v[:, 1] > 0.75) & (v[:, 1] < 1.0),
                    {f"elbow_{side}", f"shoulder_{side}"}),
        "shin": ((np.abs(v[:, 0]) < 0.45) & (v[:, 1] > 0.2) & (v[:, 1] < 0.38),
                 {f"knee_{side}", f"ankle_{side}"}),
        "foot": (v[:, 1] < 0.12, {f"ankle_{side}", f"toes_{side}"}),
        "face": ((v[:, 1] > 1.62) & (v[:, 2] > 0.3), {"head", "jaw"}),
        "belly": ((np.abs(v[:, 0]) < 0.2) & (v[:, 1] > 0.85) & (v[:, 1] < 1.15)
                  & (v[:, 2] > 0.3), {"belly"}),
    }
    for region, (where, joints) in regions.items():
        chosen = set(dominant[where & own])
        assert chosen, region
        assert chosen <= joints, f"{region}: dominated by {sorted(chosen - joints)}"


# --- poses ----------------------------------------------------------------------------

def test_rest_pose_is_identity(ogre):
    np.testing.assert_array_equal(ogre.key_poses[0], np.tile([1.0, 0, 0, 0], (30, 1)))
    assert ogre.pose_count == 3


def test_pose3_is_the_mirror_of_pose2(names, ogre):
    swapped = ogre.key_poses[1][[names.index(twin(n)) for n in names]]
    np.testing.assert_allclose(ogre.key_poses[2], swapped * np.array([1.0, 1.0, -1.0, -1.0]),
                               atol=1e-12)
    assert not np.allclose(ogre.key_poses[2], ogre.key_poses[1])


def flexion(world: np.ndarray, names, a: str, b: str, c: str) -> float:
    """Signed bend at b of the chain a-b-c about +x (positive: c swings towards -z)."""
    p = world[..., :3, 3]
    upper, lower = p[names.index(b)] - p[names.index(a)], p[names.index(c)] - p[names.index(b)]
    return float(np.cross(upper, lower)[0])


@pytest.mark.parametrize("t", [1.0, 0.5, -0.5, -1.0])
def test_knees_and_elbows_bend_only_the_natural_way(names, ogre, t):
    world = Skinner(ogre).world(blend_pose(ogre.key_poses, t))
    for s in "lr":
        # The rest limbs are not quite straight, so compare with the rest bend.
        rest = Skinner(ogre).world(ogre.key_poses[0])
        knee = flexion(world, names, f"hip_{s}", f"knee_{s}", f"ankle_{s}") \
            - flexion(rest, names, f"hip_{s}", f"knee_{s}", f"ankle_{s}")
        elbow = flexion(world, names, f"shoulder_{s}", f"elbow_{s}", f"wrist_{s}") \
            - flexion(rest, names, f"shoulder_{s}", f"elbow_{s}", f"wrist_{s}")
        assert knee >= 0, f"knee_{s} bends forward at t = {t}"
        assert elbow <= 0, f"elbow_{s} bends backward at t = {t}"


def test_mid_stride(names, ogre):
    rig = Skinner(ogre)
    rest = rig.joint_positions(ogre.key_poses[0])
    for pose, front, back in ((1, "l", "r"), (2, "r", "l")):
        p = rig.joint_positions(ogre.key_poses[pose])
        z = lambda j: p[names.index(j), 2]  # noqa: E731
        assert z(f"ankle_{front}") - z(f"ankle_{back}") > 0.3      # legs stride
        assert z(f"wrist_{back}") - z(f"wrist_{front}") > 0.3      # arms swing against them
        assert p[names.index(f"ankle_{back}"), 1] > rest[names.index(f"ankle_{back}"), 1] + 0.05
        chin = rig.world(ogre.key_poses[pose])[names.index("jaw")]
        assert chin[1, 2] < -0.2                                    # the jaw hangs open
        spine = rig.world(ogre.key_poses[pose])[names.index("spine2"), :3, :3]
        assert abs(spine[0, 2]) > 0.05                              # the torso twists


@pytest.mark.parametrize("t", [1.0, 0.5, -0.5, -1.0])
def test_skin_bends_without_tears_flips_or_collapse(ogre, t):
    import trimesh

    rotations = blend_pose(ogre.key_poses, t)
    v = posed(ogre, rotations)
    rest = trimesh.Trimesh(mesh(ogre).vertices, mesh(ogre).faces, process=False)
    bent = trimesh.Trimesh(v, mesh(ogre).faces, process=False)
    edges = rest.edges_unique
    stretch = np.linalg.norm(v[edges[:, 0]] - v[edges[:, 1]], axis=1) / rest.edges_unique_length
    # Creases (under the belly, say) stretch most; nothing tears or spikes.
    assert stretch.max() < 2.5 and stretch.min() > 0.2
    assert np.percentile(stretch, 99.9) < 1.8 and np.percentile(stretch, 0.1) > 0.55
    # A face's normal follows the rotation of the joint that dominates its first corner.
    world = Skinner(ogre).world(rotations)[:, :3, :3]
    dominant = dense_weights(ogre).argmax(axis=1)[mesh(ogre).faces[:, 0]]
    expected = np.einsum("fij,fj->fi", world[dominant], rest.face_normals)
    flipped = np.einsum("fi,fi->f", expected, bent.face_normals) < 0
    assert not flipped.any(), \
        f"{flipped.sum()} faces flip, around {rest.triangles_center[flipped].mean(axis=0)}"
    assert abs(bent.volume / rest.volume - 1) < 0.05                 # no collapsed volume


# --- goldens --------------------------------------------------------------------------

@pytest.mark.parametrize("name,pose,t", [("ogre_pose1", 1, None), ("ogre_pose2", 2, None),
                                         ("ogre_pose3", 3, None), ("ogre_t+0.5", None, 0.5),
                                         ("ogre_t-0.5", None, -0.5)])
def test_golden(ogre, golden, name, pose, t):
    """The homework's look, which --material grey keeps."""
    rotations = pose_rotations(ogre.key_poses, pose) if pose else blend_pose(ogre.key_poses, t)
    golden(name, still(ogre, rotations, size=GOLDEN_SIZE, backend="osmesa", material="grey"))
