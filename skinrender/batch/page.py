"""The batch report as one HTML page (``--report report.html``) that opens from disk.

A summary line (done, failed, skipped, ..., the batch's time), then one card per job in
manifest order: a picture of its output (:mod:`.pictures`), its status, line and time,
its output, its command line (as typed in the manifest's folder) and, for a failed job,
its one-line error. Self-contained: the CSS is inline, there is no script, no font or
file is fetched but the outputs themselves, which are linked by paths relative to the
page (percent-encoded), and the pictures the report makes are embedded as data: URIs.
Everything that comes from the manifest is HTML-escaped.
"""

from __future__ import annotations

import base64
import os
import shlex
from html import escape
from urllib.parse import quote

from .jobs import DONE, FAILED, INTERRUPTED, NOT_RUN, SKIPPED, Job, Result
from .pictures import Picture

STATUS_CLASS = {DONE: "done", FAILED: "failed", SKIPPED: "skipped",
                INTERRUPTED: "interrupted", NOT_RUN: "not-run"}

CSS = """
:root{--done:#1a7f37;--failed:#cf222e;--skipped:#57606a;--interrupted:#9a6700;
--not-run:#8c959f;--text:#1f2328;--muted:#59636e;--line:#d1d9e0;--page:#f3f5f7}
*{box-sizing:border-box}
body{margin:0;background:var(--page);color:var(--text);
font:15px/1.45 system-ui,-apple-system,"Segoe UI",Roboto,"Noto Sans","DejaVu Sans",sans-serif}
header{background:#fff;border-bottom:1px solid var(--line);padding:18px 28px 14px}
h1{margin:0 0 8px;font-size:19px;font-weight:600}
h1 .manifest{font-family:ui-monospace,"DejaVu Sans Mono",Menlo,monospace;font-weight:500;
font-size:16px;color:var(--muted);word-break:break-all}
.summary{margin:0;display:flex;flex-wrap:wrap;gap:8px;align-items:center}
.count{border-radius:999px;padding:2px 11px;font-weight:600;font-size:14px;color:#fff;
background:var(--c)}
.count.zero{background:none;color:var(--muted);box-shadow:inset 0 0 0 1px var(--line)}
.total{color:var(--muted);font-size:14px;margin-left:4px}
main{display:grid;grid-template-columns:repeat(auto-fill,minmax(290px,1fr));gap:18px;
padding:22px 28px 40px}
.card{background:#fff;border:1px solid var(--line);border-top:4px solid var(--c);
border-radius:8px;overflow:hidden;display:flex;flex-direction:column;min-width:0}
.done{--c:var(--done)}.failed{--c:var(--failed)}.skipped{--c:var(--skipped)}
.interrupted{--c:var(--interrupted)}.not-run{--c:var(--not-run)}
.picture{position:relative;display:flex;align-items:center;justify-content:center;
aspect-ratio:4/3;background:#fff;border-bottom:1px solid var(--line)}
div.picture{background:#eef1f4}
.picture img{position:absolute;inset:0;width:100%;height:100%;object-fit:contain}
.none{color:var(--muted);font-size:13px;padding:0 18px;text-align:center}
.failed .none{color:var(--failed)}
.info{padding:10px 12px 12px;display:flex;flex-direction:column;gap:7px;min-width:0}
.head{display:flex;align-items:center;gap:8px;font-size:13px;color:var(--muted)}
.status{background:var(--c);color:#fff;border-radius:4px;padding:1px 7px;font-size:11px;
font-weight:700;letter-spacing:.05em;text-transform:uppercase}
.time{margin-left:auto;font-variant-numeric:tabular-nums}
.out{font-weight:600;font-size:14px;overflow-wrap:anywhere}
.out a{color:inherit;text-decoration:none}.out a:hover{text-decoration:underline}
code{display:block;font:12px/1.45 ui-monospace,"DejaVu Sans Mono",Menlo,monospace;
background:#f6f8fa;border:1px solid #e4e8ec;border-radius:5px;padding:6px 8px;
white-space:pre-wrap;overflow-wrap:anywhere;color:#24292f}
.error{margin:0;color:#a40e26;background:#ffebe9;border:1px solid #ffcecb;border-radius:5px;
padding:6px 8px;font-size:13px;overflow-wrap:anywhere}
.notes{margin:0;color:var(--muted);font-size:12px;overflow-wrap:anywhere}
details{font-size:13px}summary{cursor:pointer;color:#0969da}
video{display:block;width:100%;margin-top:6px;border-radius:4px;background:#000}
"""


def page_html(jobs: list[Job], results: list[Result], pictures: list[Picture],
              manifest: str, seconds: float, counts: dict[str, int], page: str) -> str:
    """The page at path ``page`` (its links are relative to its folder)."""
    folder = os.path.dirname(os.path.abspath(page))
    manifest_folder = os.path.dirname(os.path.abspath(manifest))
    cards = "\n".join(card(job, result, picture, folder, manifest_folder)
                      for job, result, picture in zip(jobs, results, pictures))
    name = os.path.basename(manifest)
    return (f'<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
            f'<meta name="viewport" content="width=device-width, initial-scale=1">\n'
            f'<title>skinrender batch: {escape(name)}</title>\n<style>{CSS}</style>\n'
            f'</head>\n<body>\n<header>\n<h1>skinrender batch '
            f'<span class="manifest" title="{escape(os.path.abspath(manifest))}">'
            f'{escape(name)}</span></h1>\n{summary(counts, seconds)}\n</header>\n'
            f'<main>\n{cards}\n</main>\n</body>\n</html>\n')


def summary(counts: dict[str, int], seconds: float) -> str:
    """Done, failed and skipped always; interrupted and not run where there are any."""
    parts = []
    for status, n in counts.items():
        if n or status in (DONE, FAILED, SKIPPED):
            zero = "" if n else " zero"
            parts.append(f'<span class="count {STATUS_CLASS[status]}{zero}">{n} '
                         f'{escape(status)}</span>')
    total = sum(counts.values())
    parts.append(f'<span class="total">{total} job{"s" if total != 1 else ""} in '
                 f'{seconds:.1f} s</span>')
    return f'<p class="summary">{"".join(parts)}</p>'


def card(job: Job, result: Result, picture: Picture, folder: str, manifest_folder: str) -> str:
    status = result.status
    seconds = "" if result.seconds is None else f"{result.seconds:.2f} s"
    attempts = f" · {result.attempts} attempts" if result.attempts > 1 else ""
    node = f" · on {escape(result.node)}" if result.node else ""
    out = shown_path(job.out, manifest_folder)
    lines = [f'<article class="card {STATUS_CLASS[status]}" id="line-{job.line}">',
             picture_html(picture, job, folder),
             '<div class="info">',
             f'<div class="head"><span class="status">{escape(status)}</span>'
             f'<span>line {job.line}{attempts}{node}</span><span class="time">{seconds}</span>'
             '</div>',
             f'<div class="out"><a href="{href(job.out, folder)}">{escape(out)}</a></div>']
    if picture.video is not None:
        lines.append(f'<details><summary>play the video</summary><video src="'
                     f'{href(picture.video, folder)}" controls loop muted preload="none">'
                     f'</video></details>')
    lines.append(f'<code>{escape(command_line(job, manifest_folder))}</code>')
    if result.error:
        lines.append(f'<p class="error">{escape(result.error)}</p>')
    if result.notes:
        notes = "<br>".join(escape(note) for note in result.notes)
        lines.append(f'<p class="notes">{notes}</p>')
    lines += ["</div>", "</article>"]
    return "\n".join(lines)


def picture_html(picture: Picture, job: Job, folder: str) -> str:
    alt = escape(os.path.basename(os.path.normpath(job.out)), quote=True)
    if picture.file is not None:
        image = f'<img src="{href(picture.file, folder)}" alt="{alt}">'
    elif picture.png is not None:
        image = f'<img src="{data_uri(picture.png)}" alt="{alt}">'
    else:
        return f'<div class="picture"><span class="none">{escape(picture.note or "")}</span></div>'
    return f'<a class="picture" href="{href(job.out, folder)}">{image}</a>'


def href(path: str, folder: str) -> str:
    """``path`` as a URL relative to ``folder``: percent-encoded (a space, '#', '%', '?'
    or a non-ASCII letter is an octet of its UTF-8), then escaped for an attribute (a
    URL output as it is)."""
    from ..output.stores import is_url

    if is_url(path):
        return escape(path, quote=True)
    relative = os.path.relpath(os.path.normpath(path), folder).replace(os.sep, "/")
    return escape(quote(relative, safe="/", errors="surrogateescape"), quote=True)


def data_uri(png: bytes) -> str:
    return "data:image/png;base64," + base64.b64encode(png).decode("ascii")


def shown_path(path: str, manifest_folder: str) -> str:
    """A path as the manifest's folder sees it: relative inside it, else absolute (a URL
    as it is)."""
    from ..output.stores import is_url

    if is_url(path):
        return path
    normal = os.path.normpath(path)
    if os.path.commonpath([manifest_folder, normal]) == manifest_folder:
        shown = os.path.relpath(normal, manifest_folder)
        return shown + ("/" if path.endswith(("/", os.sep)) else "")
    return path


def command_line(job: Job, manifest_folder: str) -> str:
    """The job's command line as it runs from the manifest's folder (paths in it
    relative), quoted for a POSIX shell."""
    args = []
    after_options = False
    for arg in job.args:
        if after_options:
            args.append(shown_path(arg, manifest_folder))
            continue
        if arg == "--":
            after_options = True
        elif arg.startswith("--") and "=" in arg:
            name, value = arg.split("=", 1)
            if os.path.isabs(value):
                arg = f"{name}={shown_path(value, manifest_folder)}"
        args.append(arg)
    return shlex.join(["skinrender", job.command, *args])
