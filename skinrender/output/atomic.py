"""Atomic files: written under a hidden temporary name in the target folder and renamed
only when complete, so that a failed or interrupted run leaves nothing behind."""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

from .. import stopping
from ..errors import SkinrenderError


def cannot_write(path: str | os.PathLike, error: OSError) -> SkinrenderError:
    return SkinrenderError(f"{path}: cannot write: {error.strerror or error}")


def temporary_beside(path: str | os.PathLike) -> Path:
    """A new empty file with a hidden name in ``path``'s folder, with a normal file's mode."""
    path = Path(path)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
        os.close(fd)
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes it private
    except OSError as e:
        raise cannot_write(path, e) from None
    return Path(tmp)


def publish(tmp: Path, path: str | os.PathLike) -> None:
    """Rename the finished temporary file to its final name, unless a stop was asked for
    (then KeyboardInterrupt, and the temporary file is gone)."""
    try:
        with stopping.publishing():
            os.replace(tmp, path)
            stopping.mark_written()
    except OSError as e:
        discard(tmp)
        raise cannot_write(path, e) from None
    except KeyboardInterrupt:
        discard(tmp)
        raise


def discard(tmp: Path) -> None:
    with contextlib.suppress(FileNotFoundError):
        os.unlink(tmp)


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike):
    """Yield a temporary path beside ``path``; rename it to ``path`` if the block succeeds.

    An OSError in the block (a full disk, say) becomes a one-line SkinrenderError.
    """
    tmp = temporary_beside(path)
    try:
        yield tmp
    except OSError as e:
        discard(tmp)
        raise cannot_write(path, e) from None
    except BaseException:
        discard(tmp)
        raise
    publish(tmp, path)


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask
