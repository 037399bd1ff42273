"""Synthetic SMPL-family models and AMASS motions for the tests (scripts/synthetic_smpl.py,
numpy only), written once per session, and the smplx package's posed vertices for them
(tests/data/smpl/, made by scripts/smpl_fixtures.py with torch and smplx).

smplx rounds a model's arrays to float32 before it computes in float64 (its ``to_np``),
so its vertices differ from the exact float64 ones by about 1e-7 m: the promise is 1e-6.
"""

from __future__ import annotations

import importlib.util
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
FIXTURES = Path(__file__).resolve().parent / "data" / "smpl"
TOLERANCE = 1e-6        # metres


@lru_cache(maxsize=1)
def synthetic():
    """scripts/synthetic_smpl.py as a module."""
    spec = importlib.util.spec_from_file_location("synthetic_smpl",
                                                  ROOT / "scripts" / "synthetic_smpl.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def smplx_output(name: str, arrays: dict) -> dict:
    """A fixture's arrays, after checking that the generator still makes the model it
    was made from (a drifted generator is not a wrong forward pass)."""
    data = dict(np.load(FIXTURES / f"{name}.npz"))
    drifted = [key for key in ("v_template", "shapedirs", "posedirs")
               if not np.array_equal(data[f"check_{key}"], {
                   "v_template": arrays["v_template"][:3],
                   "shapedirs": arrays["shapedirs"][0, 0, :3],
                   "posedirs": arrays["posedirs"][0, 0, :3]}[key])]
    assert not drifted, (f"scripts/synthetic_smpl.py no longer makes the model of {name}.npz "
                         f"({drifted}): rerun scripts/smpl_fixtures.py")
    return data


@pytest.fixture(scope="session")
def people_files(tmp_path_factory):
    """Every synthetic file, laid out as the smplx package does: smplh/ (female seed 2,
    male 12), smplx/ (neutral 3, male 13), smpl/SMPL_NEUTRAL.pkl (chumpy-style), and the
    AMASS motions walk_smplh.npz (female) and walk_smplx.npz (male)."""
    folder = tmp_path_factory.mktemp("people")
    synthetic().write_all(folder)
    return folder
