"""skinrender's posing of glTF files against three.js's GLTFLoader, an independent
implementation that real users trust (scripts/threejs-pose.mjs, three pinned in
package.json, installed by ``make setup``; the tests skip without node or the package).

For every file of ../shared/corpus/gltf/ (when present), its Draco and meshopt versions
(glTF-Transform's, tests/compressed.py: decoded by three.js's own DRACOLoader and meshopt
decoder, see scripts/threejs-pose.mjs, so that skinrender's decoding is compared vertex
by vertex, in the decoder's order), and the scenes built in code
(tests/gltf_scenes.py's rig: a skinned node with its own transform, joints under a
transformed non-joint root, a joint outside the scene, STEP and CUBICSPLINE channels;
tests/test_gltf_features.py's morph targets: mesh and node default weights and an
animated weights channel; and eight influences with weight sums of 0.6, 1 and 1.7),
three.js and skinrender must draw the same primitives, report the same clips, and put
every vertex in the same world-space place in the bind pose and at times of every clip
before its first key, at keys, between keys and after its last key.

Tolerance: 1e-5 of the model's size (the largest extent of its bind pose). The data are
float32 (relative steps of 6e-8) and three.js rounds interpolated values and renormalized
skin weights to float32 again, so after chains of up to 24 joints the two agree to
2.4e-7 of the size at worst (Fox; CesiumMan 8e-8, the scenes built here 4e-8). 1e-5
leaves a fortyfold margin and is still a hundred times finer than one pixel of an
800-pixel frame, where every real mistake (a wrong joint, transform order, interpolation
or weight) shows: such mistakes move vertices by 1e-2 of the size and more.

Where three.js departs from glTF 2.0
(https://registry.khronos.org/glTF/specs/2.0/glTF-2.0.html), three.js gets a file on
which the two readings coincide, or the vertices it cannot get right are left out:

- Joints outside the scene. three.js (r187) neither animates nor places them: their
  world matrices stay identity (PropertyBinding finds no node for their tracks). The
  specification makes such files invalid (3.7.3.2: "When a skin is referenced by a node
  within a scene, the common root MUST belong to the same scene"; the validator's
  NODE_SKIN_NO_SCENE, SKIN_NO_COMMON_ROOT), and skinrender poses every node of the file.
  three.js is given the file with the joints' roots added to the scene
  (--add-joint-roots): the corpus's SimpleSkin.gltf and the rig's second skin.
- Rotations that are not unit quaternions. Appendix C: "values of the animated property
  are unit quaternions"; the validator accepts lengths within 0.00769 of 1 (SimpleSkin's
  keys are off by 2.3e-4). skinrender normalizes them as it loads; three.js composes
  s^2 R + (1 - s^2) I from a quaternion of length s (Matrix4.compose assumes unit
  length), which shears by up to 2 |1 - s^2|. three.js is given normalized rotations
  (--unit-rotations).
- JOINTS_1/WEIGHTS_1. three.js skins with the first set of four only, which the
  specification allows (3.7.3.3: "Client implementations MAY support only a single set of
  up to four weights and joints"); skinrender uses every set. Vertices with weight in a
  second set are not compared.

Known to agree, so tested: the skinned node's own transform is ignored (GLTFLoader.loadNode
binds with an identity bind matrix, see https://github.com/mrdoob/three.js/issues/13897,
as the specification says: "the transform of the skinned mesh node MUST be ignored"); skin
weights that do not sum to 1 are renormalized (SkinnedMesh.normalizeSkinWeights).
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from skinrender.loading import load_model

from .conftest import CORPUS, ROOT
from .gltf_scenes import add_channel, add_mesh, quat_xyzw, rig_scene, spec_world, strip, write
from .test_gltf_features import chain_scene, morph_scene
from .test_gltf_scene import posed_parts

THREE_SCRIPT = ROOT / "scripts" / "threejs-pose.mjs"
THREE_PACKAGE = ROOT / "node_modules" / "three" / "package.json"
CORPUS_GLTF = CORPUS / "gltf"
TOLERANCE = 1e-5          # of the model's size; see the module docstring


def threejs_poses(path: Path, times: dict[int, list[float]]) -> dict:
    """three.js's clips, drawn parts and world-space vertices (bind pose, then each clip
    at its ``times``) for the file at ``path``: one node process."""
    node = shutil.which("node")
    if node is None:
        pytest.skip("node is not installed: three.js cannot run")
    if not THREE_PACKAGE.exists():
        pytest.skip("node_modules/three is missing: run make setup (needs npm)")
    requests = [f"{c}:{','.join(repr(t) for t in ts)}" for c, ts in times.items()]
    result = subprocess.run([node, str(THREE_SCRIPT), "--add-joint-roots", "--unit-rotations",
                             str(path), *requests], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout)


def sample_times(clip) -> list[float]:
    """Times that cover a clip: before 0, between 0 and a late first key, up to four of its
    keys, a point between each of those and the next key (not the midpoint, so that a
    mirrored interpolation shows), and after the last key."""
    keys = np.unique(np.concatenate([c.times for c in clip.channels]))
    times = [-0.5]
    if keys[0] > 0:
        times.append(float(keys[0]) / 2)
    chosen = np.unique(np.linspace(0, len(keys) - 1, min(4, len(keys))).round().astype(int))
    for i in chosen:
        times.append(float(keys[i]))
        if i + 1 < len(keys):
            times.append(float(keys[i] + 0.3 * (keys[i + 1] - keys[i])))
    times.append(float(keys[-1]) + 0.5)
    return times


def primitive_index(part) -> int:
    return int(re.fullmatch(r"/meshes/\d+/primitives/(\d+)", part.source)[1])


def compared_rows(part) -> np.ndarray:
    """(V,) True where three.js can pose the vertex: no weight beyond the first four."""
    if part.weights is None or part.weights.shape[1] <= 4:
        return np.ones(len(part.vertices), dtype=bool)
    return ~(part.weights[:, 4:] > 0).any(axis=1)


# --- the scenes built in code -------------------------------------------------------------

def rig_file(folder: Path) -> Path:
    return write(rig_scene()[0], folder)


# Each vertex's weight sum: the first six use the first set of four alone, the rest all eight.
WEIGHT_SUMS = (1.7, 1.7, 0.6, 0.6, 1.0, 1.0, 1.0, 1.0, 1.0, 1.7)
FIRST_SET_ONLY = 6


def influences_file(folder: Path) -> Path:
    """A chain of eight joints skinning a ribbon of ten vertices, weighted as WEIGHT_SUMS
    says (both readers renormalize); a clip curls the chain."""
    b, nodes = chain_scene()
    bind = spec_world(nodes)
    inverse = np.array([np.linalg.inv(m) for m in bind])
    b.json["skins"] = [{"joints": list(range(8)),
                        "inverseBindMatrices": b.add_accessor(inverse.astype(np.float32))}]
    vertices, faces, _ = strip(rows=5, height=7.0)
    vertices = vertices[:, [1, 0, 2]]                       # along x, like the chain
    rows = len(vertices)
    rng = np.random.default_rng(7)
    joints = (np.arange(rows)[:, None] + np.arange(8)) % 8  # every row a different order
    weights = rng.uniform(0.1, 1.0, (rows, 8))
    weights[:FIRST_SET_ONLY, 4:] = 0
    weights *= (np.array(WEIGHT_SUMS) / weights.sum(axis=1))[:, None]
    add_mesh(b, vertices, faces, None, joints, weights)
    nodes.append({"name": "ribbon", "mesh": 0, "skin": 0})
    clip = {"name": "curl"}
    for k in range(8):
        add_channel(b, clip, k, "rotation", [0.0, 0.5, 1.0],
                    [quat_xyzw([0, 0, 1], 10), quat_xyzw([0, 0, 1], 10 + 5 * k),
                     quat_xyzw([0, 1, 1], 20 + 3 * k)])
    b.json["animations"] = [clip]
    return write(b, folder)


# name -> (writer, the roots --add-joint-roots must add)
BUILT = {"rig": (rig_file, [8]), "morph": (morph_scene, []), "influences": (influences_file, [])}


def corpus_params():
    files = sorted([*CORPUS_GLTF.glob("*.glb"), *CORPUS_GLTF.glob("*.gltf"),
                    *CORPUS_GLTF.glob("*/*.gltf")])
    if not files:
        return [pytest.param(None, id="corpus", marks=pytest.mark.skip(
            reason="../shared/corpus/gltf is not here"))]
    return [pytest.param(("corpus", f), id=f.name) for f in files] + [
        pytest.param(("compressed", (f, variant)), id=f"{f.name}-{variant}",
                     marks=pytest.mark.slow)         # each its own three.js run: 1 s
        for f in files for variant in ("draco", "meshopt")
    ] + [pytest.param(("compressed", (f, "meshopt-khr")), id=f"{f.name}-meshopt-khr",
                      marks=pytest.mark.slow)        # three.js reads KHR's version 1 too
         for f in files if f.name in ("CesiumMan.glb", "Fox.glb")]


@dataclass
class Case:
    name: str
    model: object
    size: float                   # the bind pose's largest extent
    times: dict[int, list[float]]
    three: dict
    roots: list[int] | None       # the joint roots three.js must be given, when known


@pytest.fixture(scope="module", params=[pytest.param(("built", name), id=name) for name in BUILT]
                + corpus_params())
def case(request, tmp_path_factory) -> Case:
    kind, what = request.param
    roots = None
    if kind == "built":
        writer, roots = BUILT[what]
        path = writer(tmp_path_factory.mktemp(what))
        name = f"the {what} scene"
    elif kind == "compressed":
        source, variant = what
        path = request.getfixturevalue("compressed").get(source, variant)
        name = f"{source.name} ({variant})"
    else:
        path, name = what, what.name
    model = load_model(path)
    size = float(np.ptp(np.concatenate(posed_parts(model)), axis=0).max())
    times = {c: sample_times(clip) for c, clip in enumerate(model.clips)}
    return Case(name, model, size, times, threejs_poses(path, times), roots)


# --- the tests ----------------------------------------------------------------------------

def test_three_draws_the_same_primitives(case):
    ours = [(p.node, primitive_index(p), len(p.vertices), p.skin is not None)
            for p in case.model.parts]
    theirs = [(p["node"], p["primitive"], p["count"], p["skinned"]) for p in case.three["parts"]]
    assert ours == theirs
    if case.roots is not None:
        assert case.three["added_roots"] == case.roots


def test_clips_have_three_names_and_durations(case):
    """Names as the file gives them (three.js calls an unnamed one animation_<i>); the
    duration is the last key of any channel."""
    ours = [(c.name or f"animation_{i}", c.duration) for i, c in enumerate(case.model.clips)]
    assert ours == [(c["name"], c["duration"]) for c in case.three["clips"]]


def assert_same_places(case, ours, theirs, when: str) -> None:
    tolerance = TOLERANCE * case.size
    for part, mine, other in zip(case.model.parts, ours, theirs):
        rows = compared_rows(part)
        other = np.reshape(other, (-1, 3))
        error = np.abs(mine[rows] - other[rows]).max(initial=0.0)
        assert error <= tolerance, (f"{case.name}, {when}: {part.source} (node "
                                    f"{part.node}) is {error:.3g} from three.js's "
                                    f"(tolerance {tolerance:.3g})")


def test_bind_pose_is_three_js(case):
    assert_same_places(case, posed_parts(case.model), case.three["rest"], "bind pose")


def test_every_clip_poses_as_three_js(case):
    posed = case.three["poses"]
    assert [(p["clip"], p["time"]) for p in posed] == \
        [(c, t) for c, ts in case.times.items() for t in ts]
    for pose in posed:
        clip = case.model.clips[pose["clip"]]
        assert_same_places(case, posed_parts(case.model, clip, pose["time"]), pose["parts"],
                           f"clip {pose['clip']} ({clip.name!r}) at {pose['time']:g} s")


def test_the_influence_scene_compares_renormalized_vertices(tmp_path):
    """The vertices three.js can pose include weight sums of 0.6 and 1.7, and only the
    rows with a second set of weights are left out."""
    model = load_model(influences_file(tmp_path))
    part = model.parts[0]
    assert part.weights.shape[1] == 8 and len(part.vertices) == len(WEIGHT_SUMS)
    rows = compared_rows(part)
    assert rows.tolist() == [True] * FIRST_SET_ONLY + [False] * (len(WEIGHT_SUMS) - FIRST_SET_ONLY)
    assert {WEIGHT_SUMS[i] for i in np.flatnonzero(rows)} == {0.6, 1.0, 1.7}
    off = sum(abs(s - 1) > 1e-3 for s in WEIGHT_SUMS)
    assert model.notices[0].startswith(f"{off} vertices had skin weights that do not sum to 1")
