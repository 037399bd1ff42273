"""The batch report as an HTML page (skinrender/batch/page.py, pictures.py): one card per
job with a picture of its output, opened from disk in headless Chromium."""

from __future__ import annotations

import base64
import io
import json
import os
import shutil
from html.parser import HTMLParser
from urllib.parse import unquote

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

from skinrender.batch.jobs import DONE, FAILED, NOT_RUN, SKIPPED, Job, Result
from skinrender.batch.manifest import read_manifest
from skinrender.batch.page import command_line, href, page_html
from skinrender.batch.pictures import STOPPED, THUMBNAIL_SIZE, Picture
from skinrender.batch.report import Tally, write_reports
from skinrender.cli import main

from .batch_helpers import batch
from .browser import load_page

S = "64x48"
# (out, the line's options, what the card shows: a linked file's path from the manifest's
# folder, or the size of an embedded PNG)
LINES = [
    ("renders/walk one #1 100%.gif", {"command": "walk", "model": "capsule", "frames": 3},
     "renders/walk one #1 100%.gif"),
    ("renders/fisch ü.gif", {"command": "play", "model": "fish", "frames": 2},
     "renders/fisch ü.gif"),
    ("renders/walk.mp4", {"command": "walk", "model": "capsule", "frames": 3}, (64, 48)),
    ("renders/walk.webm", {"command": "walk", "model": "capsule", "frames": 3}, (64, 48)),
    ("sets/plain/", {"command": "walk", "model": "capsule", "frames": 2},
     "sets/plain/frame_0000.png"),
    ("sets/pat_%02d.png", {"command": "walk", "model": "capsule", "frames": 2},
     "sets/pat_00.png"),
    ("sets/views/", {"command": "walk", "model": "capsule", "frames": 2, "views": 2}, (64, 48)),
    ("renders/pose.png", {"command": "pose", "model": "capsule", "pose": 2},
     "renders/pose.png"),
    ("renders/half.obj", {"command": "pose", "model": "capsule", "t": 0.5}, THUMBNAIL_SIZE),
    ("renders/compare.png", {"command": "compare", "model": "capsule"}, "renders/compare.png"),
    ("models/capsule.glb", {"command": "export", "model": "capsule", "frames": 2},
     THUMBNAIL_SIZE),                                 # skipped: the batch renders it
    ("renders/bad.gif", {"command": "play", "model": "fish", "clip": "dance"}, None),
    ("models/capsule.gltf", {"command": "export", "model": "capsule", "frames": 2},
     THUMBNAIL_SIZE),                                 # done: its worker renders it
    ("renders/joints.json", {"command": "pose", "model": "capsule", "t": 0.5}, ""),
]
SKIPPED_LINE, FAILED_LINE = 11, 12


def manifest_line(out, options):
    sized = options["command"] not in ("export",) and "t" not in options
    return json.dumps(dict(options, out=out, **({"size": S} if sized else {})))


@pytest.fixture(scope="module")
def reported(tmp_path_factory):
    """A batch of every kind of output, one of them there before (skipped), one failing,
    its page in reports/ (beside the outputs' folders), with a JSON report too. (Slow:
    about 5 s, two workers' start-up and 14 small jobs; made once for the tests marked
    slow below.)"""
    root = tmp_path_factory.mktemp("page")
    jobs = root / "jobs"
    (jobs / "models").mkdir(parents=True)
    first = CliRunner().invoke(main, ["export", "--model", "capsule", "--frames", "2",
                                      str(jobs / "models" / "capsule.glb")])
    assert first.exit_code == 0, first.output
    manifest = jobs / "m.jsonl"
    manifest.write_text("".join(manifest_line(out, options) + "\n"
                                for out, options, _ in LINES), encoding="utf-8")
    (root / "reports").mkdir()
    page, report = root / "reports" / "page.html", root / "reports" / "r.json"
    result = batch(manifest, "--workers", "2", "-q", "--report", page, "--report", report)
    assert result.exit_code == 1, result.output                  # the bad clip
    assert f"{manifest}:{FAILED_LINE}: " in result.output
    return root, manifest, page, report


class Page(HTMLParser):
    """The elements of a page: tags met, cards (their attributes, images, links, text)."""

    def __init__(self, text: str):
        super().__init__(convert_charrefs=True)
        self.tags: list[str] = []
        self.cards: list[dict] = []
        self.summary = ""
        self._in_summary = 0
        self.feed(text)

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        self.tags.append(tag)
        if tag == "article":
            self.cards.append({"attrs": attrs, "images": [], "links": [], "videos": [],
                               "text": ""})
        elif self.cards and tag == "img":
            self.cards[-1]["images"].append(attrs["src"])
        elif self.cards and tag == "a":
            self.cards[-1]["links"].append(attrs["href"])
        elif self.cards and tag == "video":
            self.cards[-1]["videos"].append(attrs["src"])
        if attrs.get("class") == "summary":
            self._in_summary = 1

    def handle_endtag(self, tag):
        if tag == "p":
            self._in_summary = 0

    def handle_data(self, data):
        if self._in_summary:
            self.summary += data
        elif self.cards:
            self.cards[-1]["text"] += data


def decoded_png(src: str) -> Image.Image:
    assert src.startswith("data:image/png;base64,"), src[:60]
    image = Image.open(io.BytesIO(base64.b64decode(src.split(",", 1)[1])))
    image.load()
    return image


def test_links_are_relative_and_percent_encoded():
    assert href("/a/b/walk one #1 100%.gif", "/a") == "b/walk%20one%20%231%20100%25.gif"
    assert href("/a/fisch ü?.gif", "/a/reports") == "../fisch%20%C3%BC%3F.gif"
    assert href('/a/<x y="z">&.gif', "/a") == "%3Cx%20y%3D%22z%22%3E%26.gif"


def test_the_command_line_is_the_one_typed_in_the_manifests_folder(tmp_path):
    job = Job(1, "walk", ("--model=/m/rigs/my cap", "--frames=2", "--annotations=/m/a.json",
                          "--model=/elsewhere/x", "--", "/m/out/a b.gif"), "/m/out/a b.gif",
              "/m/rigs/my cap")
    assert command_line(job, "/m") == ("skinrender walk '--model=rigs/my cap' --frames=2 "
                                       "--annotations=a.json --model=/elsewhere/x -- "
                                       "'out/a b.gif'")


@pytest.mark.slow
def test_the_page_has_a_card_per_job_with_its_picture(reported):
    root, manifest, page, _ = reported
    parsed = Page(page.read_text(encoding="utf-8"))
    assert [card["attrs"]["id"] for card in parsed.cards] == \
        [f"line-{n}" for n in range(1, len(LINES) + 1)]
    statuses = [card["attrs"]["class"].split()[1] for card in parsed.cards]
    assert statuses == ["skipped" if n == SKIPPED_LINE else "failed" if n == FAILED_LINE
                        else "done" for n in range(1, len(LINES) + 1)]
    assert parsed.summary.startswith(f"{len(LINES) - 2} done1 failed1 skipped{len(LINES)} "
                                     "jobs in "), parsed.summary
    for card, (out, options, shown) in zip(parsed.cards, LINES):
        assert f"skinrender {options['command']} " in card["text"]
        assert out in card["text"]
        # the output's link, relative to the page, percent-encoded
        assert card["links"][-1].startswith("../jobs/")
        target = (page.parent / unquote(card["links"][-1])).resolve()
        assert target == (manifest.parent / out).resolve()
        if shown is None:
            assert card["images"] == [] and "no output: the job failed" in card["text"]
            assert "'dance' is not a clip of fish" in card["text"]
        elif shown == "":
            assert card["images"] == [] and "no picture: joints.json is not an image" \
                in card["text"]
        elif isinstance(shown, str):
            (src,) = card["images"]
            assert not src.startswith("data:")
            assert (page.parent / unquote(src)).resolve() == (manifest.parent / shown).resolve()
        else:
            (src,) = card["images"]
            assert decoded_png(src).size == shown
    videos = [card["videos"] for card in parsed.cards]
    assert videos[2] == ["../jobs/renders/walk.mp4"] and videos[3] == ["../jobs/renders/walk.webm"]


@pytest.mark.slow
def test_the_generated_pictures_show_the_outputs(reported):
    root, manifest, page, _ = reported
    cards = Page(page.read_text(encoding="utf-8")).cards
    with Image.open(manifest.parent / "sets" / "views" / "view0" / "frame_0000.png") as frame:
        view0 = np.asarray(frame.convert("RGB"))
    assert np.array_equal(np.asarray(decoded_png(cards[6]["images"][0]).convert("RGB")), view0)
    first = np.asarray(decoded_png(cards[2]["images"][0]).convert("RGB")).astype(int)
    with Image.open(manifest.parent / "sets" / "plain" / "frame_0000.png") as frame:
        same_frame = np.asarray(frame.convert("RGB")).astype(int)
    assert np.abs(first - same_frame).mean() < 4                 # H.264's loss, no more
    for line in (9, SKIPPED_LINE, 13):                           # the renders: a model on white
        render = np.asarray(decoded_png(cards[line - 1]["images"][0]).convert("RGB"))
        drawn = np.any(render < 200, axis=2)
        assert 0.02 < drawn.mean() < 0.6 and np.all(render[0, 0] > 240), line


@pytest.mark.slow
def test_the_json_report_beside_it_is_as_documented(reported):
    _, manifest, _, report = reported
    document = json.loads(report.read_text())
    assert list(document) == ["manifest", "seconds", "counts", "jobs"]
    assert document["counts"] == {"done": len(LINES) - 2, "failed": 1, "skipped": 1,
                                  "interrupted": 0, "not run": 0}
    assert all(list(row) == ["line", "command", "out", "status", "error", "seconds",
                             "attempts", "notes", "node", "node_id"]
               for row in document["jobs"])


@pytest.mark.slow
def test_headless_chromium_decodes_every_picture(reported, tmp_path):
    """In a real browser, from disk, after the whole tree moved (the links are relative):
    every picture decoded, every job shown; the screenshot is the page laid out."""
    root, _, _, _ = reported
    moved = tmp_path / "moved"
    shutil.copytree(root, moved)
    shot = tmp_path / "shot.png"
    found = load_page(moved / "reports" / "page.html", tmp_path / "profile", shot,
                      size=(1366, 900))
    assert found["cards"] == [f"line-{n}" for n in range(1, len(LINES) + 1)]
    assert len(found["images"]) == len(LINES) - 2         # the failed job's, the JSON's
    assert [src for complete, width, height, src in found["images"]
            if not (complete and width > 0 and height > 0)] == []
    assert found["scripts"] == 1                              # only the check's
    with Image.open(shot) as image:
        assert image.size == (1366, 900)
        pixels = np.asarray(image.convert("RGB")).reshape(-1, 3)
    colours = {tuple(p) for p in pixels[::7]}
    assert (0x1a, 0x7f, 0x37) in colours and (0xcf, 0x22, 0x2e) in colours  # done, failed


HOSTILE = '<img src=x onerror="alert(1)">&amp;\'"'


def test_a_hostile_manifest_injects_no_markup(tmp_path):
    """Names, values and errors from the manifest are text on the page, never markup."""
    folder = tmp_path / "m"
    (folder / "out").mkdir(parents=True)
    manifest = folder / f"jobs {HOSTILE.replace('/', '')}.jsonl"
    out = f"out/{HOSTILE}.png"
    manifest.write_text(json.dumps({"command": "pose", "model": "capsule", "size": S,
                                    "out": out}) + "\n" +
                        json.dumps({"command": "play", "model": "fish", "clip": HOSTILE,
                                    "out": "out/b.gif"}) + "\n" +
                        json.dumps({"command": "pose", "model": "capsule", "size": S,
                                    "weights": "</code></article><script>x()</script>",
                                    "out": "out/c.png"}) + "\n")
    jobs, errors = read_manifest(manifest)
    assert errors == []
    picture = folder / out
    Image.new("RGB", (64, 48), (200, 30, 30)).save(picture)
    results = [Result(1, jobs[0].out, DONE, seconds=0.5),
               Result(2, jobs[1].out, FAILED, f"Invalid value for '--clip': {HOSTILE!r} is "
                                              "not a clip of fish", 0.1),
               Result(3, jobs[2].out, FAILED, "no joint '</code></article><script>x()"
                                              "</script>'", 0.1)]
    pictures = [Picture(file=str(picture)), Picture(note="no output: the job failed"),
                Picture(note="no output: the job failed")]
    counts = {"done": 1, "failed": 2, "skipped": 0, "interrupted": 0, "not run": 0}
    page = folder / "page.html"
    page.write_text(page_html(jobs, results, pictures, str(manifest), 1.0, counts, str(page)))
    parsed = Page(page.read_text())
    assert set(parsed.tags) <= {"html", "head", "meta", "title", "style", "body", "header",
                                "h1", "span", "p", "main", "article", "div", "a", "img",
                                "code", "br", "details", "summary", "video"}
    assert parsed.tags.count("article") == 3 and parsed.tags.count("img") == 1
    text = [card["text"] for card in parsed.cards]
    assert HOSTILE in text[0] and HOSTILE in text[1]
    assert "</code></article><script>x()</script>" in text[2]
    assert (folder / unquote(parsed.cards[0]["images"][0])).resolve() == picture.resolve()
    found = load_page(page, tmp_path / "profile")
    assert found["scripts"] == 1 and len(found["cards"]) == 3
    assert [(c, w) for c, w, _, _ in found["images"]] == [(True, 64)]


def test_after_a_stop_the_page_is_written_without_renders(tmp_path):
    """A stopped batch writes its page at once: the exports already there unrendered, the
    jobs not run said so."""
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "c.glb").write_bytes(b"not even a model")     # never opened
    manifest = tmp_path / "m.jsonl"
    manifest.write_text(json.dumps({"command": "export", "out": "out/c.glb"}) + "\n"
                        + json.dumps({"command": "walk", "out": "out/w.gif"}) + "\n")
    jobs, _ = read_manifest(manifest)
    tally = Tally(jobs)
    tally.add(Result(1, jobs[0].out, SKIPPED))
    page = tmp_path / "page.html"
    write_reports([str(page), str(tmp_path / "r.json")], tally, manifest, 2.0, stopped=True)
    cards = Page(page.read_text()).cards
    assert STOPPED in cards[0]["text"] and "no output: the job did not run" in cards[1]["text"]
    assert [c["attrs"]["class"] for c in cards] == ["card skipped", "card not-run"]
    assert json.loads((tmp_path / "r.json").read_text())["counts"][NOT_RUN] == 1


def test_reports_are_json_or_html_and_no_output_of_a_job(tmp_path):
    (tmp_path / "out").mkdir()
    manifest = tmp_path / "m.jsonl"
    manifest.write_text(json.dumps({"command": "walk", "frames": 2, "annotations": "out/a.json",
                                    "out": "out/f/"}) + "\n")
    text = batch(manifest, "--report", tmp_path / "r.txt")
    assert text.exit_code == 2 and "'r.txt': a report is a .json file or an .html page" \
        in text.output.replace(str(tmp_path) + "/", "")
    clash = batch(manifest, "--report", tmp_path / "out" / "a.json")
    assert clash.exit_code == 2 and "is also an output of line 1" in clash.output
    named = shutil.copy(manifest, tmp_path / "m.json")
    itself = batch(named, "--report", tmp_path / "r.html", "--report", named)
    assert itself.exit_code == 2 and "is the manifest" in itself.output
    assert os.listdir(tmp_path / "out") == [] and not (tmp_path / "r.html").exists()
    assert (tmp_path / "m.json").read_text() == manifest.read_text()
