"""glTF skins: joint nodes and inverse bind matrices (identities where the file gives none)."""

from __future__ import annotations

import numpy as np

from ..model import Skin


def load_skins(doc) -> tuple[Skin, ...]:
    skins = []
    for i, skin in enumerate(doc.json.get("skins", [])):
        joints = np.asarray(skin["joints"], dtype=np.int64)
        if "inverseBindMatrices" in skin:
            matrices = np.asarray(doc.accessor(skin["inverseBindMatrices"]), dtype=np.float64)
            if len(matrices) < len(joints):
                raise doc.error(f"/skins/{i}/inverseBindMatrices", f"{len(matrices)} matrices "
                                f"for {len(joints)} joints")
            matrices = matrices[:len(joints)]
            singular = np.flatnonzero(np.abs(np.linalg.det(matrices)) < 1e-30)
            if singular.size:
                raise doc.error(f"/skins/{i}/inverseBindMatrices", f"matrix {int(singular[0])} "
                                "is singular (no inverse bind matrix is)")
        else:
            matrices = np.broadcast_to(np.eye(4), (len(joints), 4, 4)).copy()
        skins.append(Skin(joints=joints, inverse_bind=matrices, name=skin.get("name", "")))
    return tuple(skins)
