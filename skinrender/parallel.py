"""A shot rendered by N worker processes, streamed to the writer in frame order.

Worker w renders frames w, w + N, w + 2N, ... with its own offscreen context (made in the
worker: an OpenGL context does not survive fork, so workers are spawned) and hands each
frame (each of its views, with what the dataset outputs ask for) to the parent through its
own short queue; the parent reads the queues in turn, so frames reach the writer in order
and at most N * QUEUE_FRAMES views of frames wait in memory.
Every worker frames the camera exactly as :func:`frames.render_frames` does, so the
frames are the same as with one process.

Stop signals: only the parent decides to stop (between frames, see :mod:`.stopping`),
then it kills the workers. A signal that comes while workers start is held, not lost:
the parent blocks the stop signals while it starts them, so that it takes a pending one
right after and the workers inherit the blocked mask until they set their own handling
(Ctrl-C ignored, SIGTERM ends a worker). A worker dies with its parent, even when the
parent was killed outright.
"""

from __future__ import annotations

import ctypes
import multiprocessing
import multiprocessing.connection
import os
import queue
import signal
import threading

from . import stopping
from .errors import SkinrenderError, numerical_failures

QUEUE_FRAMES = 2
POLL_SECONDS = 0.5


def render_parallel(shot, jobs: int = 2, extras=None, info=None):
    """Yield the shot's Frames in order, as :func:`frames.render_frames` does (``info``
    handed to each), rendered by ``jobs`` worker processes; closing the generator ends
    them."""
    from .scene.frames import NO_EXTRAS

    extras = NO_EXTRAS if extras is None else extras
    frames = shot.timeline.frames
    views = shot.view.count
    jobs = max(1, min(jobs, frames))
    context = multiprocessing.get_context("spawn")
    queues = [context.Queue(maxsize=QUEUE_FRAMES) for _ in range(jobs)]
    threads = None if "LP_NUM_THREADS" in os.environ else str(threads_per_worker(jobs))
    workers = [context.Process(target=_work, name=f"skinrender-render-{w}", daemon=True,
                               args=(os.getpid(), shot, range(w, frames, jobs), extras,
                                     info, threads, queues[w], w == 0))
               for w in range(jobs)]
    started = []
    try:
        with stopping.deferred(), stopping.signals_held():
            for worker in workers:
                worker.start()
                started.append(worker)
        stopping.check()           # a stop that came while they started
        for k in range(frames):
            for _ in range(views):
                yield _receive(queues[k % jobs], workers[k % jobs], k)
    finally:
        for worker in started:
            if worker.is_alive():
                worker.kill()
            worker.join()


def _receive(source, worker, k: int):
    """Frame k (one of its views) from its worker, or the worker's error raised here."""
    while True:
        try:
            kind, payload = source.get(timeout=POLL_SECONDS)
        except queue.Empty:
            if not worker.is_alive():
                stopping.check()
                if worker.exitcode in (-signal.SIGINT, -signal.SIGTERM):
                    raise KeyboardInterrupt from None    # someone stopped the worker
                raise SkinrenderError(f"render worker {worker.name} stopped (exit code "
                                      f"{worker.exitcode}) before frame {k}") from None
            continue
        if kind == "error":
            raise SkinrenderError(payload)
        if kind == "memory":
            raise MemoryError(payload)
        return payload


def threads_per_worker(workers: int) -> int:
    """llvmpipe's rasterizer threads for each of ``workers`` processes, so that they share
    the machine's cores (also the batch's local workers)."""
    return max(1, (os.cpu_count() or 1) // workers)


def _work(parent: int, shot, frame_numbers, extras, info, threads, sink,
          tell: bool) -> None:
    """Worker body: render the given frames of the shot (every view, with ``extras``)
    into ``sink``, in order; the first worker alone tells the renderer's notes (``tell``),
    which one process would tell once."""
    _die_with(parent)
    # Ctrl-C in a terminal reaches the whole process group: only the parent decides to
    # stop (between frames), and then it kills the workers.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if hasattr(signal, "pthread_sigmask"):      # held since the parent started us
        signal.pthread_sigmask(signal.SIG_UNBLOCK, stopping.SIGNALS)
    if threads is not None:
        os.environ["LP_NUM_THREADS"] = threads
    try:
        from .scene.frames import render_frames

        if not tell:
            from .rendering.parts import keep_notes_quiet

            keep_notes_quiet()

        with numerical_failures():      # as in the parent's command (cli.main)
            for frame in render_frames(shot, only=frame_numbers, extras=extras, info=info):
                sink.put(("frame", frame))
    except SkinrenderError as e:
        sink.put(("error", str(e)))
    except MemoryError as e:
        sink.put(("memory", str(e)))
    except Exception as e:  # reported by the parent in one line; no traceback from here
        sink.put(("error", f"render worker failed: {type(e).__name__}: {e}"))


PR_SET_PDEATHSIG = 1


def _die_with(parent: int) -> None:
    """End this process when ``parent`` ends, even by SIGKILL (a worker left behind would
    block on its full queue for ever): Linux's parent-death signal, elsewhere a thread
    that waits for the parent's end."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        armed = libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) == 0
    except (OSError, AttributeError):
        armed = False
    if not armed:
        sentinel = multiprocessing.parent_process().sentinel
        threading.Thread(target=_exit_when_ready, args=(sentinel,), daemon=True).start()
    if os.getppid() != parent:       # it ended before we asked
        os._exit(1)


def _exit_when_ready(sentinel) -> None:
    multiprocessing.connection.wait([sentinel])
    os._exit(1)
