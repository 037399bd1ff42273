"""Reusable arrays for the encoders' temporaries, one set per thread.

A frame's ground-truth files pass through temporaries of a few megabytes each. Freed,
memory that size goes back to the system, and the next frame's arrays come from fresh
pages, which the kernel must fault in and zero; on the development machine (a small
virtual machine that zeroes every page it hands out, see docs/speed.md) that cost more
than the arithmetic: the KITTI flow's pixels took 3.8 ms of the writing thread a frame
in fresh memory and 1.5 ms in memory used before. Each writing thread keeps its own
arrays here and computes into them (``out=``), so a dataset's frames reuse the same pages.
"""

from __future__ import annotations

import threading

import numpy as np

_LOCAL = threading.local()


def scratch(name: str, shape: tuple, dtype) -> np.ndarray:
    """This thread's array ``name`` of ``shape`` and ``dtype``, contents undefined; the
    same memory on every call of the thread (grown when too small), so a caller must be
    done with it before asking for ``name`` again."""
    dtype = np.dtype(dtype)
    size = int(np.prod(shape, dtype=np.int64))
    arrays = _LOCAL.__dict__.setdefault("arrays", {})
    kept = arrays.get(name)
    if kept is None or kept.dtype != dtype or kept.size < size:
        kept = arrays[name] = np.empty(max(size, 1), dtype)
    return kept[:size].reshape(shape)
