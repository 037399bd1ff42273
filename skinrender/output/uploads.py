"""An output put in a store (:mod:`.stores`) rather than written in place: the frame
writer that the output would have (a GIF, a video, PNG frames, a dataset) writes into a
private local staging folder, and when it has closed there (every file finished) each
file becomes one object, uploaded whole from its finished file.

The order is a local sequence's (:mod:`.sequence`): every file of OUT but the first
frame (several uploads at once, in no set order), then the objects of an earlier, longer run under the same names are deleted,
then the first frame (view 0's), then the annotations and COCO files; so where the
first frame and the annotations are there, the rest is (a batch's resume looks at
them). The uploads are one output's publishing (:func:`..stopping.publishing`): a stop
that comes before them uploads nothing, one during them lets them finish. The staging
folder goes in every case.
"""

from __future__ import annotations

import os
import re
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

from .. import stopping
from .targets import number_regex, split_pattern

STAGING_PREFIX = "skinrender-staging-"


def new_staging() -> Path:
    """A private local folder for an output's files until they go to their store
    (under TMPDIR)."""
    return Path(tempfile.mkdtemp(prefix=STAGING_PREFIX))


@dataclass
class Upload:
    """One staged file or folder and where it goes: a store and the name (a file) or the
    prefix (a folder, "" for the store's own) there; patterns: a folder's name patterns
    (frame_%04d.png and its companions), for the objects of an earlier run to delete."""

    local: Path
    store: object
    name: str
    patterns: tuple = ()

    def files(self) -> list[tuple[Path, str]]:
        """(the staged file, its object's name) for each file, the first frame last."""
        if not self.local.is_dir():
            return [(self.local, self.name)] if self.local.is_file() else []
        found = []
        for top, folders, files in os.walk(self.local):
            folders.sort()
            for name in sorted(files):
                path = Path(top) / name
                relative = path.relative_to(self.local).as_posix()
                found.append((path, f"{self.name}/{relative}" if self.name else relative))
        first = self.first()
        found.sort(key=lambda item: item[1] in first)
        return found

    def first(self) -> set[str]:
        """The objects a resume looks at: the first frame (view 0's, where views have
        folders)."""
        if not self.patterns:
            return set()
        name = self.patterns[0] % 0
        prefix = f"{self.name}/" if self.name else ""
        return {prefix + name, prefix + "view0/" + name}

    def stale(self, written: set[str]) -> list[str]:
        """Objects in this folder (or its view folders) named by its patterns and not
        written now: an earlier, longer run's."""
        if not self.patterns:
            return []
        numbered = [re.compile(re.escape(head) + f"(?:{number_regex(width)})" + re.escape(tail))
                    for head, width, tail in map(split_pattern, self.patterns)]
        prefix = f"{self.name}/" if self.name else ""
        found = []
        for name in self.store.names(prefix):
            relative = name[len(prefix):]
            folder, _, base = relative.rpartition("/")
            if folder and not re.fullmatch(r"view[0-9]+", folder):
                continue
            if name not in written and any(p.fullmatch(base) for p in numbered):
                found.append(name)
        return found


def upload_all(uploads: list[Upload]) -> None:
    """Put every staged file in its store, in the order the module docstring gives."""
    with stopping.publishing():
        stopping.mark_written()
        for upload in uploads:
            files = upload.files()
            first = upload.first()
            written = {name for _, name in files}
            upload.store.put_many([(local, name) for local, name in files
                                   if name not in first])
            for stale in upload.stale(written):
                upload.store.delete(stale)
            for local, name in files:
                if name in first:
                    upload.store.put(local, name)


class StagedWriter:
    """A frame writer (``inner``) into a local ``staging`` folder whose files go elsewhere
    when it closes (:meth:`publish`); the folder is removed either way."""

    def __init__(self, inner, staging: Path):
        self.inner, self.staging = inner, staging

    def append(self, frame) -> None:
        self.inner.append(frame)

    def close(self) -> None:
        try:
            self.inner.close()
            self.publish()
        finally:
            shutil.rmtree(self.staging, ignore_errors=True)

    def abort(self) -> None:
        try:
            self.inner.abort()
        finally:
            shutil.rmtree(self.staging, ignore_errors=True)

    def publish(self) -> None:
        raise NotImplementedError


class UploadingWriter(StagedWriter):
    """A frame writer into ``staging`` (``inner``) whose files go to their stores when it
    closes: ``uploads``, in order."""

    def __init__(self, inner, staging: Path, uploads: list[Upload]):
        super().__init__(inner, staging)
        self.uploads = uploads

    def publish(self) -> None:
        upload_all(self.uploads)
