"""Which joints of a model take part in matching, and how messages name the model."""

from __future__ import annotations

import os

import numpy as np


def label(model) -> str:
    """A model's file name, for messages."""
    return os.path.basename(model.source.rstrip("/")) if model.source else model.name


def candidate_joints(model) -> np.ndarray:
    """(J,) the nodes that can be matched: the skins' joints; for a file without skins
    the nodes its clips animate, or else every node."""
    if model.skins:
        return model.joints
    animated = sorted({c.node for clip in model.clips for c in getattr(clip, "channels", ())
                       if c.path != "weights"})
    return np.asarray(animated if animated else range(len(model.skeleton)), dtype=np.int64)
