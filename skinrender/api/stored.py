"""Outputs that are not written in place: a URL (``s3://bucket/set/``, any protocol
fsspec has) for OUT, ``--annotations`` or ``--coco``, and WebDataset shards
(``shard-%06d.tar``, local or a URL). Checked before anything renders: the kind from
the name, and every URL's store written to (a marker object, written and deleted).

The hooks of :mod:`.targets`: :func:`stored_kind` (OUT's kind and the name the checks
see) and :func:`with_store` (the checked Target with its :class:`Stored`).
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, replace
from pathlib import Path

from ..output.stores import is_url, local_path, parent_url
from .errors import OptionError

SHARD_PATTERN = re.compile(r"%(0\d+)?d\.tar$", re.IGNORECASE)
DEFAULT_SHARD_SIZE = 1000
# As .targets has them (which calls these hooks, and so is not imported here).
FILE_SUFFIXES = (".gif", ".mp4", ".webm")
FRAME_NUMBER = re.compile(r"%(0\d+)?d")
GIF, VIDEO, FRAMES = "gif", "video", "frames"


@dataclass(frozen=True)
class Stored:
    """Where an output goes that is not written in place: out, OUT when it is a URL or a
    shard pattern (else None: OUT is written in place); annotations, coco: those files
    when they are URLs; options: the storage options, (key, value) pairs; shard_size:
    samples per shard, for a shard pattern."""

    out: str | None = None
    annotations: str | None = None
    coco: str | None = None
    options: tuple = ()
    shard_size: int | None = None

    @property
    def shards(self) -> bool:
        return self.shard_size is not None


def is_shards(text) -> bool:
    """Is OUT a shard pattern (``shard-%06d.tar``)?"""
    return isinstance(text, str) and SHARD_PATTERN.search(text) is not None


NAME_MAX = 255          # bytes in one file name (Linux, macOS); a staging folder is local


def check_pattern_name(text: str, name: str) -> None:
    """An OptionError when the names a pattern (one frame or shard number) gives are over
    NAME_MAX bytes: else the system refuses them mid-run."""
    longest = len(os.fsencode(name % 0))
    if longest > NAME_MAX:
        raise OptionError("out", f"{text[:60]!r}...: its file names would be {longest} "
                          f"bytes long, over the {NAME_MAX} a file name may have"
                          if len(text) > 60 else f"{text!r}: its file names would be "
                          f"{longest} bytes long, over the {NAME_MAX} a file name may have")


def stored_kind(text: str, check_output_folder) -> tuple[Path, str] | None:
    """(the name the checks see, the kind) for a URL or shard-pattern OUT; None for an
    OUT written in place. ``check_output_folder``: .targets' check of a local one."""
    if is_shards(text):
        if not is_url(text):
            check_output_folder(text)
        name = text.rpartition("/")[2]
        if len(FRAME_NUMBER.findall(name)) != 1 or "%" in FRAME_NUMBER.sub("", name):
            raise OptionError("out", f"{text!r}: a shard pattern has one number, such as "
                              "shard-%06d.tar")
        check_pattern_name(text, name)
        return Path(name), FRAMES
    if not is_url(text):
        return None
    name = text.rpartition("/")[2] if not text.endswith("/") else ""
    suffix = os.path.splitext(name)[1].lower()
    if suffix in FILE_SUFFIXES:
        return Path(name), GIF if suffix == ".gif" else VIDEO
    if not suffix:
        return Path("frames"), FRAMES
    if suffix == ".png" and len(FRAME_NUMBER.findall(name)) == 1 and \
            "%" not in FRAME_NUMBER.sub("", name):
        check_pattern_name(text, name)
        return Path(name), FRAMES
    raise OptionError("out", f"{text!r}: a URL OUT is a .gif, .mp4 or .webm object, a "
                      "folder (ending with /), a pattern such as walk_%03d.png, or shards "
                      "such as shard-%06d.tar")


def with_store(target, out: str, storage_options=(), shard_size: int | None = None,
               dataset_type=None):
    """``target`` with its Stored where OUT, its annotations or its COCO file is a URL or
    OUT a shard pattern, after each URL's store is written to; ``target`` itself
    otherwise. ``dataset_type``: .targets' Dataset (shards are a dataset)."""
    dataset = target.dataset
    annotations = None if dataset is None else dataset.annotations
    coco = None if dataset is None else dataset.coco
    shards = is_shards(out)
    if shard_size is not None and not shards:
        raise OptionError("shard_size", "is for shards: OUT a pattern such as "
                          "shard-%06d.tar")
    urls = [(name, text) for name, text in (("out", out), ("annotations", annotations),
                                            ("coco", coco)) if is_url(text)]
    if storage_options and not urls:
        raise OptionError("storage_option", "is for a URL output (such as "
                          "s3://bucket/prefix/)")
    if not urls and not shards:
        return target
    options = tuple(storage_options or ())
    if shards:
        check_not_the_index(out, annotations=annotations, coco=coco)
    for name, url in urls:
        check_url(name, url, options)
    if shards and dataset is None:
        target = replace(target, dataset=dataset_type())
    stored = Stored(out=out if shards or is_url(out) else None,
                    annotations=annotations if is_url(annotations) else None,
                    coco=coco if is_url(coco) else None, options=options,
                    shard_size=(shard_size or DEFAULT_SHARD_SIZE) if shards else None)
    return replace(target, stored=stored)


def check_not_the_index(out: str, **files) -> None:
    """An OptionError when the annotations or the COCO file is where the shards' index
    goes (else written over it, or it over them, and the run said nothing)."""
    from ..output.shards import index_name

    folder, name = _split(out)
    index = _join(folder, index_name(name))
    for option, given in files.items():
        if given is None:
            continue
        given = os.fspath(given)
        same = given == index if is_url(given) or is_url(index) else \
            os.path.realpath(given) == os.path.realpath(index)
        if same:
            raise OptionError(option, f"{given!r} is where the shards' index goes "
                              f"({index_name(name)}); give it another name")


def check_url(name: str, url: str, options) -> None:
    """The store of ``url`` takes an object now (a marker written and deleted), or an
    OptionError naming ``url``."""
    from ..errors import SkinrenderError
    from ..output.stores import checked_store

    scheme, _, rest = url.partition("://")
    if not rest.strip("/"):     # stripped of its slashes it would be a local path, 's3:'
        raise OptionError(name, f"{url}: names no bucket or folder (such as "
                          f"{scheme}://bucket/prefix/)")
    folder = url.rstrip("/") if url.endswith("/") or name == "out" and \
        not os.path.splitext(url.rpartition("/")[2])[1] else parent_url(url)[0]
    try:
        checked_store(folder, options)
    except SkinrenderError as e:
        problem = str(e)
        problem = problem[len(folder) + 2:] if problem.startswith(folder + ": ") else problem
        raise OptionError(name, f"{url}: {problem}") from None


def plain(text):
    """A ``file://`` URL as its local path; anything else as it is."""
    return local_path(text)


def stored_writes(target, writes_of) -> tuple:
    """What a stored output writes, as :mod:`..output.targets` entries: URLs as they are
    (two lines of a batch may not write one object), a local shard pattern's files;
    ``writes_of``: .targets' for an OUT written in place."""
    from ..output.targets import Sequence, file_writes
    from ..output.shards import index_name

    stored = target.stored
    entries: list = []
    dataset = target.dataset
    local = replace(dataset, annotations=None if stored.annotations else dataset.annotations,
                    coco=None if stored.coco else dataset.coco) if dataset else None
    if stored.out is None:
        entries += writes_of(replace(target, stored=None, dataset=local))
    elif stored.shards:
        folder, name = _split(stored.out)
        entries += [Sequence(_join(folder, name)), *file_writes(_join(folder, index_name(name)))]
        entries += _json_files(local)
    elif is_url(stored.out) and target.kind == FRAMES:
        from ..output.sequence import companion

        folder, name = _split(stored.out)
        if "%" not in name:
            folder, name = stored.out.rstrip("/"), "frame_%04d.png"
        names = [name, *(companion(name, suffix) for suffix in
                         (dataset.companions if dataset else []))]
        views = dataset.views if dataset is not None and dataset.by_view else None
        folders = [folder] if views is None else [f"{folder}/view{i}" for i in range(views)]
        entries += [Sequence(f"{f}/{n}") for f in folders for n in names]
        entries += _json_files(local)
    else:
        entries += file_writes(stored.out)
    if stored.annotations is not None:
        entries += file_writes(stored.annotations, "'--annotations'")
    if stored.coco is not None:
        entries += file_writes(stored.coco, "'--coco'")
    return tuple(entries)


def _json_files(dataset) -> list:
    from ..output.targets import file_writes

    found = []
    if dataset is not None and dataset.annotations is not None:
        found += file_writes(dataset.annotations, "'--annotations'")
    if dataset is not None and dataset.coco is not None:
        found += file_writes(dataset.coco, "'--coco'")
    return found


def _split(text: str) -> tuple[str, str]:
    folder, _, name = text.rpartition("/")
    return (folder or "."), name


def _join(folder: str, name: str) -> str:
    return f"{folder}/{name}"


def open_stored_writer(target, open_local):
    """(the writer of a stored target, whether it takes Frames): the writer the output
    would have locally (``open_local(local_target)``), into a staging folder, wrapped in
    what puts its files in their stores (:mod:`..output.uploads`, :mod:`..output.shards`)."""
    from ..output.stores import open_store
    from ..output.uploads import Upload, UploadingWriter, new_staging

    stored = target.stored
    staging = new_staging()
    try:
        dataset = target.dataset
        uploads, after = [], []
        changes = {}
        if dataset is not None:
            json_files = {}
            for name, given, url in (("annotations", dataset.annotations, stored.annotations),
                                     ("coco", dataset.coco, stored.coco)):
                if given is None or (url is None and stored.out is None):
                    continue            # written in place, with OUT
                where = url or os.fspath(given)
                folder, file = parent_url(where) if is_url(where) else \
                    os.path.split(os.path.abspath(where))
                staged = staging / f"{name}.json"
                json_files[name] = staged
                after.append(Upload(staged, open_store(folder, stored.options), file))
            changes["dataset"] = replace(dataset, **json_files)
        if stored.out is None:
            inner, frames_wanted = open_local(replace(target, stored=None, **changes))
            return UploadingWriter(inner, staging, after), frames_wanted
        out_folder, name = _split(stored.out)
        if stored.shards:
            from ..output.shards import ShardWriter

            local_dataset = replace(changes["dataset"], by_view=True)
            inner, _ = open_local(replace(target, stored=None, shown=stored.out,
                                          dataset=local_dataset,
                                          path=staging / "frames"))
            store = open_store(out_folder if is_url(out_folder) else
                               os.path.abspath(out_folder), stored.options)
            return ShardWriter(inner, staging, store, name, stored.shard_size, after), True
        if target.kind == FRAMES:
            if "%" not in name:
                out_folder, name = stored.out.rstrip("/"), ""
            local = staging / "out"
            local_path_ = local / name if name else local
            inner, frames_wanted = open_local(replace(target, stored=None, shown=stored.out,
                                                      path=local_path_,
                                                      **changes))
            patterns = tuple(getattr(inner, "patterns", ()))
            uploads.append(Upload(local, open_store(out_folder, stored.options), "", patterns))
        else:
            local = staging / name
            inner, frames_wanted = open_local(replace(target, stored=None, shown=stored.out,
                                                      path=local,
                                                      **changes))
            uploads.append(Upload(local, open_store(out_folder, stored.options), name))
        return UploadingWriter(inner, staging, uploads + after), frames_wanted
    except BaseException:
        import shutil

        shutil.rmtree(staging, ignore_errors=True)
        raise
