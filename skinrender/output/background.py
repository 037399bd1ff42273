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
        self._failure: BaseException | None = None
        self._queue = None
        self._thread = None
        if background:
            self._queue = queue.Queue(maxsize=self.QUEUE_FRAMES)
            self._thread = threading.Thread(target=self._drain, daemon=True,
                                            name=f"{type(self).__name__}-encoder")
            self._thread.start()

    def append(self, frame: np.ndarray) -> None:
        """Add one (H, W, 3) uint8 frame (kept, not copied: do not change it afterwards)."""
        self._raise_failure()
        if self._queue is None:
            self._write(frame)
        else:
            self._queue.put(frame)

    def close(self) -> None:
        """Encode what is queued, finish the file and move it to its final name."""
        self._join()
        self._raise_failure()
        self._finish()

    def abort(self) -> None:
        """Stop encoding and drop the temporary file."""
        if self._thread is not None and self._thread.is_alive():
            self._failure = self._failure or SkinrenderError("aborted")
            with contextlib.suppress(queue.Empty):
                while True:
                    self._queue.get_nowait()
        self._join()
        self._discard()

    def _join(self) -> None:
        if self._thread is not None and self._thread.is_alive():
            self._queue.put(None)
            self._thread.join()

    def _drain(self) -> None:
        while (frame := self._queue.get()) is not None:
            if self._failure is None:
                try:
                    self._write(frame)
                except BaseException as e:  # handed to the main thread at its next call
                    self._failure = e

    def _raise_failure(self) -> None:
        if self._failure is not None:
            raise self._failure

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
