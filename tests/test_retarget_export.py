"""Baking: a retargeted clip as keyframes on the character's nodes at the source's key
times, written by export (as `export --model CHAR --motion SRC OUT.glb` will), valid for
the Khronos validator, read back by skinrender and played by three.js as skinrender
plays the retargeted clip."""

from __future__ import annotations

import dataclasses
import json
import shutil
import subprocess

import numpy as np
import pytest

from skinrender.animation import KeyframeClip
from skinrender.errors import SkinrenderError
from skinrender.exporting import export_gltf
from skinrender.loading import load_model
from skinrender.quaternions import quaternion_to_matrix
from skinrender.rig import local_transforms, world_transforms
from skinrender.retarget import bake, key_times, motion_clip

from .conftest import CORPUS, ROOT
from .export_helpers import assert_valid, posed_frames
from .retarget_rigs import MIXAMO, UNREAL, dance, humanoid, with_clip

CHARACTER = CORPUS / "gltf-motion" / "manny_med_mod.gltf"
TAKE = CORPUS / "bvh" / "cmu_131_01_max.bvh"


@pytest.fixture(scope="module")
def synthetic():
    rig = humanoid(MIXAMO, spine=2, name="dance.bvh")
    source = with_clip(rig, dance(rig))
    target = humanoid(UNREAL, spine=5, arms="A", scale=100.0, frames="bones", name="hero.glb")
    clip, _ = motion_clip(target.model, source)
    return target.model, source, clip


def test_baked_keys_are_the_clip_at_its_keys(synthetic):
    model, source, clip = synthetic
    times = key_times(source.clips[0])
    baked = bake(clip, model, times, name="dance")
    assert isinstance(baked, KeyframeClip) and baked.name == "dance"
    assert baked.duration == pytest.approx(times[-1])
    assert baked.interpolations == ("LINEAR",)
    pose = clip.sample(model.skeleton, times)
    animated = set(np.flatnonzero(pose.animated).tolist())
    rotated = {c.node for c in baked.channels if c.path == "rotation"}
    moved = {c.node for c in baked.channels if c.path == "translation"}
    assert rotated == animated and moved == {model.skeleton.names.index("pelvis")}
    again = baked.sample(model.skeleton, times)
    nodes = sorted(animated)
    assert np.abs(quaternion_to_matrix(again.rotations[:, nodes])
                  - quaternion_to_matrix(pose.rotations[:, nodes])).max() < 1e-12
    assert np.abs(again.translations - pose.translations).max() < 1e-9
    # Signs run on: neighbouring keys in one hemisphere, as engines interpolate them.
    for channel in baked.channels:
        if channel.path == "rotation":
            assert (np.sum(channel.values[1:] * channel.values[:-1], axis=-1) >= 0).all()


def test_between_keys_the_baked_clip_stays_close(synthetic):
    model, source, clip = synthetic
    times = key_times(source.clips[0])
    baked = bake(clip, model, times)
    between = times[:-1] + 0.5 * np.diff(times)
    skeleton = model.skeleton
    ours = world_transforms(skeleton, local_transforms(skeleton, clip.sample(skeleton, between)))
    theirs = world_transforms(skeleton, local_transforms(skeleton,
                                                         baked.sample(skeleton, between)))
    # 30 keys a second of a smooth dance: within 1 % of the character's height (170 cm).
    assert np.abs(ours[..., :3, 3] - theirs[..., :3, 3]).max() < 1.7


def test_baking_needs_increasing_times(synthetic):
    model, _, clip = synthetic
    for times in ([], [0.0, 0.0], [0.5, 0.1], [0.0, np.nan]):
        with pytest.raises(SkinrenderError, match="strictly increasing"):
            bake(clip, model, np.array(times))


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    if not CHARACTER.exists() or not TAKE.exists():
        pytest.skip("../shared/corpus (gltf-motion, bvh) is not here")
    character, source = load_model(CHARACTER), load_model(TAKE)
    clip, _ = motion_clip(character, source)
    baked = bake(clip, character, key_times(source.clips[0]), name=TAKE.stem)
    out = tmp_path_factory.mktemp("walk") / "walk.glb"
    export_gltf(dataclasses.replace(character, clips=(baked,)), out)
    return character, clip, baked, out


def test_the_export_validates_and_reads_back(exported):
    character, clip, baked, out = exported
    assert_valid(out)
    back = load_model(out)
    assert [c.name for c in back.clips] == ["cmu_131_01_max"]
    assert back.clips[0].duration == pytest.approx(993 * 0.0083333, rel=1e-6)
    times = key_times(baked)[::50]
    ours, theirs = posed_frames(character, clip, times), posed_frames(back, back.clips[0], times)
    size = float(np.ptp(ours[0], axis=0).max())
    assert np.abs(ours - theirs).max() < 1e-5 * size


def test_three_js_plays_the_export_as_we_render_it(exported):
    node = shutil.which("node")
    if node is None or not (ROOT / "node_modules" / "three" / "package.json").exists():
        pytest.skip("node or three.js is not installed (make setup)")
    character, clip, _, out = exported
    times = [0.0, 1.0, 2.504, 4.25, 7.9]
    result = subprocess.run([node, str(ROOT / "scripts" / "threejs-pose.mjs"), "--unit-rotations",
                             str(out), f"0:{','.join(map(str, times))}"],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    three = json.loads(result.stdout)
    back = load_model(out)
    ours = posed_frames(back, back.clips[0], times)
    size = float(np.ptp(ours[0], axis=0).max())
    for k, pose in enumerate(three["poses"]):
        theirs = np.concatenate([np.reshape(part, (-1, 3)) for part in pose["parts"]])
        assert np.abs(theirs - ours[k]).max() < 1e-5 * size, pose["time"]
    # ... and between keys the file plays the retargeted motion to within 1 % of its size.
    direct = posed_frames(character, clip, times)
    assert np.abs(direct - ours).max() < 0.01 * size


def test_an_exact_binding_bakes_to_its_own_keys():
    animations = CORPUS / "gltf-motion" / "Med_MovementBasic.glb"
    if not CHARACTER.exists() or not animations.exists():
        pytest.skip("../shared/corpus/gltf-motion is not here")
    character, source = load_model(CHARACTER), load_model(animations)
    clip, match = motion_clip(character, source, "Rig_Medium|Running_A")
    baked = bake(clip, character, key_times(clip), name="Med_MovementBasic")
    assert match.exact and baked.name == "Med_MovementBasic"
    assert baked.channels == clip.channels
