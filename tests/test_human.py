"""--model human: Anny's body built by skinrender's numpy from the pinned wheel's data.

tests/fixtures/anny_reference.npz was made by the anny package itself
(scripts/make_human_fixtures.py, with torch): rest vertices, rest joints (bone heads),
cmu_mb weights and anthropometry of six bodies, in Anny's frame (z up, facing -y).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest
from click.testing import CliRunner

from skinrender.cli import main
from skinrender.people import anny
from skinrender.people.paths import data_file

from .conftest import CORPUS, ROOT
from .export_helpers import assert_valid

FIXTURE = ROOT / "tests" / "fixtures" / "anny_reference.npz"
RIGS = ("default", "default_no_toes", "game_engine", "cmu_mb", "mixamo")

pytestmark = pytest.mark.skipif(not data_file().is_dir(),
                                reason="the human data is not set up (make setup)")


def run(*args):
    return CliRunner().invoke(main, list(map(str, args)), prog_name="skinrender")


@pytest.fixture(scope="module")
def reference():
    with np.load(FIXTURE) as z:
        return {k: z[k] for k in z.files}


def to_anny(points: np.ndarray) -> np.ndarray:
    """(N, 3) skinrender's frame (y up, facing +z) -> Anny's (z up, facing -y)."""
    return np.stack([points[:, 0], -points[:, 2], points[:, 1]], axis=1)


def load_human(body, rig="cmu_mb"):
    import skinrender

    return skinrender.load("human", body=body, rig=rig)


def bodies(reference):
    return [dict(zip(anny.PHENOTYPES, row)) for row in reference["bodies"]]


def test_the_fixture_is_anny_062s(reference):
    assert str(reference["anny_version"]) == "0.6.2"
    assert tuple(str(s) for s in reference["labels"]) == anny.PHENOTYPES


def test_every_rest_vertex_is_annys(reference):
    """All 19158 base-mesh vertices (every 7th kept in the fixture), six bodies."""
    from skinrender.people.data import load_data

    data = load_data()
    step = int(reference["step"])
    assert int(reference["vertex_count"]) == data.vertex_count
    for b, body in enumerate(bodies(reference)):
        ours = to_anny(anny.rest_vertices(data, body)[::step])
        assert np.abs(ours - reference[f"vertices_{b}"]).max() < 1e-9, body


def test_the_model_mesh_is_annys_rest_mesh(reference):
    """The model's vertex j is base vertex source[j] (seam copies included), in metres."""
    from skinrender.people.data import load_data
    from skinrender.people.human_model import mesh_layout

    source, texcoords, triangles = mesh_layout(load_data())
    step = int(reference["step"])
    for b, body in enumerate(bodies(reference)):
        part = load_human(body).parts[0]
        kept = source % step == 0
        theirs = reference[f"vertices_{b}"][source[kept] // step]
        assert np.abs(to_anny(part.vertices[kept]) - theirs).max() < 1e-9
    assert len(np.unique(source)) == len(np.unique(load_data().faces))   # drawn ones only
    assert triangles.max() < len(source) and texcoords.shape == (len(source), 2)


@pytest.mark.parametrize("rig", RIGS)
def test_rest_joints_are_annys(reference, rig):
    """Every bone's head, in Anny's bone order (default_no_toes, for which Anny has no
    preset, against Anny given its rig file)."""
    from skinrender.rig import forward_kinematics

    names = json.loads(str(reference["bone_names"]))[rig]
    for b, body in enumerate(bodies(reference)):
        model = load_human(body, rig)
        sk = model.skeleton
        world = forward_kinematics(sk.parents, sk.translations, sk.rotations)[:, :3, 3]
        ours = dict(zip(sk.names, to_anny(world)))
        theirs = reference[f"joints_{rig}"][b]
        assert list(sk.names) == names
        error = max(np.abs(ours[n] - theirs[names.index(n)]).max() for n in names)
        assert error < 1e-9, (rig, body, error)


def test_cmu_weights_are_makehumans(reference):
    """cmu_mb has at most 8 influences a vertex: ours are MakeHuman's, normalized."""
    from skinrender.people.data import load_data, load_rig

    rig, data = load_rig("cmu_mb"), load_data()
    dense = np.zeros((data.vertex_count, len(rig.names)))
    np.put_along_axis(dense, rig.joints, rig.weights, axis=1)
    assert np.abs(dense[::int(reference["step"])] - reference["weights_cmu_mb"]).max() < 1e-12


def test_weights_keep_the_8_largest_normalized():
    from skinrender.people.data import load_rig

    rig = load_rig("default")             # up to 12 influences in MakeHuman's file
    assert rig.weights.shape[1] == 8
    assert np.allclose(rig.weights.sum(axis=1), 1.0) and (rig.weights >= 0).all()
    assert (np.diff(rig.weights, axis=1) <= 0).all()          # largest first


def test_measures_are_annys(reference):
    """Stature, mass and BMI as Anny's Anthropometry gives them (on its triangulated
    anny topology, whose few edited faces change the volume by a hair)."""
    for b, body in enumerate(bodies(reference)):
        entry = load_human(body).annotations["body"]
        height, mass, bmi = reference["anthropometry"][b]
        assert entry["stature"] == pytest.approx(height, abs=1e-5)
        assert entry["mass"] == pytest.approx(mass, rel=1e-3)
        assert entry["bmi"] == pytest.approx(bmi, rel=1e-3)


@pytest.mark.parametrize("value, phrase", [
    ("size=0.3", "unknown key 'size'"), ("age=1.5", "age=1.5 is not a number from 0 to 1"),
    ("gender=-0.1", "gender=-0.1 is not"), ("weight=nan", "weight=nan is not"),
    ("height", "'height' is not KEY=VALUE"), ("age=0.2,age=0.3", "age is given twice")])
def test_a_bad_body_is_a_usage_error_listing_the_keys(value, phrase):
    result = run("info", "--model", "human", "--body", value)
    assert result.exit_code == 2, result.output
    assert phrase in result.output and "--body" in result.output
    if "unknown" in phrase or "not a number" in phrase:
        assert "gender, age, muscle, weight, height, proportions (each 0 to 1" in result.output


def test_body_and_rig_apply_to_the_human_only():
    result = run("info", "--model", "ogre", "--body", "age=0.3")
    assert result.exit_code == 2 and "--body applies to --model human only" in result.output
    result = run("export", "--model", "ogre", "--seed", "3", "o.glb")
    assert result.exit_code == 2 and "--seed applies to --model human only" in result.output
    result = run("info", "--model", "human", "--rig", "biped")
    assert result.exit_code == 2 and "'biped' is not one of" in result.output


def test_info_prints_the_body():
    result = run("info", "--model", "human", "--body", "random", "--seed", "3")
    assert result.exit_code == 0, result.output
    line = next(s for s in result.output.splitlines() if "--body gender=" in s)
    values = dict(kv.split("=") for kv in line.split("--body ")[1].split(","))
    assert list(values) == list(anny.PHENOTYPES)
    assert "stature" in result.output and "kg/m^2" in result.output
    assert "drawn with seed 3" in result.output
    # The values printed give the same person again, exactly.
    again = run("info", "--model", "human", "--body", line.split("--body ")[1])
    stature = [s for s in result.output.splitlines() if "stature" in s][0].split()[2]
    assert stature in again.output
    import skinrender

    drawn = skinrender.load("human", body="random", seed=3)
    given = skinrender.load("human", body=line.split("--body ")[1])
    assert np.array_equal(drawn.parts[0].vertices, given.parts[0].vertices)


def test_the_same_seed_is_the_same_person_and_others_differ():
    import skinrender

    a = skinrender.load("human", body="random", seed=11)
    b = skinrender.load("human", body="random", seed=11)
    c = skinrender.load("human", body="random", seed=12)
    assert np.array_equal(a.parts[0].vertices, b.parts[0].vertices)
    assert a.annotations == b.annotations
    assert a.parts[0].material == b.parts[0].material
    assert not np.allclose(a.parts[0].vertices, c.parts[0].vertices)


def test_a_population_of_seeds_is_plausible_and_varied():
    """Anny's population: ages uniform over 0 to 90 years, the others from its
    age-conditioned Beta distributions; statures as people's."""
    from skinrender.people.data import load_data
    from skinrender.people.population import draw_body

    population = load_data().population
    drawn = [draw_body(population, seed) for seed in range(400)]
    values = np.array([[body[k] for k in anny.PHENOTYPES] for body, _ in drawn])
    years = np.array([y for _, y in drawn])
    assert ((values >= 0) & (values <= 1)).all()
    assert len(np.unique(values.round(6), axis=0)) == 400
    assert years.min() < 5 and years.max() > 85 and 35 < years.mean() < 55
    assert 0.4 < (values[:, 0] > 0.5).mean() < 0.6
    adults = years > 20
    assert values[adults, 1].min() > 0.77        # Anny's age 0.77 is 18 years
    import skinrender

    statures = [skinrender.load("human", body="random", seed=s).annotations["body"]["stature"]
                for s in range(12)]
    assert 0.5 < min(statures) and max(statures) < 2.2


def run_process(*args, cwd):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run([sys.executable, "-m", "skinrender", *map(str, args)], cwd=cwd,
                          env=env, capture_output=True, text=True, timeout=300)


@pytest.mark.slow
def test_the_same_seed_gives_the_same_bytes_in_two_processes(tmp_path):
    outs = []
    for k in range(2):
        out = tmp_path / f"person{k}.png"
        result = run_process("pose", "--model", "human", "--body", "random", "--seed", "3",
                             "--rig", "mixamo", "--size", "96x128", out, cwd=tmp_path)
        assert result.returncode == 0, result.stderr
        outs.append(out.read_bytes())
    assert outs[0] == outs[1]


def test_export_is_validator_clean(tmp_path):
    out = tmp_path / "human.glb"
    result = run("export", "--model", "human", "--body", "random", "--seed", "4", out)
    assert result.exit_code == 0, result.output
    # The texture coordinates are written for the user's textures; the skin is a colour.
    assert_valid(out, notes=("2 UNUSED_OBJECT /meshes/0/primitives/0/attributes/TEXCOORD_0",))
    from skinrender.loading import load_model

    back = load_model(out)
    ours = load_human(dict(zip(anny.PHENOTYPES, [0.5] * 6)))
    assert back.joint_names == ours.joint_names
    assert back.parts[0].weights.shape[1] <= 8


def test_annotations_carry_the_body(tmp_path):
    out = tmp_path / "frames" / ""
    if not (CORPUS / "bvh").is_dir():
        pytest.skip("../shared/corpus is not here")
    result = run("play", "--model", "human", "--body", "random", "--seed", "3",
                 "--motion", CORPUS / "bvh" / "bandai1_run_normal_001.bvh", "--frames", "1",
                 "--size", "64x64", "--annotations", tmp_path / "a.json", f"{out}/")
    assert result.exit_code == 0, result.output
    header = json.loads((tmp_path / "a.json").read_text())
    body = header["body"]
    assert set(anny.PHENOTYPES) <= set(body) and body["seed"] == 3
    assert {"stature", "mass", "bmi"} <= set(body)
    info = run("info", "--model", "human", "--body", "random", "--seed", "3").output
    assert f"{body['stature']:.4f}" in info


def test_missing_data_is_one_line(tmp_path, monkeypatch):
    from skinrender.people import data

    monkeypatch.setenv("SKINRENDER_CACHE", str(tmp_path))
    data.load_data.cache_clear()
    data.load_rig.cache_clear()
    try:
        result = run("info", "--model", "human")
    finally:
        data.load_data.cache_clear()
        data.load_rig.cache_clear()
    assert result.exit_code == 1
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and "the human body's data is not set up" in lines[0]
    assert str(tmp_path) in lines[0] and "make setup" in lines[0]


@pytest.mark.slow
def test_a_batch_of_people_is_each_its_own_and_as_the_command_makes_it(tmp_path):
    """Each line's person, not the worker's last one (the model cache knows a person by
    its spec), the bytes that the command line gives."""
    lines = [{"command": "pose", "model": "human", "body": "random", "seed": s,
              "size": "64x96", "out": f"p{s}.png"} for s in (1, 2)]
    lines.append({"command": "pose", "model": "human", "body": "gender=1,age=0.3",
                  "rig": "mixamo", "size": "64x96", "out": "p3.png"})
    (tmp_path / "jobs.jsonl").write_text("\n".join(json.dumps(line) for line in lines))
    result = run("batch", tmp_path / "jobs.jsonl", "--workers", "1")
    assert result.exit_code == 0, result.output
    images = [(tmp_path / f"p{k}.png").read_bytes() for k in (1, 2, 3)]
    assert len(set(images)) == 3
    alone = run("pose", "--model", "human", "--body", "random", "--seed", "2", "--size",
                "64x96", tmp_path / "alone.png")
    assert alone.exit_code == 0, alone.output
    assert (tmp_path / "alone.png").read_bytes() == images[1]


@pytest.mark.slow
def test_three_js_plays_the_exported_person_as_skinrender_does(tmp_path):
    """The person with Bandai Namco's run baked in: three.js's GLTFLoader puts every
    vertex of at most 4 influences where skinrender does (within 1e-5 of the body's
    size), at rest and mid-run. three.js reads only JOINTS_0/WEIGHTS_0 (the specification
    allows it), so a vertex with 5 to 8 loses its smallest there: within 1 cm."""
    import shutil

    from skinrender.loading import load_model

    from .export_helpers import posed_frames

    node, take = shutil.which("node"), CORPUS / "bvh" / "bandai1_run_normal_001.bvh"
    if node is None or not (ROOT / "node_modules" / "three" / "package.json").exists():
        pytest.skip("node or three.js is not installed (make setup)")
    if not take.exists():
        pytest.skip("../shared/corpus is not here")
    out = tmp_path / "runner.glb"
    result = run("export", "--model", "human", "--body", "random", "--seed", "3", "--rig",
                 "mixamo", "--motion", take, out)
    assert result.exit_code == 0, result.output
    times = [0.0, 0.25, 0.5]
    three = subprocess.run([node, str(ROOT / "scripts" / "threejs-pose.mjs"), "--unit-rotations",
                            str(out), f"0:{','.join(map(str, times))}"],
                           capture_output=True, text=True, timeout=300)
    assert three.returncode == 0, three.stderr
    poses = json.loads(three.stdout)["poses"]
    back = load_model(out)
    ours = posed_frames(back, back.clips[0], times)
    size = float(np.ptp(ours[0], axis=0).max())
    four = (back.parts[0].weights[:, 4:] == 0).all(axis=1)
    assert 0.5 < four.mean() < 1
    for k, pose in enumerate(poses):
        theirs = np.concatenate([np.reshape(part, (-1, 3)) for part in pose["parts"]])
        assert np.abs(theirs - ours[k])[four].max() < 1e-5 * size, pose["time"]
        assert np.abs(theirs - ours[k]).max() < 0.01, pose["time"]
    assert np.abs(ours[1] - ours[0]).max() > 0.05      # it moves


def test_a_cmu_take_matches_the_default_rig_by_name():
    """cmu_mb has CMU's BVH names: every joint of a CMU take that the rig has pairs with
    its namesake (the rests differ, so the take is retargeted)."""
    take = CORPUS / "bvh" / "cmu_01_01_mb.bvh"
    if not take.exists():
        pytest.skip("../shared/corpus is not here")
    result = run("info", "--model", "human", "--motion", take)
    assert result.exit_code == 0, result.output
    pairs = [line for line in result.output.splitlines() if line.startswith("  ") and " <- " in line]
    assert len(pairs) == 29 and all("(exact" in line for line in pairs)
    for line in pairs:
        ours, theirs = line.split(" <- ")
        assert ours.split()[0] == theirs.split()[0]


@pytest.mark.slow
def test_jobs_2_gives_the_bytes_of_jobs_1(tmp_path):
    take = CORPUS / "bvh" / "bandai1_run_normal_001.bvh"
    if not take.exists():
        pytest.skip("../shared/corpus is not here")
    gifs = []
    for jobs in (1, 2):
        out = tmp_path / f"run{jobs}.gif"
        result = run_process("play", "--model", "human", "--body", "random", "--seed", "5",
                             "--motion", take, "--frames", "3", "--size", "64x64", "--jobs",
                             jobs, out, cwd=tmp_path)
        assert result.returncode == 0, result.stderr
        gifs.append(out.read_bytes())
    assert gifs[0] == gifs[1]


def test_makehuman_readers_name_the_file_and_the_place():
    import gzip

    from skinrender.errors import FormatError
    from skinrender.formats import makehuman

    index, offsets = makehuman.read_target(gzip.compress(b"3 0 .5 -.25\n7 1 2 3\n"), "t", 8)
    assert index.tolist() == [3, 7] and offsets[0].tolist() == [0, 0.5, -0.25]
    for data, where in ((b"3 0 .5\n", "t:1: expected 'index dx dy dz'"),
                        (b"1 0 0 0\n9 0 0 0\n", "t:2: vertex 9 is not one of"),
                        (b"1 0 x 0\n", "t: not a number")):
        with pytest.raises(FormatError, match="^" + where):
            makehuman.read_target(gzip.compress(data), "t", 8)
    with pytest.raises(FormatError, match="^t: not a gzipped"):
        makehuman.read_target(b"plain", "t", 8)
    rig = b'{"a": {"parent": "", "head": {"strategy": "VERTEX", "vertex_index": 0}},' \
          b' "b": {"parent": "a", "head": {"strategy": "SPIN"}}}'
    with pytest.raises(FormatError, match="^r: /b/head: unknown head placement 'SPIN'"):
        makehuman.read_rig(rig, "r")
    with pytest.raises(FormatError, match="^r: /a/parent: parent 'z'"):
        makehuman.read_rig(b'{"a": {"parent": "z"}}', "r")
    with pytest.raises(FormatError, match="^w: /weights/a: a vertex index"):
        makehuman.read_weights(b'{"weights": {"a": [[9, 1.0]]}}', "w", 8)
    with pytest.raises(FormatError, match="^o:2: a face has 3 or 4 corners"):
        makehuman.read_base_obj(b"v 0 0 0\nf 1/1 1/1\n", "o")


def test_a_torch_zip_is_read_without_running_its_pickle():
    import io
    import pickle
    import zipfile

    from skinrender.errors import FormatError
    from skinrender.people.torchzip import read_state_dict

    class Evil:
        def __reduce__(self):
            return (os.system, ("echo pwned",))

    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as z:
        z.writestr("x/data.pkl", pickle.dumps({"m": {"k": Evil()}}))
    with pytest.raises(FormatError, match="is not part of a state dict"):
        read_state_dict(buffer.getvalue(), "evil.pth")


def test_makehumans_own_rig_takes_motion_through_its_convention():
    """--rig default has MakeHuman's names (root, upperleg01.L, ...): the MakeHuman
    convention gives them their roles, so a CMU take retargets onto it as onto cmu_mb."""
    take = CORPUS / "bvh" / "cmu_01_01_mb.bvh"
    if not take.exists():
        pytest.skip("../shared/corpus is not here")
    result = run("info", "--model", "human", "--rig", "default", "--motion", take)
    assert result.exit_code == 0, result.output
    assert "onto human (MakeHuman): retargeted" in result.output
    pairs = {line.split(" <- ")[0].strip(): line.split(" <- ")[1].split()[0]
             for line in result.output.splitlines() if line.startswith("  ") and " <- " in line}
    assert pairs["root"] == "Hips" and pairs["upperleg01.L"] == "LeftUpLeg"
    assert pairs["lowerarm01.R"] == "RightForeArm" and pairs["head"] == "Head"
