"""``skinrender batch``: many renders from one manifest, by local workers or on Ray."""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import click

from .. import stopping
from .main import main
from .options import FiniteFloat
from .outputs import StorageOption

LOCAL_RAY = "local"     # --ray without an address


@main.command()
@click.argument("manifest", metavar="MANIFEST", required=False)
@click.option("--workers", "-w", type=click.IntRange(min=1), default=None,
              help="Worker processes (default: the cores here; with --ray, the cluster's "
                   "CPUs).")
@click.option("--ray", "ray_address", is_flag=False, flag_value=LOCAL_RAY, default=None,
              metavar="[ADDRESS]",
              help="Run the jobs as Ray actors: on a new local Ray, or on the cluster at "
                   "ADDRESS (host:port). Needs pip install 'skinrender[ray]'.")
@click.option("--gpus-per-worker", type=FiniteFloat(min=0), default=0.0, metavar="F",
              help="With --ray: ask Ray for this share of a GPU for each worker.")
@click.option("--report", "report_paths", multiple=True, metavar="REPORT.json|REPORT.html",
              help="Write every job's status, error, seconds and output here: as JSON, or "
                   "as a page with a picture of each output (.html). May be given twice.")
@click.option("--force", is_flag=True, help="Redo jobs whose output exists already.")
@click.option("--storage-option", "storage_options", type=StorageOption(), multiple=True,
              metavar="KEY=VALUE",
              help="An fsspec option for the URL outputs and reports (s3://...), given to "
                   "every job that writes one; may be given again.")
@click.option("--quiet", "-q", is_flag=True, help="No progress bar.")
def batch(manifest, workers, ray_address, gpus_per_worker, report_paths, force, quiet,
          storage_options):
    """Run the renders that MANIFEST lists, one JSON object a line, such as

    {"command": "play", "model": "fox.glb", "clip": "Run", "out": "fox/run.gif"}

    Jobs whose output exists are skipped (unless --force); the exit status is 1 if one
    failed.
    """
    manifest, ray_address = manifest_and_ray(manifest, ray_address)
    if gpus_per_worker and ray_address is None:
        raise click.UsageError("--gpus-per-worker is for --ray")
    check_reports(report_paths, manifest, storage_options)
    if ray_address is not None:
        from ..batch.ray_runner import ray_module

        ray_module()             # installed? (before the manifest is read)
    from ..batch.manifest import batch_backend, read_manifest

    jobs, errors = read_manifest(manifest, storage_options)
    if errors:
        for error in errors:
            click.echo(f"skinrender: error: {error}", err=True)
        plural = "s" if len(errors) > 1 else ""
        click.echo(f"skinrender: error: {manifest}: {len(errors)} invalid line{plural}; "
                   "nothing was run", err=True)
        click.get_current_context().exit(1)
    jobs = reported_jobs(jobs, report_paths, manifest)
    backend = batch_backend(jobs)
    runner = make_runner(ray_address, workers, gpus_per_worker, backend)
    tally = run_jobs(Path(manifest), jobs, runner, force, report_paths, quiet, backend,
                     storage_options)
    if tally.counts()["failed"]:
        click.get_current_context().exit(1)


REPORT_SUFFIXES = (".json", ".html")


def check_reports(paths: tuple[str, ...], manifest: Path, storage=()) -> None:
    """Each --report a .json or .html file in an existing folder (or at a URL whose store
    takes it), not the manifest."""
    from ..api.targets import check_output_folder
    from ..output.stores import is_url

    for path in paths:
        if Path(path).suffix.lower() not in REPORT_SUFFIXES:
            raise click.BadParameter(f"{path!r}: a report is a .json file or an .html page",
                                     param_hint="'--report'")
        if is_url(path):
            from ..api.stored import check_url

            check_url("report", path, storage)
            continue
        check_output_folder(path, "report")
        if os.path.exists(path) and os.path.samefile(path, manifest):
            raise click.BadParameter(f"{path!r} is the manifest", param_hint="'--report'")


def reported_jobs(jobs, report_paths: tuple[str, ...], manifest: Path):
    """The jobs, those whose picture is a render of their output asking their worker for
    it where an HTML report will show it; a report that is the manifest, a job's output
    or a file of a job's model refused (where the files land, links followed)."""
    import dataclasses

    from ..batch.manifest import report_problem
    from ..batch.pictures import rendered

    for path in report_paths:
        problem = report_problem(path, jobs, manifest)
        if problem is not None:
            raise click.BadParameter(problem, param_hint="'--report'")
    if not any(Path(path).suffix.lower() == ".html" for path in report_paths):
        return jobs
    return [dataclasses.replace(job, picture=True) if rendered(job) else job for job in jobs]


def manifest_and_ray(manifest: str | None, ray_address: str | None) -> tuple[Path, str | None]:
    """MANIFEST checked; ``--ray MANIFEST`` (click reads the manifest as the address) put
    right."""
    if manifest is None and ray_address not in (None, LOCAL_RAY) \
            and (ray_address.endswith(".jsonl") or os.path.isfile(ray_address)):
        manifest, ray_address = ray_address, LOCAL_RAY
    if manifest is None:
        raise click.UsageError("Missing argument 'MANIFEST'.")
    path = Path(manifest)
    if not path.is_file():
        what = "is a folder" if path.is_dir() else "does not exist"
        raise click.BadParameter(f"{manifest!r} {what}", param_hint="MANIFEST")
    return path, ray_address


def make_runner(ray_address: str | None, workers: int | None, gpus: float, backend: str):
    """Local workers, or Ray actors on a new local Ray or the cluster at the address."""
    if ray_address is None:
        from ..batch.pool import LocalPool

        return LocalPool(workers or os.cpu_count() or 1, backend)
    from ..batch.ray_runner import RayRunner

    return RayRunner(None if ray_address == LOCAL_RAY else ray_address, workers, backend,
                     gpus)


def run_jobs(manifest: Path, jobs, runner, force: bool, report_paths, quiet: bool,
             backend: str = "auto", storage=()):
    """Skip what is done, run the rest with one progress bar, write the reports."""
    from ..batch.jobs import FAILED, SKIPPED, Result, output_exists
    from ..batch.report import Tally, write_reports

    start = time.perf_counter()
    tally = Tally(jobs)
    todo = []
    for job in jobs:
        if not force and output_exists(job):
            tally.add(Result(job.line, job.out, SKIPPED))
        else:
            todo.append(job)
    show = not quiet and sys.stderr.isatty()
    told = set()
    interrupted = False
    try:
        with click.progressbar(length=len(todo), label=progress_label(tally),
                               file=sys.stderr, hidden=not show) as bar:
            def report(result) -> None:
                tally.add(result)
                for line in result.notes:
                    if line not in told:
                        told.add(line)
                        echo(line, show)
                if result.status == FAILED:
                    echo(f"skinrender: error: {manifest}:{result.line}: {result.error}", show)
                bar.label = progress_label(tally)
                bar.update(1)

            runner.run(todo, report)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        if report_paths:
            write_reports(report_paths, tally, manifest, time.perf_counter() - start, backend,
                          stopped=interrupted, storage=storage)
    click.echo(f"skinrender: batch: {tally.summary()} ({time.perf_counter() - start:.1f} s)",
               err=True)
    if interrupted:
        if tally.counts()["done"]:
            stopping.mark_written()     # so the message says that those outputs are kept
        raise KeyboardInterrupt
    return tally


def progress_label(tally) -> str:
    from ..batch.jobs import DONE, FAILED, NOT_RUN

    counts = tally.counts()        # the jobs left are those not run (skipped ones were)
    return f"batch: {counts[DONE]} done, {counts[FAILED]} failed, {counts[NOT_RUN]} left"


def echo(message: str, bar_shown: bool) -> None:
    """A line on stderr, above the progress bar when there is one."""
    click.echo(("\r\x1b[K" if bar_shown else "") + message, err=True)
