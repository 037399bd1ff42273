"""The frame writers' common shape: append(frame), close(), abort(), with the encoding in
a background thread fed by a short queue, so that it overlaps rendering (numpy, Pillow
and libav release the GIL) while memory stays flat in the number of frames."""

from __future__ import annotations

import contextlib
import os
import queue
import threading
from pathlib import Path

import numpy as np

from ..errors import SkinrenderError
from .atomic import cannot_write


class Worker:
    """One thread that calls ``work(job)`` on each job put, in order, behind a queue of
    ``size`` jobs. A failure in it (a full disk, say) is kept, the jobs after it dropped,
    and raised in the caller at its next put() or at finish()."""

    def __init__(self, work, name: str, size: int = 3):
        self._work = work
        self._failure: BaseException | None = None
        self._queue = queue.Queue(maxsize=size)
        self._thread = threading.Thread(target=self._drain, daemon=True, name=name)
        self._thread.start()

    def put(self, job) -> None:
        self.raise_failure()
        self._queue.put(job)

    def finish(self) -> None:
        """Wait for the jobs queued, then raise what failed."""
        self._join()
        self.raise_failure()

    def abort(self) -> None:
        """Drop the jobs not yet begun and wait for the one under way."""
        if self._thread.is_alive():
            self._failure = self._failure or SkinrenderError("aborted")
            with contextlib.suppress(queue.Empty):
                while True:
                    self._queue.get_nowait()
        self._join()

    def raise_failure(self) -> None:
        if self._failure is not None:
            raise self._failure

    def _join(self) -> None:
        if self._thread.is_alive():
            self._queue.put(None)
            self._thread.join()

    def _drain(self) -> None:
        while (job := self._queue.get()) is not None:
            if self._failure is None:
                try:
                    self._work(job)
                except BaseException as e:  # handed to the main thread at its next call
                    self._failure = e


class BackgroundWriter:
    """Base of the streaming writers. A subclass supplies ``_write_frame(frame)``,
    ``_finish()`` (complete and publish the file) and ``_discard()`` (drop it).

    A failure in the thread (a full disk, say) is raised in the caller at its next
    append() or close(). A subclass calls ``__init__`` last, once its file is open, so
    that a failure to open leaves no thread behind.
    """

    QUEUE_FRAMES = 3

    def __init__(self, path: str | os.PathLike, background: bool = True):
        self.path = Path(path)
        self._worker = Worker(self._write, f"{type(self).__name__}-encoder",
                              self.QUEUE_FRAMES) if background else None

    def append(self, frame: np.ndarray) -> None:
        """Add one (H, W, 3) uint8 frame (kept, not copied: do not change it afterwards)."""
        if self._worker is None:
            self._write(frame)
        else:
            self._worker.put(frame)

    def close(self) -> None:
        """Encode what is queued, finish the file and move it to its final name."""
        if self._worker is not None:
            self._worker.finish()
        self._finish()

    def abort(self) -> None:
        """Stop encoding and drop the temporary file."""
        if self._worker is not None:
            self._worker.abort()
        self._discard()

    def _write(self, frame: np.ndarray) -> None:
        try:
            self._write_frame(frame)
        except OSError as e:                # a full disk, say: one line, not a traceback
            raise cannot_write(self.path, e) from None

    def _write_frame(self, frame: np.ndarray) -> None:
        raise NotImplementedError

    def _finish(self) -> None:
        raise NotImplementedError

    def _discard(self) -> None:
        raise NotImplementedError
