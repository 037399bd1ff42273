"""Draco, meshopt and quantized versions of glTF files, made by glTF-Transform's CLI
(package.json pins @gltf-transform/cli; scripts/gltf-transform-batch.mjs runs all the
commands in one node process) at test time, once per session, in a cache folder of the
session's tmp_path_factory; and KHR_meshopt_compression ones, the meshopt files with
their attribute streams encoded again in version 1 by meshoptimizer's own encoder
(scripts/meshopt-v1.mjs; glTF-Transform writes EXT only). Nothing generated is
committed. Tests skip, saying why, where node or the packages are missing."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import pytest

from .conftest import CORPUS, ROOT

BATCH_SCRIPT = ROOT / "scripts" / "gltf-transform-batch.mjs"
CLI_PACKAGE = ROOT / "node_modules" / "@gltf-transform" / "cli" / "package.json"
MESHOPT_SCRIPT = ROOT / "scripts" / "meshopt-v1.mjs"
MESHOPT_PACKAGE = ROOT / "node_modules" / "meshoptimizer" / "package.json"

# variant -> the glTF-Transform command and options that make it.
VARIANTS = {
    "draco": ("draco", {}),
    # --level high, the default: quantized, and filtered (OCTAHEDRAL normals, QUATERNION
    # rotations, EXPONENTIAL translations and scales).
    "meshopt": ("meshopt", {}),
    "meshopt-medium": ("meshopt", {"level": "medium"}),     # quantized, no filters
    "quantize": ("quantize", {}),                           # KHR_mesh_quantization alone
    # The meshopt file under KHR_meshopt_compression, attributes in the codec's version 1.
    "meshopt-khr": ("khr", {}),
}


def corpus_files() -> list[Path]:
    """The shared corpus's glTF files (both folders), or [] where it is absent."""
    files = []
    for folder in ("gltf", "gltf-motion"):
        root = CORPUS / folder
        files += sorted([*root.glob("*.glb"), *root.glob("*.gltf"), *root.glob("*/*.gltf")])
    return files


def require_gltf_transform() -> str:
    node = shutil.which("node")
    if node is None:
        pytest.skip("node is not installed: glTF-Transform cannot make the compressed files")
    if not CLI_PACKAGE.exists():
        pytest.skip("node_modules/@gltf-transform/cli is missing: run make setup (needs npm)")
    return node


def transform(jobs: list[tuple[Path, Path, str]]) -> None:
    """Run ``(source, output, variant)`` jobs in one node process (a "khr" variant's
    source: the meshopt file made of it, by a job before it)."""
    node = require_gltf_transform()
    commands = []
    for source, output, variant in jobs:
        command, options = VARIANTS[variant]
        output.parent.mkdir(parents=True, exist_ok=True)
        if command != "khr":
            commands.append([command, str(source), str(output), options])
    if commands:
        listing = jobs[0][1].parent / "jobs.json"
        listing.write_text(json.dumps(commands))
        result = subprocess.run([node, str(BATCH_SCRIPT), str(listing)], capture_output=True,
                                text=True, timeout=300, cwd=ROOT)
        assert result.returncode == 0, result.stderr
    pairs = [str(p) for source, output, variant in jobs if VARIANTS[variant][0] == "khr"
             for p in (output.parent.parent / "meshopt" / output.name, output)]
    if pairs:
        if not MESHOPT_PACKAGE.exists():
            pytest.skip("node_modules/meshoptimizer is missing: run make setup (needs npm)")
        result = subprocess.run([node, str(MESHOPT_SCRIPT), "khr", *pairs],
                                capture_output=True, text=True, timeout=300, cwd=ROOT)
        assert result.returncode == 0, result.stderr


class Compressed:
    """``get(source, variant)``: the file glTF-Transform makes of ``source``; every corpus
    file is made in every variant at the first call, in one batch."""

    def __init__(self, folder: Path):
        self.folder = folder
        self.made: dict[tuple[Path, str], Path] = {}

    def output(self, source: Path, variant: str) -> Path:
        stem = source.stem
        return self.folder / variant / f"{stem}.glb"

    def make(self, sources, variants=tuple(VARIANTS)) -> None:
        if "meshopt-khr" in variants and "meshopt" not in variants:
            variants = ("meshopt", *variants)             # what it is made of
        jobs = [(s, self.output(s, v), v) for s in sources for v in variants
                if (s, v) not in self.made]
        if jobs:
            transform(jobs)
            for source, output, variant in jobs:
                self.made[source, variant] = output

    def get(self, source: Path, variant: str) -> Path:
        if (source, variant) not in self.made:
            self.make(sorted(set(corpus_files()) | {source}))
        return self.made[source, variant]
