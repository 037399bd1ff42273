"""Motion from another file on the corpus: the KayKit character playing its rig's
animation-only file (an exact binding, checked against the file's own posing and against
three.js's AnimationMixer), and every BVH take of the corpus retargeted onto it (measured
at every frame of the take as promised; knees and elbows bending about the mesh's own
axes)."""

from __future__ import annotations

import json
import shutil
import subprocess

import numpy as np
import pytest

from skinrender.loading import load_model
from skinrender.retarget import BoundClip, RetargetClip, describe, key_times, motion_clip
from skinrender.rig import local_transforms, world_transforms

from .conftest import CORPUS, ROOT
from .export_helpers import posed_frames
from .retarget_measures import measure, tip_angles

MOTION = CORPUS / "gltf-motion"
CHARACTER = MOTION / "manny_med_mod.gltf"
ANIMATIONS = MOTION / "Med_MovementBasic.glb"
TAKES = ["cmu_01_01_mb", "cmu_05_20_daz", "cmu_131_01_max", "threejs_pirouette",
         "bandai1_run_normal_001"]
RUNNING = 5                     # Rig_Medium|Running_A


@pytest.fixture(scope="module")
def character():
    if not CHARACTER.exists():
        pytest.skip("../shared/corpus/gltf-motion is not here")
    return load_model(CHARACTER)


@pytest.fixture(scope="module")
def animations():
    if not ANIMATIONS.exists():
        pytest.skip("../shared/corpus/gltf-motion is not here")
    return load_model(ANIMATIONS)


def world(model, clip, times) -> np.ndarray:
    return world_transforms(model.skeleton, local_transforms(model.skeleton,
                                                             clip.sample(model.skeleton, times)))


def test_one_rig_in_two_files_binds_by_name(character, animations):
    clip, match = motion_clip(character, animations, RUNNING)
    assert isinstance(clip, BoundClip) and match.exact
    assert clip.name == "Rig_Medium|Running_A"
    assert clip.duration == animations.clips[RUNNING].duration
    names = character.skeleton.names
    assert [animations.skeleton.names[n] for n in match.unused] == ["handslot.l", "handslot.r"]
    assert match.at_rest == ()
    # The channels of the two hand slots are dropped; every other node is bound by name.
    bound = {names[c.node] for c in clip.channels}
    source = {animations.skeleton.names[c.node] for c in animations.clips[RUNNING].channels}
    assert bound == source - {"handslot.l", "handslot.r"}
    # The character's joints move exactly as the animation file's own.
    times = np.linspace(-0.1, clip.duration + 0.1, 23)
    ours = world(character, clip, times)
    theirs = world(animations, animations.clips[RUNNING], times)
    for p in match.pairs:
        assert np.abs(ours[:, p.target] - theirs[:, p.source]).max() < 1e-6, names[p.target]
    assert describe(match)[0].endswith("bound by name, as the two files share the rig")


def test_three_js_plays_the_animation_file_on_the_character_as_we_do(character, animations):
    node = shutil.which("node")
    if node is None or not (ROOT / "node_modules" / "three" / "package.json").exists():
        pytest.skip("node or three.js is not installed (make setup)")
    clip, _ = motion_clip(character, animations, RUNNING)
    times = [0.0, 0.13, 0.4, 0.77]
    result = subprocess.run([node, str(ROOT / "scripts" / "threejs-pose.mjs"), "--unit-rotations",
                             f"--clips-from={ANIMATIONS}", str(CHARACTER),
                             f"{RUNNING}:{','.join(map(str, times))}"],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    three = json.loads(result.stdout)
    assert three["clips"][RUNNING]["name"] == clip.name
    ours = posed_frames(character, clip, times)
    size = float(np.ptp(ours[0], axis=0).max())
    for k, pose in enumerate(three["poses"]):
        theirs = np.concatenate([np.reshape(part, (-1, 3)) for part in pose["parts"]])
        assert np.abs(theirs - ours[k]).max() < 1e-5 * size, pose["time"]


@pytest.fixture(scope="module", params=TAKES)
def take(request, character):
    path = CORPUS / "bvh" / f"{request.param}.bvh"
    if not path.exists():
        pytest.skip(f"{path} is not here")
    source = load_model(path)
    clip, match = motion_clip(character, source)
    return request.param, source, clip, match


def test_every_take_is_retargeted_as_promised(character, take):
    """Retargeting's rules, measured before foot locking (which turns the legs on purpose
    to hold planted feet; tests/test_foot_lock.py measures it)."""
    name, source, locked, match = take
    assert isinstance(locked, RetargetClip) and not match.exact
    clip, _ = motion_clip(character, source, foot_lock=False)
    assert clip.feet is None and locked.feet is not None
    times = key_times(source.clips[0])
    result = measure(character, source, clip, source.clips[0], match, times)
    assert len(result["limbs"]) >= 8, result["limbs"]            # arms and legs, both sides
    assert max(result["limbs"].values()) < 5.0, result["limbs"]
    assert result["torso"] < 12.0
    assert result["travel"][0] < 0.25
    # A hand or foot with no matched joint after it points where the source's does.
    assert max(tip_angles(character, source, clip, source.clips[0], match, times[::25]).values(),
               default=0.0) < 5.0


def test_knees_and_elbows_bend_about_the_meshs_axes(character, take):
    """KayKit's rest bends its knees and elbows slightly: the axis each bends about,
    carried by the upper bone, stays the axis the limb bends about in the take."""
    from .test_retarget import bending_axes_off

    _, source, clip, match = take
    roles = {p.role: p.target for p in match.pairs if p.role}
    times = key_times(source.clips[0])[::4]
    assert bending_axes_off(character, clip, roles, times) < 10.0


def test_the_3ds_max_names_are_read_as_3ds_max_means_them(character):
    path = CORPUS / "bvh" / "cmu_131_01_max.bvh"
    if not path.exists():
        pytest.skip(f"{path} is not here")
    lines = describe(motion_clip(character, load_model(path))[1])
    assert lines[0] == ("motion: cmu_131_01_max.bvh (CMU, 3ds Max names) onto "
                        "manny_med_mod.gltf (KayKit): retargeted")
    for pair in ("upperarm.l <- LeftShoulder (convention, left upper arm)",
                 "upperleg.r <- RightHip (convention, right thigh)",
                 "wrist.l <- LeftWrist (normalized, left hand)"):
        assert pair in [" ".join(line.split()) for line in lines[2:]]
    assert lines[-1].startswith("source joints unused (")
    assert "LeftCollar" in lines[-1]              # KayKit has no clavicles


def test_the_dance_renders(character):
    """The character dances to the Daz take (as `play --motion cmu_05_20_daz.bvh` will):
    a few small frames, each different, each drawing the character."""
    from skinrender.animation import Timeline
    from skinrender.scene.frames import Shot, render_frames
    from skinrender.looks import View

    path = CORPUS / "bvh" / "cmu_05_20_daz.bvh"
    if not path.exists():
        pytest.skip(f"{path} is not here")
    clip, _ = motion_clip(character, load_model(path))
    shot = Shot(character, clip, Timeline(3, clip.duration / 3, clip.duration), View((64, 48)))
    images = [frame.image for frame in render_frames(shot)]
    for image in images:
        assert (image != image[0, 0]).any(axis=-1).mean() > 0.03     # the character is there
    assert not np.array_equal(images[0], images[1]) and not np.array_equal(images[1], images[2])
