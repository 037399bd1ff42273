"""glTF skins: joint nodes and inverse bind matrices (identities where the file gives none)."""

from __future__ import annotations

import numpy as np

from ..model import Skin
from .limits import check_magnitude


def load_skins(doc) -> tuple[Skin, ...]:
    skins = []
    for i, skin in enumerate(doc.json.get("skins", [])):
        joints = np.asarray(skin["joints"], dtype=np.int64)
        if "inverseBindMatrices" in skin:
            matrices = np.asarray(doc.accessor(skin["inverseBindMatrices"]), dtype=np.float64)
            if len(matrices) < len(joints):
                raise doc.error(f"/skins/{i}/inverseBindMatrices", f"{len(matrices)} matrices "
                                f"for {len(joints)} joints")
            matrices = check_magnitude(doc, matrices[:len(joints)],
                                       f"/skins/{i}/inverseBindMatrices", "matrix")
            singular = np.flatnonzero(np.abs(np.linalg.det(matrices)) < 1e-30)
            if singular.size:
                raise doc.error(f"/skins/{i}/inverseBindMatrices", f"matrix {int(singular[0])} "
                                "is singular (no inverse bind matrix is)")
        else:
            matrices = np.broadcast_to(np.eye(4), (len(joints), 4, 4)).copy()
        skins.append(Skin(joints=joints, inverse_bind=matrices, name=skin.get("name", "")))
    return tuple(skins)


def skeleton_hints(doc, parents: np.ndarray) -> list[str]:
    """A notice per skin whose ``skeleton`` is not an ancestor of (or) every joint: the
    field is only a hint, which three.js and Blender ignore, and so does skinrender.
    parents: (N,) every node's parent, -1 for roots."""
    notices = []
    for s, skin in enumerate(doc.json.get("skins", [])):
        root = skin.get("skeleton")
        if root is None:
            continue
        for joint in skin["joints"]:
            n = joint
            while n >= 0 and n != root:
                n = int(parents[n])
            if n < 0:
                notices.append(f"/skins/{s}/skeleton: node {root} is not a common root of the "
                               f"skin's joints (joint node {joint} is not under it); ignored, "
                               "as three.js and Blender do")
                break
    return notices
