"""The magnitudes a glTF file may hold where they become places: positions, morph target
position deltas, node translations and scales (and matrices), inverse bind matrices,
and animated translations and scales. Beyond the folder format's limit of 1e12 they are
refused when the file is read, at the JSON pointer they come from, so that ``info``,
``pose`` and ``play`` agree on what loads (models from 1e-3 to 1e6 units work; numbers
near float32's largest, 3.4e38, would overflow once squared for the camera)."""

from __future__ import annotations

import numpy as np

from ..formats._text import MAX_COORDINATE


def check_magnitude(doc, values: np.ndarray, where: str, element: str) -> np.ndarray:
    """``values`` (K, ...) unchanged, or a FormatError at ``where`` naming the first
    ``element`` (its kind: "vertex", "key", "matrix") and value beyond the limit."""
    beyond = np.abs(np.asarray(values)) > MAX_COORDINATE
    if beyond.any():
        flat = beyond.reshape(len(beyond), -1) if beyond.ndim > 1 else beyond[:, None]
        k = int(np.argmax(flat.any(axis=1)))
        value = np.asarray(values)[k][beyond[k]].flat[0] if beyond.ndim > 1 else values[k]
        raise doc.error(where, f"{element} {k}: {float(value):g} is beyond the limit of "
                        f"{MAX_COORDINATE:g} in magnitude")
    return values
