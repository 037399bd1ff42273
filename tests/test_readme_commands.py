"""Every `skinrender ...` command the README and the manual's pages (docs/) show, as
written, in a fresh folder: each passes every check its command makes before it loads the
model (options, values, the output's type and folder), `info` runs whole, and the batch
lines' manifests and options are read as the batch reads them. What the commands then
render is tested elsewhere."""

from __future__ import annotations

import contextlib
import re
import shlex
import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner
from PIL import Image

from skinrender.batch.jobs import Job
from skinrender.batch.manifest import check_job, read_manifest
from skinrender.cli import main

from .conftest import CORPUS, ROOT
from .s3_helpers import s3, s3_server  # noqa: F401  (fixtures)

CHECKED = ("walk", "play", "pose", "export", "compare", "scene")
# The corpus files the pages' examples name, as a user would have them beside them:
# {name: the files to copy, from ../shared/corpus}.
CORPUS_FILES = {
    "Fox.glb": ("gltf/Fox.glb",),
    "CesiumMan.glb": ("gltf/CesiumMan.glb",),
    "manny_med_mod.gltf": ("gltf-motion/manny_med_mod.gltf", "gltf-motion/manny_med_mod.bin",
                           "gltf-motion/mannequin_texture.png"),
    "Med_MovementBasic.glb": ("gltf-motion/Med_MovementBasic.glb",),
    **{f"{take}.bvh": (f"bvh/{take}.bvh",) for take in (
        "cmu_01_01_mb", "cmu_05_20_daz", "cmu_131_01_max", "threejs_pirouette",
        "bandai1_run_normal_001")},
}


def pages() -> list:
    """The README and every page of the manual (not its drafts)."""
    docs = ROOT / "docs"
    return [ROOT / "README.md", *sorted(p for p in docs.rglob("*.md")
                                        if "drafts" not in p.relative_to(docs).parts)]


def page_commands(page) -> list[tuple[str, list[str]]]:
    """("page:line", argv after `skinrender`) of each command line in an indented block
    or a fenced one."""
    found, fenced = [], False
    name = page.relative_to(ROOT)
    for number, line in enumerate(page.read_text().splitlines(), 1):
        if line.lstrip().startswith("```"):
            fenced = not fenced
            continue
        match = re.match(r"(?:    |\s*)skinrender (.*)", line) if fenced else \
            re.match(r"    skinrender (.*)", line)
        if match:
            found.append((f"{name}:{number}", shlex.split(match[1], comments=True)))
    return found


COMMANDS = [command for page in pages() for command in page_commands(page)]


def test_the_manual_shows_every_command():
    shown = {argv[0] for _, argv in COMMANDS}
    assert shown >= {*CHECKED, "info", "batch", "build-assets"}
    readme = {argv[0] for _, argv in page_commands(ROOT / "README.md")}
    assert readme >= {*CHECKED, "info", "batch"}


@pytest.fixture
def fresh_folder(tmp_path, monkeypatch):
    """A user's folder: the README's example files where it names them."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "examples").mkdir()
    shutil.copy(ROOT / "examples" / "batch.jsonl", tmp_path / "examples" / "batch.jsonl")
    shutil.copy(ROOT / "examples" / "scene.json", tmp_path / "examples" / "scene.json")
    (tmp_path / "examples" / "out").mkdir()
    shutil.copy(ROOT / "examples" / "batch.jsonl", tmp_path / "jobs.jsonl")   # "your manifest"
    (tmp_path / "out").mkdir()                                 # where its lines write
    (tmp_path / "backgrounds").mkdir()                         # a folder of images
    Image.new("RGB", (32, 24), (90, 140, 200)).save(tmp_path / "backgrounds" / "sky.png")
    shutil.copytree(ROOT / "assets" / "ogre", tmp_path / "path" / "to" / "folder")
    for files in CORPUS_FILES.values():
        for file in files:
            if (CORPUS / file).exists():
                shutil.copy(CORPUS / file, tmp_path / Path(file).name)
    return tmp_path


def needs_corpus(argv: list[str]) -> None:
    missing = [file for name, files in CORPUS_FILES.items() if name in argv
               for file in files if not (CORPUS / file).exists()]
    if missing:
        pytest.skip(f"{missing[0]} is not in ../shared/corpus")


@pytest.mark.parametrize("number, argv", [c for c in COMMANDS if c[1][0] in CHECKED],
                         ids=lambda v: v if isinstance(v, str) else " ".join(v))
def test_each_rendering_command_passes_its_checks(fresh_folder, number, argv, request):
    name, args = argv[0], argv[1:]
    buckets = {arg[len("s3://"):].split("/")[0] for arg in args if arg.startswith("s3://")}
    if buckets:          # a URL output: its bucket, on moto's S3 server (the checks write)
        s3 = request.getfixturevalue("s3")
        for bucket in buckets:
            with contextlib.suppress(s3.client.exceptions.BucketAlreadyOwnedByYou):
                s3.client.create_bucket(Bucket=bucket)
    before = sorted(p.name for p in fresh_folder.iterdir())
    check_job(Job(line=1, command=name, args=tuple(args), out=str(fresh_folder / args[-1]),
                  model="ogre"))
    assert sorted(p.name for p in fresh_folder.iterdir()) == before     # nothing written


@pytest.mark.parametrize("number, argv", [c for c in COMMANDS if c[1][0] == "info"],
                         ids=lambda v: v if isinstance(v, str) else " ".join(v))
def test_info_runs(fresh_folder, number, argv):
    needs_corpus(argv)
    result = CliRunner().invoke(main, argv)
    assert result.exit_code == 0, result.output
    assert "joints" in result.output


@pytest.mark.parametrize("number, argv", [c for c in COMMANDS if c[1][0] == "batch"],
                         ids=lambda v: v if isinstance(v, str) else " ".join(v))
def test_each_batch_line_reads_its_manifest_and_options(fresh_folder, number, argv):
    command = main.get_command(None, "batch")
    with command.make_context("skinrender batch", argv[1:]) as ctx:
        manifest = ctx.params["manifest"]
    jobs, errors = read_manifest(manifest)
    assert errors == [] and len(jobs) == 10


def test_the_readme_is_a_front_page():
    """At most 250 lines, and every page it links to is there."""
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= 250
    links = re.findall(r"\]\((docs/[^)#]+)\)", text)
    assert len(links) > 15
    for link in links:
        assert (ROOT / link).is_file(), link
