"""People: parametric human bodies as models.

- ``--model human``: MakeHuman's body shaped by Anny's phenotypes and rigged with
  MakeHuman's standard rigs, built by skinrender's own numpy code from the CC0 data in the
  pinned ``anny`` wheel (:mod:`.fetch`, :mod:`.data`, :mod:`.anny`, :mod:`.population`,
  :mod:`.spec`, :mod:`.human_model`; see docs/people.md). Nothing here imports torch or
  Anny's code.
- SMPL, SMPL-H and SMPL-X body models the user has (:mod:`.body` reads and checks them,
  :mod:`.smpl` is their forward pass as the smplx package computes it,
  :mod:`.body_model` turns one into a skinrender Model with its pose correctives), and
  AMASS motions on them or on any other humanoid (:mod:`.motion`).
"""

from __future__ import annotations

import os
from pathlib import Path

BODY_SUFFIXES = (".npz", ".pkl")


def is_body_folder(path: Path) -> bool:
    """Whether a folder holds body model files, one per gender (and no model folder's
    mesh.obj)."""
    from .body import gender_files

    return not (path / "mesh.obj").exists() and bool(gender_files(path))


def load_people_file(path: str | os.PathLike):
    """A body model file or folder (a SMPL-family Model), or an AMASS motion file (a
    motion-only Model of kind "amass")."""
    from .body import body_from_arrays, gender_of_name, read_body
    from .body_model import body_model

    path = Path(path)
    if path.is_dir():
        return body_model(read_body(path))
    from ..files import read_bytes
    from ..formats.amass import is_amass, read_amass
    from ..formats.smpl_files import npz_keys, read_body_file

    data = read_bytes(path)
    # An archive without a body's v_template is read as a motion: its errors name
    # AMASS's keys.
    if data[:4] == b"PK\x03\x04" and (is_amass(keys := npz_keys(path, data))
                                       or "v_template" not in keys):
        from .motion import amass_model

        return amass_model(read_amass(path, data))
    return body_model(body_from_arrays(path, read_body_file(path, data),
                                       gender_of_name(path.name)))
