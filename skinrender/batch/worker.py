"""What a batch worker process holds for its whole life: one OpenGL context, reused by
every job (:mod:`..rendering.contexts`), and the models it has loaded (:mod:`.cache`).
The local pool's processes and the Ray actors are both one of these."""

from __future__ import annotations

import contextlib
import dataclasses
import io
import os

from .cache import ModelCache
from .jobs import DONE, Job, Result, run_job
from .pictures import worker_picture


class Worker:
    """Runs jobs one after another in this process.

    backend: the batch's OpenGL backend ('auto' picks as a command does); threads:
    llvmpipe's rasterizer threads (so that the workers of a machine share its cores), or
    None to leave Mesa's default.
    """

    def __init__(self, backend: str = "auto", threads: int | None = None):
        if threads is not None and "LP_NUM_THREADS" not in os.environ:
            os.environ["LP_NUM_THREADS"] = str(threads)     # read when Mesa loads
        from ..rendering import choose_backend, contexts

        if backend != "auto":
            choose_backend(backend)
        contexts.keep()
        self.models = ModelCache()

    def run(self, job: Job) -> Result:
        """The job's Result; with the picture of its output where it asks for one (made
        here, in the context this worker keeps: :mod:`.pictures`)."""
        import socket

        result = run_job(job, self.models.load)
        if job.picture and result.status == DONE:
            with contextlib.redirect_stderr(io.StringIO()):  # its model's notes: told once
                result = dataclasses.replace(result, picture=worker_picture(job))
        result.node = socket.gethostname()
        return result

