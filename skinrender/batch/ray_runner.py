"""``skinrender batch --ray [ADDRESS]``: the jobs run by Ray actors, on a local Ray or on a
cluster.

Each actor is a :class:`.Worker`, long-lived like a local one (its OpenGL context and its
models kept from job to job), asking Ray for one CPU and, with ``gpus``, that share of a
GPU. The driver gives each actor one job at a time, preferring one of the model it used
last. An actor on the driver's node writes the outputs to the paths the manifest gives,
and so does every actor for URL outputs (each writes to the store itself). An actor on
another node, which may share no folder with the driver, writes a job's local outputs
into a private folder of its node and sends the files back through Ray; the driver
writes them, each whole (:mod:`.remote`). The report names each job's node. An actor
that dies has its job given to a new actor once; a second death fails the job.

Stopping: a Ctrl-C reaches only the driver (Ray keeps its processes out of it). The jobs
in hand finish, for at most STOP_GRACE_SECONDS (a second Ctrl-C stops waiting), then the
actors are killed.
"""

from __future__ import annotations

import logging
import os
import signal
import time

from .. import stopping
from ..errors import SkinrenderError
from .jobs import FAILED, INTERRUPTED, Job, Queue, Result

POLL_SECONDS = 0.25
STOP_GRACE_SECONDS = 30.0
INSTALL = "pip install 'skinrender[ray]'"


def ray_module():
    """Ray, or an error that says how to install it."""
    try:
        import ray
    except ImportError:
        raise SkinrenderError(f"--ray needs Ray, an optional extra: {INSTALL}") from None
    return ray


class RayWorker:
    """The actor: a Worker, or the reason it could not be one (told to the driver)."""

    def __init__(self, backend: str, threads: int):
        from .jobs import error_line
        from .worker import Worker

        try:
            self.worker, self.broken = Worker(backend, threads), None
        except Exception as e:
            self.worker, self.broken = None, error_line(e)
        import ray

        self.node_id = ray.get_runtime_context().get_node_id()

    def run(self, job: Job, driver_node: str | None = None, folders: tuple = ()):
        """The job's Result, its ``node_id`` this actor's node; on a node that is not the
        driver's (``driver_node``), a job's local outputs come back as its ``files``
        (``folders``: the driver's existing folders that the job writes into)."""
        from .remote import collect, local_outputs, new_root, private_job

        if self.worker is None:
            return self.broken
        if driver_node is None or driver_node == self.node_id or not local_outputs(job):
            result = self.worker.run(job)
        else:
            root = new_root()
            try:
                result = self.worker.run(private_job(job, root, folders))
            finally:
                files = collect(root)
            result.out = job.out
            if result.error:
                result.error = result.error.replace(os.fspath(root), "")
            result.files = files
        result.node_id = self.node_id
        return result


class RayRunner:
    """Runs jobs as Ray actors: on a new local Ray (``address`` None) or on the cluster at
    ``address``; ``workers`` actors (default: the cluster's CPUs), each with ``gpus`` of
    a GPU."""

    def __init__(self, address: str | None, workers: int | None, backend: str = "auto",
                 gpus: float = 0.0):
        self.address, self.workers, self.backend, self.gpus = address, workers, backend, gpus

    def run(self, jobs: list[Job], report) -> None:
        """As :meth:`.LocalPool.run`."""
        if not jobs:
            return
        ray = ray_module()
        self._connect(ray)
        try:
            self._run(ray, jobs, report)
        finally:
            with stopping.deferred():
                self._shutdown(ray)

    def _shutdown(self, ray) -> None:
        """ray.shutdown(), a second sooner on a local Ray: its autoscaler monitor takes a
        second to end on SIGTERM, after which Ray's shutdown kills it anyway; in a Ray that
        lives as long as the batch it has nothing to finish, so it is killed first."""
        if self.address is None:
            worker_module = getattr(getattr(ray, "_private", None), "worker", None)
            node = getattr(worker_module, "_global_node", None)
            processes = getattr(node, "all_processes", {})
            for info in processes.get("monitor", []) if isinstance(processes, dict) else []:
                process = getattr(info, "process", None)
                try:
                    process.kill()
                    process.wait(timeout=2)
                except Exception:   # Ray's private layout changed: its shutdown does it
                    pass
        ray.shutdown()

    def _connect(self, ray) -> None:
        where = "start a local Ray" if self.address is None else \
            f"join the Ray cluster at {self.address}"
        # ray.init sets its own SIGTERM handler (exit at once); the batch's stop state
        # stays in charge: the jobs in hand end first.
        sigterm = signal.getsignal(signal.SIGTERM)
        if self.address is None:
            # Ray starts its workers at niceness 15, below every other process of the
            # machine; on a local Ray the actors are the batch's workers, and run as
            # local workers do (a machine doing other work slowed them down x1.7). The
            # local Ray's raylet reads this from the environment it starts in.
            os.environ.setdefault("RAY_worker_niceness", "0")
        try:
            with stopping.deferred():
                # "local": a new Ray, even where `ray start` left an address behind.
                ray.init(address=self.address or "local", log_to_driver=False,
                         logging_level=logging.WARNING,
                         **({} if self.address else {"include_dashboard": False}))
        except Exception as e:
            raise SkinrenderError(f"cannot {where}: {_first_line(e)}") from None
        finally:
            if sigterm is not None:
                signal.signal(signal.SIGTERM, sigterm)
        if self.gpus and ray.cluster_resources().get("GPU", 0) < self.gpus:
            self._shutdown(ray)
            raise SkinrenderError(f"--gpus-per-worker {self.gpus:g}: the Ray cluster has "
                                  f"{ray.cluster_resources().get('GPU', 0):g} GPUs")

    def _run(self, ray, jobs: list[Job], report) -> None:
        count = self.workers or max(1, int(ray.cluster_resources().get("CPU", 1)))
        count = min(count, len(jobs))
        options = dict(num_cpus=1, num_gpus=self.gpus, max_restarts=0, max_task_retries=0)
        actor = ray.remote(RayWorker).options(**options)
        self._ray, self._actor, self._report = ray, actor, report
        self._queue, self._attempts, self._flying = Queue(jobs), {}, {}
        self._driver_node = ray.get_runtime_context().get_node_id()
        self._node_names = {}
        self._actors = [self._new_actor() for _ in range(count)]
        self._last = [None] * count
        try:
            for index in range(count):
                self._give(index)
            while self._flying:
                stopping.check()
                ready, _ = ray.wait(list(self._flying), num_returns=1, timeout=POLL_SECONDS)
                for ref in ready:
                    self._received(ref)
        except KeyboardInterrupt:
            self._stop()
            raise
        finally:
            for handle in self._actors:
                ray.kill(handle)

    def _new_actor(self):
        # One llvmpipe thread: each actor has one CPU of its node.
        return self._actor.remote(self.backend, 1)

    def _give(self, index: int) -> None:
        if not self._queue:
            return
        job = self._queue.take(self._last[index])
        self._attempts[job.line] = self._attempts.get(job.line, 0) + 1
        from .remote import local_outputs

        folders = tuple(path for path in local_outputs(job) if os.path.isdir(path))
        self._flying[self._actors[index].run.remote(job, self._driver_node, folders)] = \
            (index, job)

    def _received(self, ref, give: bool = True) -> None:
        ray = self._ray
        index, job = self._flying.pop(ref)
        try:
            result = ray.get(ref)
        except (ray.exceptions.RayActorError, ray.exceptions.WorkerCrashedError) as e:
            self._died(index, job, e)
            return
        except ray.exceptions.RayError as e:
            result = Result(job.line, job.out, FAILED, _first_line(e))
        if isinstance(result, str):          # the actor could not start
            raise SkinrenderError(result)
        if result.files is not None:
            result = self._write_back(job, result)
        result.node = self._node_name(result.node_id)
        result.attempts = self._attempts[job.line]
        self._last[index] = job.model
        self._report(result)
        if give:
            self._give(index)

    def _write_back(self, job: Job, result: Result) -> Result:
        """Write the files an actor of another node sent back (a failed job's are
        dropped)."""
        from .jobs import DONE
        from .remote import write_back

        files, result.files = result.files, None
        if result.status == DONE:
            try:
                write_back(job, files)
            except SkinrenderError as e:
                result.status, result.error = FAILED, str(e)
        return result

    def _node_name(self, node_id: str | None) -> str | None:
        """A node's name (``ray start --node-name``, else its address)."""
        if node_id is not None and node_id not in self._node_names:
            for node in self._ray.nodes():
                self._node_names[node.get("NodeID")] = node.get("NodeName") or \
                    node.get("NodeManagerAddress")
        return self._node_names.get(node_id)

    def _died(self, index: int, job: Job, error) -> None:
        """An actor died with ``job``: a new actor, and the job again once."""
        self._ray.kill(self._actors[index])
        self._actors[index], self._last[index] = self._new_actor(), None
        if self._attempts[job.line] < 2:
            self._queue.put_back(job)
        else:
            self._report(Result(job.line, job.out, FAILED, "its Ray worker died twice "
                                f"({_first_line(error)})", attempts=2))
        self._give(index)

    def _stop(self) -> None:
        """After a stop: the jobs in hand finish (see the module doc), then the rest is
        reported as interrupted."""
        self._queue.drain()
        deadline = time.monotonic() + STOP_GRACE_SECONDS
        try:
            while self._flying and time.monotonic() < deadline:
                ready, _ = self._ray.wait(list(self._flying), num_returns=1,
                                          timeout=POLL_SECONDS)
                for ref in ready:
                    try:
                        self._received(ref, give=False)
                    except SkinrenderError:
                        pass
        except KeyboardInterrupt:             # a second stop: no more waiting
            pass
        for _index, job in self._flying.values():
            self._report(Result(job.line, job.out, INTERRUPTED))
        self._flying.clear()


def _first_line(error) -> str:
    lines = [line.strip() for line in str(error).splitlines() if line.strip()]
    return lines[0] if lines else type(error).__name__
