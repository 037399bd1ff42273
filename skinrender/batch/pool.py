"""``skinrender batch --workers N``: the jobs run by N long-lived local worker processes.

Each worker (spawned: an OpenGL context does not survive fork) is a :class:`.Worker`: it
keeps its context and its loaded models from job to job. The parent gives each worker
one job at a time, preferring one whose model it has loaded, and reads its result,
through a pipe of its own. A worker that dies (a crash in a driver, the OOM killer) has
its job given to a new worker once; a second death fails it.

Pipes, not multiprocessing queues: a queue holds named semaphores, which spawn's
resource tracker process watches; killed, the tracker was started anew and printed a
traceback for each semaphore it had not seen (9 for a pool of two). With pipes it
watches nothing, and its relaunch warning (when a new worker is spawned after it died)
is dropped: there is nothing that could leak.

Stopping: Ctrl-C in a terminal reaches the whole process group, workers included, and a
SIGTERM to the parent is passed on to them. Each worker runs armed (:mod:`..stopping`):
the job in hand stops at its next safe point without publishing, or, if its output is
already going into place, finishes. The parent waits for that (at most
STOP_GRACE_SECONDS; a second Ctrl-C stops waiting) and kills what is left. Workers die
with the parent, even when it is killed outright.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import multiprocessing.connection
import os
import signal
import time
import warnings
from dataclasses import dataclass

from .. import stopping
from ..errors import SkinrenderError
from ..parallel import threads_per_worker
from .jobs import FAILED, INTERRUPTED, Job, Queue, Result

POLL_SECONDS = 0.25
STOP_GRACE_SECONDS = 30.0


@dataclass
class _Slot:
    """One worker process, the parent's end of its pipe (None once the worker closed
    it), the job it holds and the model it used last."""

    index: int
    process: multiprocessing.Process
    pipe: multiprocessing.connection.Connection | None
    job: Job | None = None
    last_model: str | None = None

    def send(self, message) -> None:
        """A job (or None: stop) to the worker; a worker gone is found by its death."""
        if self.pipe is not None:
            try:
                self.pipe.send(message)
            except OSError:       # BrokenPipeError: it died; _replace_dead takes it
                pass


class LocalPool:
    """Runs jobs in ``workers`` processes rendering through ``backend``."""

    def __init__(self, workers: int, backend: str = "auto"):
        self.workers = max(1, workers)
        self.backend = backend

    def run(self, jobs: list[Job], report) -> None:
        """Run every job, calling ``report(result)`` in this process as each ends. Raises
        KeyboardInterrupt on a stop, after reporting the jobs that ended meanwhile."""
        if not jobs:
            return
        self._context = multiprocessing.get_context("spawn")
        self._threads = threads_per_worker(min(self.workers, len(jobs)))
        self._queue, self._attempts, self._report = Queue(jobs), {}, report
        slots: list[_Slot] = []
        try:
            for index in range(min(self.workers, len(jobs))):
                slots.append(self._start(index))
            stopping.check()            # a stop that came while they started
            for slot in slots:
                self._give(slot)
            while any(slot.job for slot in slots):
                stopping.check()
                self._step(slots)
        except KeyboardInterrupt:
            self._stop(slots)
            raise
        finally:
            for slot in slots:
                if slot.process.is_alive():
                    slot.process.kill()
                slot.process.join()
                if slot.pipe is not None:
                    slot.pipe.close()

    def _start(self, index: int) -> _Slot:
        ours, theirs = self._context.Pipe()
        process = self._context.Process(
            target=_serve, name=f"skinrender-batch-{index}", daemon=True,
            args=(os.getpid(), self.backend, self._threads, theirs))
        with stopping.deferred(), stopping.signals_held(), warnings.catch_warnings():
            warnings.filterwarnings("ignore", "resource_tracker: process died",
                                    UserWarning)
            process.start()
        theirs.close()                    # the worker's end: only the worker holds it now
        return _Slot(index, process, ours)

    def _give(self, slot: _Slot) -> None:
        if not self._queue:
            return
        job = self._queue.take(slot.last_model)
        self._attempts[job.line] = self._attempts.get(job.line, 0) + 1
        slot.job = job
        slot.send(job)

    def _step(self, slots: list[_Slot]) -> None:
        """Take the results that came, or after a quiet moment look for dead workers."""
        came = _results(slots, POLL_SECONDS)
        if not came:
            self._replace_dead(slots)
            return
        for slot, result in came:
            self._received(slot, result)
            self._give(slot)

    def _received(self, slot: _Slot, result) -> None:
        if isinstance(result, str):          # the worker could not start
            raise SkinrenderError(result)
        result.attempts = self._attempts.get(result.line, 1)
        slot.last_model, slot.job = slot.job.model, None
        self._report(result)

    def _replace_dead(self, slots: list[_Slot]) -> None:
        for slot in slots:
            if slot.job is None or slot.process.is_alive():
                continue
            self._drain(slots)                # its result may have come just before
            if slot.job is None:
                continue
            job, code = slot.job, slot.process.exitcode
            slot.process.join()
            if slot.pipe is not None:
                slot.pipe.close()
            _remove_stale(job)
            if self._attempts[job.line] < 2:
                self._queue.put_back(job)
            else:
                self._report(Result(job.line, job.out, FAILED, f"its worker died twice "
                                    f"({_exit_text(code)})", attempts=2))
            replacement = self._start(slot.index)
            slots[slot.index] = replacement
            self._give(replacement)

    def _drain(self, slots: list[_Slot]) -> None:
        while came := _results(slots, 0):
            for slot, result in came:
                self._received(slot, result)
                if slot.process.is_alive():
                    self._give(slot)

    def _stop(self, slots: list[_Slot]) -> None:
        """After a stop: let the jobs in hand end (see the module doc), reporting them."""
        for slot in slots:
            if slot.process.is_alive():
                slot.send(None)
                if slot.job is not None:
                    _signal(slot.process, signal.SIGTERM)
        deadline = time.monotonic() + STOP_GRACE_SECONDS
        try:
            while any(s.job for s in slots) and time.monotonic() < deadline:
                came = _results(slots, POLL_SECONDS)
                if not came:
                    for slot in slots:
                        if slot.job is not None and not slot.process.is_alive():
                            self._received(slot, Result(slot.job.line, slot.job.out,
                                                        INTERRUPTED))
                    continue
                for slot, result in came:
                    if not isinstance(result, str) and slot.job is not None:
                        self._received(slot, result)
        except KeyboardInterrupt:             # a second stop: no more waiting
            pass
        for slot in slots:
            if slot.job is not None:
                self._received(slot, Result(slot.job.line, slot.job.out, INTERRUPTED))


def _results(slots: list[_Slot], timeout: float) -> list[tuple[_Slot, object]]:
    """(slot, what its worker sent) for each worker that sent something within
    ``timeout`` seconds; a worker's pipe that closed (it ended) is closed here too."""
    pipes = {slot.pipe: slot for slot in slots if slot.pipe is not None}
    came = []
    for pipe in multiprocessing.connection.wait(list(pipes), timeout):
        slot = pipes[pipe]
        try:
            came.append((slot, pipe.recv()))
        except (EOFError, OSError):        # it died: its death is seen by _replace_dead
            pipe.close()
            slot.pipe = None
    return came


def _remove_stale(job: Job) -> None:
    """The temporary file a dead worker left beside its output (the next run to the
    same path would remove it too)."""
    from ..output import remove_stale

    remove_stale(job.out)


def _signal(process, signum) -> None:
    try:
        os.kill(process.pid, signum)
    except (ProcessLookupError, TypeError):
        pass


def _exit_text(code: int | None) -> str:
    if code is not None and code < 0:
        try:
            return f"killed by {signal.Signals(-code).name}"
        except ValueError:
            return f"killed by signal {-code}"
    return f"exit code {code}"


def _serve(parent: int, backend: str, threads: int, pipe) -> None:
    """A worker process: run the jobs that come through ``pipe``, each result sent back
    on it, until None comes, the parent is gone or a stop."""
    from ..parallel import _die_with    # the --jobs workers' own: end when the parent ends

    _die_with(parent)
    stopping.arm()
    # A terminal's Ctrl-C reaches the whole process group; the parent then sends the busy
    # workers SIGTERM. Only that one counts here: a second stop signal would raise at once,
    # wherever the job is (inside OpenGL calls too).
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if hasattr(signal, "pthread_sigmask"):      # held since the parent started us
        signal.pthread_sigmask(signal.SIG_UNBLOCK, stopping.SIGNALS)
    job = None
    try:
        from .jobs import error_line
        from .worker import Worker

        try:
            worker = Worker(backend, threads)
        except Exception as e:
            pipe.send(error_line(e))
            return
        while not stopping.requested():
            try:
                job = pipe.recv()
            except EOFError:                    # the parent closed its end
                return
            if job is None:
                return
            result = worker.run(job)
            with stopping.deferred():           # a result is sent whole
                pipe.send(result)
                job = None
    except KeyboardInterrupt:
        if job is not None:
            with contextlib.suppress(OSError):
                pipe.send(Result(job.line, job.out, INTERRUPTED))
    finally:
        stopping.hold_for_exit()
