"""Where outputs go when they are not written in place: a store, the same few operations
on a local folder and on anything fsspec reaches (``s3://bucket/prefix``, ``gs://...``,
any protocol whose package is installed).

A store is a folder (a URL prefix): objects are named relative to it. ``put`` makes one
object whole from a finished local file or not at all: on S3 one PUT is atomic (an object
appears when its upload completes; a multipart upload left by an interrupt is aborted),
and on a local folder the file is copied to a hidden temporary beside its name and
renamed (:mod:`.atomic`). There is no temporary key on a store: copy-and-rename is no
atomic operation there.

Light on purpose: fsspec is imported only when a URL is used.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import secrets
import shutil
from pathlib import Path

from ..errors import SkinrenderError

URL = re.compile(r"[A-Za-z][A-Za-z0-9+.-]*://")
INSTALL = {"s3": "s3fs", "s3a": "s3fs", "gs": "gcsfs", "gcs": "gcsfs", "az": "adlfs",
           "abfs": "adlfs"}
MARKER = ".skinrender-check-"


def is_url(text) -> bool:
    """Whether ``text`` is a URL (``scheme://...``) rather than a local path."""
    return isinstance(text, str) and URL.match(text) is not None and \
        not text.startswith("file://")


def local_path(text):
    """A ``file://`` URL as the local path it names; anything else as it is."""
    if isinstance(text, str) and text.startswith("file://"):
        return text[len("file://"):] or "/"
    return text


def parent_url(url: str) -> tuple[str, str]:
    """(the folder, the name) of an object's URL: ``s3://b/set/x.gif`` -> (``s3://b/set``,
    ``x.gif``)."""
    scheme, _, rest = url.partition("://")
    folder, _, name = rest.rstrip("/").rpartition("/")
    return f"{scheme}://{folder}", name


def join_url(root: str, name: str) -> str:
    return root.rstrip("/") + "/" + name if name else root


def parse_storage_option(text: str) -> tuple[str, object]:
    """``key=value`` (--storage-option): the value as JSON where it reads as JSON (true,
    3, {"a": 1}), else as the text."""
    key, sep, value = text.partition("=")
    if not sep or not key:
        raise ValueError(f"{text!r} is not key=value")
    try:
        return key, json.loads(value)
    except ValueError:
        return key, value


def reason(error: BaseException) -> str:
    """What went wrong, in a few words (the first line of a library's message)."""
    name = type(error).__name__
    if name in ("NoCredentialsError", "PartialCredentialsError"):
        return "no credentials (set AWS_ACCESS_KEY_ID and AWS_SECRET_ACCESS_KEY, or give " \
               "--storage-option key=... secret=...)"
    if isinstance(error, FileNotFoundError):
        return "no such bucket or folder"
    if isinstance(error, PermissionError):
        return "permission denied"
    if isinstance(error, OSError) and error.strerror:
        return error.strerror
    lines = [line.strip() for line in str(error).splitlines() if line.strip()]
    return lines[0] if lines else name


def store_error(url: str, error: BaseException, what: str = "cannot write") \
        -> SkinrenderError:
    return SkinrenderError(f"{url}: {what}: {reason(error)}")


class LocalStore:
    """A local folder: each object written whole through a temporary and a rename."""

    def __init__(self, folder: str | os.PathLike):
        self.folder = Path(folder)
        self.url = os.fspath(folder)

    def where(self, name: str) -> str:
        return os.fspath(self.folder / name)

    def put(self, local: Path, name: str) -> None:
        from .atomic import atomic_path

        path = self.folder / name
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise SkinrenderError(f"{path.parent}: cannot write: {e.strerror or e}") from None
        with atomic_path(path) as tmp:
            shutil.copyfile(local, tmp)

    def put_many(self, items) -> None:
        """``put`` each (local file, name), in order."""
        for local, name in items:
            self.put(local, name)

    def exists(self, name: str) -> bool:
        return (self.folder / name).is_file()

    def read(self, name: str) -> bytes:
        return (self.folder / name).read_bytes()

    def names(self, prefix: str = "") -> list[str]:
        """The objects' names under ``prefix`` (a folder's, with a slash), sorted."""
        base = self.folder / prefix
        if not base.is_dir():
            return []
        return sorted(os.path.relpath(os.path.join(top, f), self.folder).replace(os.sep, "/")
                      for top, _, files in os.walk(base) for f in files
                      if not f.startswith(".skinrender-"))

    def delete(self, name: str) -> None:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(self.folder / name)

    def check(self) -> None:
        """Writable now? (the folder itself is made by the writer)."""


class FsspecStore:
    """A URL prefix on any filesystem fsspec has (``s3://bucket/prefix``), with
    ``options`` (--storage-option) for it; the endpoint and credentials come from the
    standard environment (``AWS_ENDPOINT_URL``, ``AWS_ACCESS_KEY_ID``, ...)."""

    def __init__(self, url: str, options: dict | None = None):
        self.url = url.rstrip("/")
        self.options = dict(options or {})
        try:
            import fsspec
            import fsspec.core
        except ImportError:
            raise SkinrenderError(f"{url}: a URL output needs fsspec: pip install "
                                  "'skinrender[s3]'") from None
        scheme = self.url.partition("://")[0]
        try:
            self.fs, self.root = fsspec.core.url_to_fs(self.url, **self.options)
        except ImportError:
            package = INSTALL.get(scheme, f"the fsspec package for {scheme}://")
            extra = " ('skinrender[s3]')" if package == "s3fs" else ""
            raise SkinrenderError(f"{url}: needs {package}: pip install "
                                  f"{'skinrender[s3]' if extra else package}") from None
        except ValueError as e:
            if "Protocol not known" in str(e):
                raise SkinrenderError(f"{url}: no filesystem for {scheme}:// "
                                      "(fsspec knows no such protocol)") from None
            raise store_error(url, e) from None
        except Exception as e:         # a bad storage option, say
            raise store_error(url, e) from None
        self.root = self.root.rstrip("/")
        self.s3 = type(self.fs).__name__ == "S3FileSystem"

    def where(self, name: str) -> str:
        return join_url(self.url, name)

    def _key(self, name: str) -> str:
        return f"{self.root}/{name}" if name else self.root

    def put(self, local: Path, name: str) -> None:
        """Upload ``local`` as the object ``name`` in one piece."""
        key = self._key(name)
        try:
            if not self.s3:
                self.fs.makedirs(key.rpartition("/")[0], exist_ok=True)
            self.fs.put_file(os.fspath(local), key)
        except BaseException as e:
            self._abort_uploads(key)
            if isinstance(e, Exception):
                raise store_error(self.where(name), e) from None
            raise

    def put_many(self, items) -> None:
        """``put`` each (local file, name), several at once (fsspec's batched upload: each
        object still one piece); which of them lands first is not said."""
        items = list(items)
        if len(items) < 2:
            for local, name in items:
                self.put(local, name)
            return
        keys = [self._key(name) for _, name in items]
        try:
            if not self.s3:
                for key in sorted({key.rpartition("/")[0] for key in keys}):
                    self.fs.makedirs(key, exist_ok=True)
            self.fs.put([os.fspath(local) for local, _ in items], keys)
        except BaseException as e:
            for key in keys:
                self._abort_uploads(key)
            if isinstance(e, Exception):
                raise store_error(self.url, e) from None
            raise

    def put_bytes(self, data: bytes, name: str) -> None:
        key = self._key(name)
        try:
            self.fs.pipe_file(key, data)
        except Exception as e:
            raise store_error(self.where(name), e) from None

    def _abort_uploads(self, key: str) -> None:
        """A multipart upload of ``key`` cut short: aborted, so that no part stays."""
        if not self.s3:
            return
        bucket, _, prefix = key.partition("/")
        with contextlib.suppress(Exception):
            found = self.fs.call_s3("list_multipart_uploads", Bucket=bucket, Prefix=prefix)
            for upload in found.get("Uploads", []):
                if upload.get("Key") == prefix:
                    self.fs.call_s3("abort_multipart_upload", Bucket=bucket, Key=prefix,
                                    UploadId=upload["UploadId"])

    def exists(self, name: str) -> bool:
        try:
            return self.fs.isfile(self._key(name))
        except Exception:
            return False

    def read(self, name: str) -> bytes:
        try:
            return self.fs.cat_file(self._key(name))
        except Exception as e:
            raise store_error(self.where(name), e, "cannot read") from None

    def names(self, prefix: str = "") -> list[str]:
        base = self._key(prefix.rstrip("/"))
        try:
            found = self.fs.find(base)
        except FileNotFoundError:
            return []
        except Exception as e:
            raise store_error(self.where(prefix), e, "cannot list") from None
        start = len(self.root) + 1
        return sorted(path[start:] for path in found if path.startswith(self.root + "/"))

    def delete(self, name: str) -> None:
        try:
            self.fs.rm_file(self._key(name))
        except FileNotFoundError:
            pass
        except Exception as e:
            raise store_error(self.where(name), e, "cannot delete") from None

    def check(self) -> None:
        """Write a marker object and delete it: a missing bucket, no credentials or no
        permission is found now, before anything renders."""
        name = MARKER + secrets.token_hex(8)
        self.put_bytes(b"", name)
        self.delete(name)
        with contextlib.suppress(Exception):
            self.fs.invalidate_cache()


def open_store(where: str, options=None):
    """The store of a folder or URL prefix."""
    return FsspecStore(where, dict(options or ())) if is_url(where) else LocalStore(where)


def checked_store(url: str, options=None):
    """The store that holds the object (or the folder of objects) at ``url``, after a
    marker written and deleted there; an error naming ``url`` where it cannot be written."""
    store = open_store(url, options)
    try:
        store.check()
    except SkinrenderError as e:
        text = str(e)
        problem = text.split(": cannot write: ", 1)[-1]
        raise SkinrenderError(f"{url}: cannot write: {problem}") from None
    return store
