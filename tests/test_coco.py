"""The COCO keypoint file, read by pycocotools (the reference client): our RLE is its
RLE byte for byte, annToMask gives the mask PNG's pixels, and COCOeval scores the ground
truth as its own detections at AP 1.0 for keypoints and masks."""

from __future__ import annotations

import contextlib
import io
import json

import numpy as np
import pytest
from PIL import Image

from skinrender.scene.frames import Extras, render_frames
from skinrender.groundtruth import rle
from skinrender.groundtruth.coco import CocoFile, keypoints
from skinrender.loading import load_model
from skinrender.looks import View
from skinrender.scene.single import walk_shot

pycocotools = pytest.importorskip("pycocotools")
from pycocotools import mask as cocomask  # noqa: E402
from pycocotools.coco import COCO  # noqa: E402
from pycocotools.cocoeval import COCOeval  # noqa: E402

SIZE = (96, 72)
# pycocotools' own decode passes numpy 2 a copy keyword its Cython arrays do not take
pytestmark = pytest.mark.filterwarnings("ignore:__array__ implementation:DeprecationWarning")


def masks():
    """Masks of every kind of edge: empty, full, a set top-left pixel, random."""
    rng = np.random.default_rng(7)
    yield np.zeros((5, 7), bool)
    yield np.ones((6, 4), bool)
    corner = np.zeros((9, 3), bool)
    corner[0, 0] = True
    yield corner
    for shape, share in (((1, 1), 0.5), ((40, 33), 0.5), ((72, 96), 0.02), ((64, 1), 0.9)):
        yield rng.random(shape) < share
    long_runs = np.zeros((300, 400), bool)
    long_runs[:, 50:350] = True             # runs of tens of thousands: many 5-bit groups
    long_runs[120:140, 10:20] = True
    yield long_runs


@pytest.mark.parametrize("mask", list(masks()), ids=lambda m: f"{m.shape}:{m.sum()}")
def test_our_rle_is_pycocotools_rle_byte_for_byte(mask):
    ours = rle.encode(mask)
    theirs = cocomask.encode(np.asfortranarray(mask.astype(np.uint8)))
    assert ours["counts"].encode("ascii") == theirs["counts"]
    assert ours["size"] == list(theirs["size"])
    assert np.array_equal(rle.decode(ours), mask)
    assert rle.box(mask) == cocomask.toBbox(theirs).tolist()
    assert int(mask.sum()) == int(cocomask.area(theirs))


def test_keypoints_follow_cocos_pixel_and_visibility_conventions():
    """COCO's pixel indices put the top-left pixel's centre at 0: joints_pixel - 0.5;
    visible 2, in the image but hidden 1, outside or behind the camera 0 at (0, 0)."""
    pixels = np.array([[10.5, 20.5], [0.0, 0.0], [95.9, 71.9], [96.0, 5.0], [-0.1, 3.0],
                       [np.nan, np.nan]])
    visible = np.array([True, False, True, True, True, False])
    assert keypoints(pixels, visible, SIZE) == [10.0, 20.0, 2, -0.5, -0.5, 1,
                                                pytest.approx(95.4), pytest.approx(71.4), 2,
                                                0.0, 0.0, 0, 0.0, 0.0, 0, 0.0, 0.0, 0]


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    """A walk of the ogre, 4 frames in 2 views, written as frames, mask PNGs and a COCO
    file (one view from far above, so that joints hide; one close to the side edge)."""
    folder = tmp_path_factory.mktemp("coco")
    model = load_model("ogre")
    view = View(SIZE, "osmesa", directions=((0.0, 0.2, 1.0), (0.9, 0.1, 0.3)))
    shot = walk_shot(model, 4, 1.0, view)
    coco = CocoFile(folder / "coco.json", SIZE, model.name, model.joint_names,
                    model.joint_parents)
    for frame in render_frames(shot, extras=Extras(depth=True, annotations=True)):
        name = folder / f"view{frame.view}" / f"frame_{frame.index:04d}.png"
        name.parent.mkdir(exist_ok=True)
        Image.fromarray(frame.image).save(name)
        mask = frame.depth > 0
        Image.fromarray(np.where(mask, 255, 0).astype(np.uint8)).save(
            name.with_name(name.stem + "_mask.png"))
        pixels = frame.joints_pixel
        coco.add(name, mask, pixels, frame.joints_visible, frame=frame.index, view=frame.view)
    coco.finish()
    coco.publish()
    leftovers = [p.name for p in folder.iterdir() if p.name.startswith(".")]
    return folder, model, leftovers


def quiet(fn, *args):
    with contextlib.redirect_stdout(io.StringIO()):
        return fn(*args)


def test_the_file_loads_and_annToMask_is_the_mask_png(dataset):
    folder, model, leftovers = dataset
    assert leftovers == []                           # the two halves were joined, removed
    coco = quiet(COCO, str(folder / "coco.json"))
    category, = coco.loadCats(coco.getCatIds())
    assert category["name"] == model.name and category["keypoints"] == list(model.joint_names)
    assert sorted(category["skeleton"]) == sorted(
        [j + 1, p + 1] for j, p in enumerate(model.joint_parents) if p >= 0)
    images = coco.loadImgs(coco.getImgIds())
    assert len(images) == 8 and [i["id"] for i in images] == list(range(1, 9))
    flags = []
    for image in images:
        assert (image["width"], image["height"]) == SIZE
        png = folder / image["file_name"]
        mask = np.asarray(Image.open(png.with_name(png.stem + "_mask.png"))) == 255
        annotation, = coco.loadAnns(coco.getAnnIds(imgIds=image["id"]))
        assert np.array_equal(coco.annToMask(annotation), mask.astype(np.uint8))
        assert annotation["area"] == mask.sum() and annotation["iscrowd"] == 0
        assert annotation["bbox"] == cocomask.toBbox(annotation["segmentation"]).tolist()
        rows, columns = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
        assert annotation["bbox"] == [columns[0], rows[0], columns[-1] - columns[0] + 1,
                                      rows[-1] - rows[0] + 1]
        flags += annotation["keypoints"][2::3]
        assert annotation["num_keypoints"] == sum(v > 0 for v in annotation["keypoints"][2::3])
    assert {2, 1} <= set(flags)                     # visible and hidden joints both occur


@pytest.mark.parametrize("kind", ["keypoints", "segm"])
def test_cocoeval_scores_the_ground_truth_as_detections_at_ap_1(dataset, kind):
    """COCOeval has COCO's 17 per-keypoint sigmas built in: for the ogre's joints the
    test sets params.kpt_oks_sigmas (one per joint), as a user must."""
    folder, model, _ = dataset
    truth = quiet(COCO, str(folder / "coco.json"))
    detections = [{**a, "score": 1.0} for a in truth.loadAnns(truth.getAnnIds())]
    for d in detections:
        d.pop("id")
        if kind == "keypoints":
            d.pop("segmentation")
    found = quiet(truth.loadRes, detections)
    evaluation = COCOeval(truth, found, kind)
    if kind == "keypoints":
        evaluation.params.kpt_oks_sigmas = np.full(model.joint_count, 0.05)
    quiet(evaluation.evaluate)
    quiet(evaluation.accumulate)
    quiet(evaluation.summarize)
    assert evaluation.stats[0] == pytest.approx(1.0)
    # and a detector that is off by a few pixels scores less
    for d in detections:
        if kind == "keypoints":
            d["keypoints"] = [v + 4.0 if i % 3 < 2 else v for i, v in enumerate(d["keypoints"])]
        else:
            mask = np.roll(cocomask.decode(d["segmentation"]), 3, axis=1)
            d["segmentation"] = rle.encode(mask.astype(bool))
    evaluation = COCOeval(truth, quiet(truth.loadRes, detections), kind)
    if kind == "keypoints":
        evaluation.params.kpt_oks_sigmas = np.full(model.joint_count, 0.05)
    for step in (evaluation.evaluate, evaluation.accumulate, evaluation.summarize):
        quiet(step)
    assert evaluation.stats[0] < 0.9


def test_a_discarded_file_leaves_nothing(tmp_path):
    coco = CocoFile(tmp_path / "c.json", SIZE, "m", ["a", "b"], [-1, 0])
    coco.add(tmp_path / "f.png", np.zeros((72, 96), bool), np.zeros((2, 2)), [True, True])
    coco.discard()
    assert list(tmp_path.iterdir()) == []
    coco = CocoFile(tmp_path / "c.json", SIZE, "m", ["a", "b"], [-1, 0])
    coco.finish()
    assert list(tmp_path.iterdir()) != [] and not (tmp_path / "c.json").exists()
    coco.publish()
    data = json.loads((tmp_path / "c.json").read_text())
    assert data["images"] == [] and data["annotations"] == []
    assert [p.name for p in tmp_path.iterdir()] == ["c.json"]


def page_snippet(page: str) -> str:
    """The fenced Python block of ``page`` (README.md, docs/...) that opens coco.json."""
    from .conftest import ROOT

    text = (ROOT / page).read_text()
    start = text.index("```python\n", text.index("## Datasets" if page == "README.md"
                                                 else "## The COCO keypoint file"))
    block = text[start + len("```python\n"):text.index("```", start + 3)]
    assert 'COCO("coco.json")' in block
    return block


@pytest.mark.parametrize("page", ["README.md", "docs/datasets.md"])
def test_the_pages_coco_snippet_reads_the_commands_file(tmp_path, monkeypatch, page):
    """The snippet as the page shows it, run on what `walk --coco coco.json --mask` wrote:
    its last mask is the last frame's mask PNG, its keypoints the file's."""
    from click.testing import CliRunner

    from skinrender.cli import main

    monkeypatch.chdir(tmp_path)
    result = CliRunner().invoke(main, ["walk", "--model", "capsule", "--frames", "3",
                                       "--size", "48x36", "--mask", "--coco", "coco.json",
                                       "-q", "frames/"])
    assert result.exit_code == 0, result.output
    names = {}
    with contextlib.redirect_stdout(io.StringIO()):
        exec(compile(page_snippet(page), page, "exec"), names)
    written = json.loads((tmp_path / "coco.json").read_text())
    assert names["image"]["file_name"] == "frames/frame_0002.png"
    mask = np.asarray(Image.open(tmp_path / "frames" / "frame_0002_mask.png")) == 255
    assert mask.any() and np.array_equal(names["mask"], mask.astype(np.uint8))
    assert names["keypoints"].shape == (4, 3)
    assert names["keypoints"].reshape(-1).tolist() == written["annotations"][-1]["keypoints"]
