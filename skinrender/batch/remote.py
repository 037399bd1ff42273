"""A batch's outputs that are not written in place: URL outputs and shards
(:mod:`..api.stored`), found done by their objects for a resume; and a Ray job whose
node shares no folder with the driver, its local outputs written on that node into a
private folder and sent back through Ray for the driver to write
(:func:`private_job`, :func:`collect`, :func:`write_back`)."""

from __future__ import annotations

import os
import shutil
import tempfile
from dataclasses import replace
from pathlib import Path

from ..output.stores import is_url, open_store, parent_url



def option_value(job, name: str) -> str | None:
    """The value of ``--name=VALUE`` in a job's command line."""
    for arg in job.args:
        if arg == "--":
            break
        if arg.startswith(f"--{name}="):
            return arg.split("=", 1)[1]
    return None


def _exists(where: str, storage) -> bool:
    if not is_url(where):
        return os.path.isfile(where)
    folder, name = parent_url(where)
    return open_store(folder, storage).exists(name)


def stored_first(job) -> str | None:
    """Where the object is that says a walk's or play's URL or shard output is there: the
    one object, the first frame (view 0's), or the shards' index; None for an output
    written in place."""
    from ..api.stored import is_shards
    from ..output.shards import index_name

    if job.command not in ("walk", "play") or not (is_url(job.out) or is_shards(job.out)):
        return None
    folder, _, name = job.out.rpartition("/")
    if is_shards(job.out):
        return f"{folder}/{index_name(name)}"
    if os.path.splitext(name)[1].lower() in (".gif", ".mp4", ".webm"):
        return job.out
    if "%" not in name:
        folder, name = job.out.rstrip("/"), "frame_%04d.png"
    view = "/view0" if job.by_view else ""
    return f"{folder}{view}/{name % 0}"


def stored_bytes(job) -> bytes:
    """The bytes of :func:`stored_first`'s object (for the HTML report's picture)."""
    folder, name = parent_url(stored_first(job))
    return open_store(folder, job.storage).read(name)


def stored_output_exists(job) -> bool | None:
    """For a walk or play whose OUT is a URL or shards: is it there (its first frame, or
    the shards' index, or the one object, and the annotations where it writes them)?
    None for an output written in place."""
    first = stored_first(job)
    if first is None:
        return None
    annotations = option_value(job, "annotations")
    if annotations is not None and not _exists(annotations, job.storage):
        return False
    return _exists(first, job.storage)


# ---- Ray nodes without a shared folder

def local_outputs(job) -> list[str]:
    """The local paths a job names as outputs: OUT, --annotations, --coco (absolute)."""
    paths = [job.out, option_value(job, "annotations"), option_value(job, "coco")]
    return [path for path in paths if path is not None and not is_url(path)]


def private_job(job, root: Path, folders: tuple[str, ...]) :
    """``job`` with its local outputs under ``root`` (``/a/out/x.gif`` ->
    ``ROOT/a/out/x.gif``): its folders made there, and those given (the existing
    folders of the driver that it writes into, such as a PNG sequence's)."""
    def moved(path: str) -> str:
        return os.fspath(root) + path if os.path.isabs(path) and not is_url(path) else path

    outputs = local_outputs(job)
    args = []
    for arg in job.args:
        for path in outputs:
            if arg == path:
                arg = moved(path)
            elif arg.endswith("=" + path):
                arg = arg[:-len(path)] + moved(path)
        args.append(arg)
    made = tuple(moved(f) for f in job.folders) + tuple(moved(f) for f in folders)
    made += tuple(moved(os.path.dirname(path.rstrip("/"))) for path in outputs)
    return replace(job, args=tuple(args), out=moved(job.out),
                   folders=tuple(dict.fromkeys(made)))


def new_root() -> Path:
    return Path(tempfile.mkdtemp(prefix="skinrender-node-"))


def collect(root: Path) -> list[tuple[str, bytes]]:
    """Every file under ``root`` as (its path on the driver, its bytes), sorted; then
    ``root`` removed."""
    try:
        found = []
        for top, folders, files in os.walk(root):
            folders.sort()
            for name in sorted(files):
                path = Path(top) / name
                found.append(("/" + path.relative_to(root).as_posix(), path.read_bytes()))
        return found
    finally:
        shutil.rmtree(root, ignore_errors=True)


def write_back(job, files: list[tuple[str, bytes]]) -> None:
    """Write a job's files, sent back from its node, each whole (:mod:`..output.atomic`):
    its folders made first; the first frame (what a resume looks at) and then the JSON
    files last, as the job would have put them."""
    from .. import stopping
    from ..output.atomic import atomic_path
    from .folders import make_folders

    make_folders(job.folders)
    json_files = {option_value(job, "annotations"), option_value(job, "coco")}
    first = _first_frames(job)
    order = sorted(files, key=lambda item: (item[0] in json_files, item[0] in first))
    written = {path for path, _ in files}
    removed = False
    with stopping.publishing():
        stopping.mark_written()
        for path, data in order:
            if not removed and (path in first or path in json_files):
                _remove_earlier(job, written)
                removed = True
            os.makedirs(os.path.dirname(path), exist_ok=True)
            with atomic_path(path) as tmp:
                tmp.write_bytes(data)
        if not removed:
            _remove_earlier(job, written)


def _remove_earlier(job, written: set[str]) -> None:
    """The files of an earlier, longer run under the job's frame patterns that this run
    did not write (as a local sequence removes them)."""
    from ..output.targets import Sequence, names_match

    for entry in job.writes:
        if not isinstance(entry, Sequence) or not os.path.isdir(entry.folder):
            continue
        for name in sorted(os.listdir(entry.folder)):
            path = os.path.join(entry.folder, name)
            if path not in written and names_match(entry.name, name) and \
                    os.path.isfile(path) and not os.path.islink(path):
                os.unlink(path)


def _first_frames(job) -> set[str]:
    from ..output.sequence import sequence_pattern

    if job.command not in ("walk", "play"):
        return set()
    pattern = sequence_pattern(Path(job.out))
    return {os.fspath(pattern.parent / (pattern.name % 0)),
            os.fspath(pattern.parent / "view0" / (pattern.name % 0))}
