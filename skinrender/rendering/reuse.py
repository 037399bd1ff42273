"""Frame-sized output arrays used again once nothing holds them.

A pass that reads back a few megabytes a frame into new arrays pays for new memory every
frame: the kernel faults each new page in and zeroes it (on the development machine, a
small virtual machine, some microseconds a page; see docs/speed.md), and the array
outside what the pass draws must be zeroed besides. :class:`ReusedArrays` hands an array
out again once its reference count says that nothing else refers to it (no frame, no
view, no memoryview: each holds a reference to the array that owns the memory), so a
run's readbacks land in pages the process already has; and it remembers the box each
array was last given, outside which the array is zero, so that only what the old box
covered outside the new one is zeroed. An array that the caller keeps is never written
again: it stays the caller's, and a new one takes its place. The caller hands its arrays
out read-only (:func:`hand_out`), so that no one changes an array that is then used
again on the belief that it is zero outside its box.
"""

from __future__ import annotations

import sys

import numpy as np

KEEP = 6        # arrays kept per output: a frame drawing, a writer's queue of 3, one writing


def _unheld() -> int | None:
    """What ``sys.getrefcount`` says, as :meth:`ReusedArrays.get` asks it, of an array that
    only the kept list refers to (on CPython 3.11, 2: the list's slot and the call's
    argument), measured on this interpreter; None on a free-threaded build, whose counts
    cannot tell (nothing is then used again)."""
    if hasattr(sys, "_is_gil_enabled") and not sys._is_gil_enabled():
        return None
    kept = [[np.empty(1), None]]
    for entry in kept:
        return sys.getrefcount(entry[0])
    return None


UNHELD = _unheld()


def zero_stale(array: np.ndarray, old, new) -> None:
    """Zero the pixels of ``array`` (H, W, ...) that box ``old`` covers and box ``new``
    does not (boxes (x0, y0, x1, y1); ``new`` None: nothing is kept)."""
    x0, y0, x1, y1 = old
    if new is None:
        array[y0:y1, x0:x1] = 0
        return
    nx0, ny0, nx1, ny1 = new
    array[y0:max(y0, min(y1, ny0)), x0:x1] = 0            # the old rows above the new box
    array[max(y0, min(y1, ny1)):y1, x0:x1] = 0            # and below it
    rows = slice(max(y0, ny0), max(max(y0, ny0), min(y1, ny1)))
    array[rows, x0:max(x0, min(x1, nx0))] = 0             # left of it in its rows
    array[rows, max(x0, min(x1, nx1)):x1] = 0             # right of it


class ReusedArrays:
    """Arrays of fixed shapes, handed out zero outside a box.

    shapes: name -> ((H, W, ...), dtype). :meth:`get` gives an array that is zero outside
    the box asked for, its contents inside undefined (the caller fills them)."""

    def __init__(self, shapes: dict, keep: int = KEEP):
        self.shapes, self.keep = shapes, keep
        self._kept: dict[str, list] = {name: [] for name in shapes}   # [array, box]

    def get(self, name: str, box) -> np.ndarray:
        """An array of output ``name``, 0 outside ``box`` (x0, y0, x1, y1; None: 0
        everywhere)."""
        kept = self._kept[name]
        for entry in kept:
            if UNHELD is not None and sys.getrefcount(entry[0]) == UNHELD:
                entry[0].flags.writeable = True
                if entry[1] is not None:
                    zero_stale(entry[0], entry[1], box)
                entry[1] = box
                return entry[0]
        shape, dtype = self.shapes[name]
        array = np.zeros(shape, dtype)
        if len(kept) < self.keep:
            kept.append([array, box])
        return array


def hand_out(arrays: dict) -> dict:
    """``arrays`` (name -> array from :meth:`ReusedArrays.get`, filled) as read-only views
    of themselves, made read-only too: numpy lets the owner of memory be made writable
    again (``flags.writeable = True``), not a view of a read-only array, so no one can
    write into memory that a later frame takes. A view holds its array, as the count
    in :meth:`ReusedArrays.get` needs."""
    out = {}
    for name, array in arrays.items():
        array.flags.writeable = False
        out[name] = array.view()
    return out
