"""What came of a batch: every job's result, counted, and written as the reports: JSON
(``--report report.json``) or an HTML page (``--report report.html``, :mod:`.page`).

Each report is written when the batch ends, also when it was interrupted or failed,
atomically. The JSON one:

    {"manifest": "/abs/manifest.jsonl", "seconds": 12.5,
     "counts": {"done": 10, "failed": 1, "skipped": 2, "interrupted": 0, "not run": 0},
     "jobs": [{"line": 1, "command": "walk", "out": "/abs/out/a.gif", "status": "done",
               "error": null, "seconds": 1.92, "attempts": 1, "notes": [],
               "node": "10.0.0.7", "node_id": "5f1e..."}, ...]}

in the manifest's order; ``seconds`` is a job's time in its worker (null for a job that
did not run), ``attempts`` how many workers it was given to (2 after a worker died),
``node`` the machine that ran it (a Ray node's name, else the host's name; null for a
job that did not run) and ``node_id`` Ray's id of that node (null without Ray). A
report may be a URL (:mod:`..output.stores`).
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from .jobs import DONE, FAILED, INTERRUPTED, NOT_RUN, SKIPPED, Job, Result

STATUSES = (DONE, FAILED, SKIPPED, INTERRUPTED, NOT_RUN)


class Tally:
    """The results of ``jobs`` so far; a job without one has not run."""

    def __init__(self, jobs: list[Job]):
        self.jobs = jobs
        self.results: dict[int, Result] = {}
        self._counts = dict.fromkeys(STATUSES, 0)     # kept as results come: O(1) a job
        self._counts[NOT_RUN] = len(jobs)

    def add(self, result: Result) -> None:
        earlier = self.results.get(result.line)
        self._counts[NOT_RUN if earlier is None else earlier.status] -= 1
        self._counts[result.status] += 1
        self.results[result.line] = result

    def result(self, job: Job) -> Result:
        return self.results.get(job.line) or Result(job.line, job.out, NOT_RUN)

    def counts(self) -> dict[str, int]:
        return dict(self._counts)

    def summary(self) -> str:
        counts = self.counts()
        return ", ".join(f"{n} {status}" for status, n in counts.items()
                         if n or status in (DONE, FAILED))

    def as_json(self, manifest: Path, seconds: float) -> dict:
        rows = []
        for job in self.jobs:
            r = self.result(job)
            rows.append({"line": job.line, "command": job.command, "out": job.out,
                         "status": r.status, "error": r.error,
                         "seconds": None if r.seconds is None else round(r.seconds, 3),
                         "attempts": r.attempts, "notes": r.notes, "node": r.node,
                         "node_id": r.node_id})
        return {"manifest": str(manifest.resolve()), "seconds": round(seconds, 3),
                "counts": self.counts(), "jobs": rows}


def write_report(path: str | os.PathLike, document: dict, storage=()) -> None:
    """Write the JSON report (``storage``: the options of a URL's store)."""
    write_text(path, json.dumps(document, indent=1) + "\n", storage)


def write_reports(paths, tally: Tally, manifest: Path, seconds: float, backend: str = "auto",
                  stopped: bool = False, storage=()) -> None:
    """Write each report by its suffix (the JSON ones first: they cost nothing). The
    pictures of the HTML pages are made once; after a stop the batch renders none of its
    own (:mod:`.pictures`)."""
    pages = [path for path in paths if Path(path).suffix.lower() == ".html"]
    for path in paths:
        if path not in pages:
            write_report(path, tally.as_json(manifest, seconds), storage)
    if not pages:
        return
    from .page import page_html
    from .pictures import batch_renderer, job_picture

    render = None if stopped else batch_renderer(backend)
    results = [tally.result(job) for job in tally.jobs]
    pictures = [job_picture(job, result, render) for job, result in zip(tally.jobs, results)]
    for path in pages:
        write_text(path, page_html(tally.jobs, results, pictures, str(manifest), seconds,
                                   tally.counts(), str(path)), storage)


def write_text(path: str | os.PathLike, text: str, storage=()) -> None:
    """Write a report under a temporary name and rename it. Not an output of the batch's
    stop state: it is written after a stop too, saying what was left undone."""
    from ..output.atomic import cannot_write, discard, temporary_beside
    from ..output.stores import is_url

    if is_url(path):
        _put_text(path, text, storage)
        return
    tmp = temporary_beside(path)
    try:
        # A name that is no UTF-8 (a folder's, from the system) shows as U+FFFD; links
        # are percent-encoded from its bytes.
        tmp.write_text(text, encoding="utf-8", errors="replace")
        os.replace(tmp, path)
    except OSError as e:
        discard(tmp)
        raise cannot_write(path, e) from None


def _put_text(url: str, text: str, storage=()) -> None:
    """A report at a URL: one object, put whole from a local file."""
    import tempfile

    from ..output.stores import open_store, parent_url

    folder, name = parent_url(url)
    with tempfile.TemporaryDirectory(prefix="skinrender-report-") as staging:
        local = Path(staging) / "report"
        local.write_text(text, encoding="utf-8", errors="replace")
        open_store(folder, storage).put(local, name)
