"""``skinrender batch --workers N``: the jobs run by N long-lived local worker processes.

Each worker (spawned: an OpenGL context does not survive fork) is a :class:`.Worker`: it
keeps its context and its loaded models from job to job. The parent gives each worker
one job at a time, preferring one whose model it has loaded, through the worker's own
queue, and reads the results from a common one. A worker that dies (a crash in a
driver, the OOM killer) has its job given to a new worker once; a second death fails it.

Stopping: Ctrl-C in a terminal reaches the whole process group, workers included, and a
SIGTERM to the parent is passed on to them. Each worker runs armed (:mod:`..stopping`):
the job in hand stops at its next safe point without publishing, or, if its output is
already going into place, finishes. The parent waits for that (at most
STOP_GRACE_SECONDS; a second Ctrl-C stops waiting) and kills what is left. Workers die
with the parent, even when it is killed outright.
"""

from __future__ import annotations

import multiprocessing
import os
import queue
import signal
import time
from dataclasses import dataclass

from .. import stopping
from ..errors import SkinrenderError
from ..parallel import threads_per_worker
from .jobs import FAILED, INTERRUPTED, Job, Queue, Result

POLL_SECONDS = 0.25
STOP_GRACE_SECONDS = 30.0


@dataclass
class _Slot:
    """One worker process, its task queue, the job it holds and the model it used last."""

    index: int
    process: multiprocessing.Process
    tasks: object
    job: Job | None = None
    last_model: str | None = None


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
        self._results = self._context.Queue()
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

    def _start(self, index: int) -> _Slot:
        tasks = self._context.Queue()
        process = self._context.Process(
            target=_serve, name=f"skinrender-batch-{index}", daemon=True,
            args=(os.getpid(), index, self.backend, self._threads, tasks, self._results))
        with stopping.deferred(), stopping.signals_held():
            process.start()
        return _Slot(index, process, tasks)

    def _give(self, slot: _Slot) -> None:
        if not self._queue:
            return
        job = self._queue.take(slot.last_model)
        self._attempts[job.line] = self._attempts.get(job.line, 0) + 1
        slot.job = job
        slot.tasks.put(job)

    def _step(self, slots: list[_Slot]) -> None:
        """Take one result, or after a quiet moment look for dead workers."""
        try:
            index, result = self._results.get(timeout=POLL_SECONDS)
        except queue.Empty:
            self._replace_dead(slots)
            return
        self._received(slots[index], result)
        self._give(slots[index])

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
        while True:
            try:
                index, result = self._results.get_nowait()
            except queue.Empty:
                return
            self._received(slots[index], result)
            if slots[index].process.is_alive():
                self._give(slots[index])

    def _stop(self, slots: list[_Slot]) -> None:
        """After a stop: let the jobs in hand end (see the module doc), reporting them."""
        for slot in slots:
            if slot.process.is_alive():
                slot.tasks.put(None)
                if slot.job is not None:
                    _signal(slot.process, signal.SIGTERM)
        deadline = time.monotonic() + STOP_GRACE_SECONDS
        try:
            while any(s.job for s in slots) and time.monotonic() < deadline:
                try:
                    index, result = self._results.get(timeout=POLL_SECONDS)
                except queue.Empty:
                    for slot in slots:
                        if slot.job is not None and not slot.process.is_alive():
                            self._received(slot, Result(slot.job.line, slot.job.out,
                                                        INTERRUPTED))
                    continue
                if not isinstance(result, str):
                    self._received(slots[index], result)
        except KeyboardInterrupt:             # a second stop: no more waiting
            pass
        for slot in slots:
            if slot.job is not None:
                self._received(slot, Result(slot.job.line, slot.job.out, INTERRUPTED))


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


def _serve(parent: int, index: int, backend: str, threads: int, tasks, results) -> None:
    """A worker process: run the jobs that come on ``tasks`` until None comes or a stop."""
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
            results.put((index, error_line(e)))
            return
        while not stopping.requested():
            job = tasks.get()
            if job is None:
                return
            result = worker.run(job)
            with stopping.deferred():           # a result is sent whole
                results.put((index, result))
                job = None
    except KeyboardInterrupt:
        if job is not None:
            results.put((index, Result(job.line, job.out, INTERRUPTED)))
    finally:
        stopping.hold_for_exit()
