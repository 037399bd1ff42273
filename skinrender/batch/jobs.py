"""One render of a batch: a command of the CLI with its arguments, run in a worker exactly
as the command line runs it, and what came of it."""

from __future__ import annotations

import contextlib
import io
import time
from dataclasses import dataclass, field
from pathlib import Path

COMMANDS = ("walk", "play", "pose", "export", "compare", "scene")
# statuses in a report
DONE, FAILED, SKIPPED, INTERRUPTED, NOT_RUN = "done", "failed", "skipped", "interrupted", "not run"


@dataclass(frozen=True)
class Job:
    """line: the manifest line; command: one of COMMANDS; args: its command line (the
    options, then ``--`` and OUT); out: OUT, absolute; model: the --model argument
    (which worker already has it loaded); annotations: the --annotations file, absolute,
    or None; by_view: whether --views puts the frames in view folders; folders: the
    output folders the job makes before it runs (:mod:`.folders`); picture: render a
    picture of the output after the job, for the HTML report (:mod:`.pictures`); writes:
    every file and frame pattern it writes (:mod:`..output.targets`), as its command
    tells them; reads: what it reads besides its model (a motion file, a joint or parts
    map, the background images), resolved; storage: the storage options of its URL
    outputs, (key, value) pairs."""

    line: int
    command: str
    args: tuple[str, ...]
    out: str
    model: str
    annotations: str | None = None
    by_view: bool = False
    folders: tuple[str, ...] = ()
    picture: bool = False
    writes: tuple = ()
    reads: tuple[str, ...] = ()
    storage: tuple = ()


@dataclass
class Result:
    """status: DONE, FAILED, SKIPPED, INTERRUPTED or NOT_RUN; error: the one-line error of a
    failed job; seconds: its time in the worker; attempts: workers it was given to;
    notes: what it told on stderr (the CLI's ``skinrender: note: ...`` lines); picture:
    for a job that asked for one, the PNG bytes of its output's picture or why there is
    none; node: the machine that ran it (a Ray node's name, else the host's name) and
    node_id (Ray's)."""

    line: int
    out: str
    status: str
    error: str | None = None
    seconds: float | None = None
    attempts: int = 0
    notes: list[str] = field(default_factory=list)
    picture: bytes | str | None = None
    node: str | None = None
    node_id: str | None = None
    files: list | None = None        # sent back from a Ray node (:mod:`.remote`)


def command(name: str):
    """The click command ``skinrender NAME``."""
    from ..cli import main

    return main.commands[name]


def run_job(job: Job, load_model=None) -> Result:
    """Run ``job`` here as ``skinrender COMMAND ARGS`` would, with ``load_model`` (a model
    cache's) in place of loading each model afresh. Errors become the CLI's one-line
    message; a stop (KeyboardInterrupt) is raised."""
    from .. import stopping
    from ..errors import numerical_failures
    from ..cli.options import LOADER
    from .folders import make_folders

    start = time.perf_counter()
    told = io.StringIO()
    error = None
    try:
        with contextlib.redirect_stderr(told), numerical_failures():
            stopping.check()
            make_folders(job.folders)
            cmd = command(job.command)
            with cmd.make_context(f"skinrender {job.command}", list(job.args)) as ctx:
                if load_model is not None:
                    ctx.meta[LOADER] = load_model
                cmd.invoke(ctx)
    except KeyboardInterrupt:
        raise
    except BaseException as e:       # noqa: B036  (click's Exit, SystemExit: a job's end too)
        if stopping.requested():
            raise KeyboardInterrupt from None
        error = error_line(e)
    seconds = time.perf_counter() - start
    return Result(job.line, job.out, FAILED if error else DONE, error, seconds,
                  notes=told.getvalue().splitlines())


def error_line(e: BaseException) -> str | None:
    """The one line that ``skinrender`` prints for this exception (less its prefix)."""
    import click

    from ..errors import SkinrenderError

    if isinstance(e, click.exceptions.Exit):
        return None if e.exit_code == 0 else f"exit status {e.exit_code}"
    if isinstance(e, click.UsageError):
        return e.format_message().rstrip(".")
    if isinstance(e, click.ClickException):
        return e.format_message()
    if isinstance(e, SkinrenderError):
        return str(e)
    if isinstance(e, MemoryError):
        from ..cli.main import out_of_memory_message

        return out_of_memory_message(e, "--workers")
    return f"internal error: {type(e).__name__}: {e}"


def output_exists(job: Job) -> bool:
    """Is the job's output there (a finished earlier run)? A file; a .gltf with its .bin;
    PNG frames (published whole) by their first frame (view 0's, with --views), and with
    their annotations where the job writes them (published last)."""
    from .remote import stored_output_exists

    stored = stored_output_exists(job)
    if stored is not None:
        return stored
    path = Path(job.out)
    if job.command in ("walk", "play", "scene"):
        from ..output.sequence import sequence_pattern

        if path.suffix.lower() not in (".gif", ".mp4", ".webm"):
            pattern = sequence_pattern(path)
            folder = pattern.parent / "view0" if job.by_view else pattern.parent
            frames = (folder / (pattern.name % 0)).is_file()
            return frames and (job.annotations is None or Path(job.annotations).is_file())
    if path.suffix.lower() == ".gltf":
        return path.is_file() and path.with_suffix(".bin").is_file()
    return path.is_file()


class Queue:
    """The jobs still to give out, each to a worker that has its model loaded if one has:
    ``take(last_model)`` prefers a job of the model that worker used last."""

    def __init__(self, jobs):
        from collections import OrderedDict, deque

        self._by_model: OrderedDict = OrderedDict()
        for job in jobs:
            self._by_model.setdefault(job.model, deque()).append(job)

    def __bool__(self) -> bool:
        return bool(self._by_model)

    def __len__(self) -> int:
        return sum(len(q) for q in self._by_model.values())

    def take(self, last_model: str | None = None) -> Job:
        model = last_model if last_model in self._by_model else next(iter(self._by_model))
        jobs = self._by_model[model]
        job = jobs.popleft()
        if not jobs:
            del self._by_model[model]
        return job

    def put_back(self, job: Job) -> None:
        """A job to run again, first."""
        from collections import deque

        self._by_model.setdefault(job.model, deque()).appendleft(job)
        self._by_model.move_to_end(job.model, last=False)

    def drain(self) -> list[Job]:
        jobs = [job for q in self._by_model.values() for job in q]
        self._by_model.clear()
        return jobs
