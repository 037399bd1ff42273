"""A shot rendered by N worker processes, streamed to the writer in frame order.

Worker w renders frames w, w + N, w + 2N, ... with its own offscreen context (made in the
worker: an OpenGL context does not survive fork, so workers are spawned) and hands each
frame to the parent through its own short queue; the parent reads the queues in turn, so
frames reach the writer in order and at most N * QUEUE_FRAMES frames wait in memory.
Every worker frames the camera exactly as :func:`frames.render_frames` does, so the
frames are the same as with one process.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import queue
import signal

from .errors import SkinrenderError

QUEUE_FRAMES = 2
POLL_SECONDS = 0.5


def render_parallel(shot, writer, jobs: int = 2, progress=None) -> None:
    """Like :func:`pipeline.render_animation`, with ``jobs`` worker processes."""
    frames = shot.timeline.frames
    jobs = max(1, min(jobs, frames))
    context = multiprocessing.get_context("spawn")
    queues = [context.Queue(maxsize=QUEUE_FRAMES) for _ in range(jobs)]
    threads = _threads_per_worker(jobs)
    workers = [context.Process(target=_work, name=f"skinrender-render-{w}", daemon=True,
                               args=(shot, range(w, frames, jobs), threads, queues[w]))
               for w in range(jobs)]
    try:
        with _stop_signals_ignored():   # inherited: a worker is never interrupted starting
            for worker in workers:
                worker.start()
        for k in range(frames):
            writer.append(_receive(queues[k % jobs], workers[k % jobs], k))
            if progress is not None:
                progress(1)
    finally:
        for worker in workers:
            if worker.is_alive():
                worker.kill()      # they ignore SIGTERM (below)
            worker.join()


@contextlib.contextmanager
def _stop_signals_ignored():
    previous = {s: signal.signal(s, signal.SIG_IGN) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)


def _receive(source, worker, k: int):
    """Frame k from its worker, or the worker's error raised here."""
    while True:
        try:
            kind, payload = source.get(timeout=POLL_SECONDS)
        except queue.Empty:
            if not worker.is_alive():
                raise SkinrenderError(f"render worker {worker.name} stopped (exit code "
                                      f"{worker.exitcode}) before frame {k}") from None
            continue
        if kind == "error":
            raise SkinrenderError(payload)
        return payload


def _threads_per_worker(jobs: int) -> str | None:
    """llvmpipe's rasterizer threads per worker, so that workers share the cores."""
    if "LP_NUM_THREADS" in os.environ:
        return None
    return str(max(1, (os.cpu_count() or 1) // jobs))


def _work(shot, frame_numbers, threads, sink) -> None:
    """Worker body: render the given frames of the shot into ``sink``, in order."""
    # Ctrl-C in a terminal reaches the whole process group: only the parent decides to
    # stop (between frames), and then it kills the workers.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    if threads is not None:
        os.environ["LP_NUM_THREADS"] = threads
    try:
        from .frames import render_frames

        for frame in render_frames(shot, only=frame_numbers):
            sink.put(("frame", frame))
    except SkinrenderError as e:
        sink.put(("error", str(e)))
    except Exception as e:  # reported by the parent in one line; no traceback from here
        sink.put(("error", f"render worker failed: {type(e).__name__}: {e}"))
