"""Shared fixtures: the golden-image comparison and paths to test data."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, settings
from hypothesis.database import DirectoryBasedExampleDatabase

ROOT = Path(__file__).resolve().parent.parent
GOLDEN = ROOT / "golden"
CORPUS = ROOT.parent / "shared" / "corpus"
FAILURES = ROOT / "test-output"

# Goldens are rendered with OSMesa (no multisampling, bit-identical run to run). The
# tolerance allows for another Mesa version's rasterization on silhouettes.
GOLDEN_RMS = 3.0          # root mean square difference, 0-255 scale
GOLDEN_THRESHOLD = 48     # a pixel "differs" when any channel is off by more than this
GOLDEN_SHARE = 0.005      # ... and at most this share of pixels may differ
GOLDEN_SIZE = (200, 150)

os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")

from .batch_helpers import batch_reference  # noqa: E402,F401  (a fixture of the batch tests)

# Hypothesis: `make test` and CI run the "ci" profile, the same examples on every run
# (derandomized, no example database, so no run depends on an earlier one); `make fuzz`
# runs the "fuzz" profile: many more examples from random seeds, failures remembered in
# .hypothesis/. Each example fuzzing finds goes into the tests as an explicit case.
_COMMON = dict(deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("ci", derandomize=True, database=None, max_examples=200,
                          print_blob=True, **_COMMON)
# The fuzz profile names its database: Hypothesis's own default is None on CI machines.
settings.register_profile("fuzz", derandomize=False, print_blob=True,
                          database=DirectoryBasedExampleDatabase(ROOT / ".hypothesis" / "examples"),
                          max_examples=int(os.environ.get("FUZZ_EXAMPLES", "10000")), **_COMMON)
settings.load_profile("ci")


def pytest_addoption(parser):
    parser.addoption("--update-golden", action="store_true",
                     help="rewrite the golden images in golden/ instead of comparing")


@pytest.fixture
def golden(request):
    """golden(name, image): compare an (H, W, 3) uint8 image with golden/NAME.png."""
    from PIL import Image

    update = request.config.getoption("--update-golden")

    def check(name: str, image: np.ndarray) -> None:
        path = GOLDEN / f"{name}.png"
        if update:
            GOLDEN.mkdir(exist_ok=True)
            Image.fromarray(image).save(path)
            return
        assert path.exists(), f"no golden image {path}; run pytest --update-golden"
        expected = np.asarray(Image.open(path).convert("RGB"))
        assert expected.shape == image.shape, \
            f"{name}: size {image.shape[1]}x{image.shape[0]}, golden {expected.shape[1]}x{expected.shape[0]}"
        diff = np.abs(image.astype(np.int16) - expected.astype(np.int16))
        rms = float(np.sqrt(np.mean(diff.astype(np.float64) ** 2)))
        share = float(np.mean(diff.max(axis=2) > GOLDEN_THRESHOLD))
        if rms > GOLDEN_RMS or share > GOLDEN_SHARE:
            FAILURES.mkdir(exist_ok=True)
            Image.fromarray(image).save(FAILURES / f"{name}.actual.png")
            Image.fromarray((255 - np.minimum(diff * 4, 255)).astype(np.uint8)).save(
                FAILURES / f"{name}.diff.png")
            pytest.fail(f"{name}: differs from {path}: RMS {rms:.2f} (limit {GOLDEN_RMS}), "
                        f"{share:.2%} of pixels off by > {GOLDEN_THRESHOLD} (limit "
                        f"{GOLDEN_SHARE:.2%}); see {FAILURES}/{name}.actual.png and .diff.png")

    return check


@pytest.fixture
def corpus_ogre():
    folder = CORPUS / "fast-ogre"
    if not (folder / "mesh.obj").exists():
        pytest.skip("../shared/corpus/fast-ogre is not here")
    return folder


@pytest.fixture(scope="session")
def compressed(tmp_path_factory):
    """Draco, meshopt and quantized versions of glTF files, made once per session
    (tests/compressed.py)."""
    from .compressed import Compressed

    return Compressed(tmp_path_factory.mktemp("compressed"))
