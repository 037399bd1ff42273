"""Atomic files: written under a hidden temporary name in the target folder and renamed
only when complete, so that a failed or interrupted run leaves nothing behind.

A temporary name is ``.skinrender-NNNNNNNN-HHHHHHHH-PID-RRRRRRRR-PREFIX.tmp``: NNNNNNNN
is a digest of the final name, HHHHHHHH of this host (its name and PID namespace), PID
the writer's process id, RRRRRRRR random, and PREFIX the final name, cut short where the
whole would pass the folder's longest name (so any name the filesystem takes works).
Only a SIGKILL (or a power cut) leaves one behind; the next run to the same path removes
those of its host whose process is gone, and never one of a run still going.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import re
import secrets
import shutil
import socket
from pathlib import Path

from .. import stopping
from ..errors import SkinrenderError

PREFIX = ".skinrender-"
SUFFIX = ".tmp"
# (name digest, host id, pid, the final name's prefix)
TEMPORARY = re.compile(r"\.skinrender-([0-9a-f]{8})-([0-9a-f]{8})-([1-9][0-9]*)-[0-9a-f]{8}-"
                       r"(.*)\.tmp", re.DOTALL)


def cannot_write(path: str | os.PathLike, error: OSError) -> SkinrenderError:
    return SkinrenderError(f"{path}: cannot write: {error.strerror or error}")


def check_not_folder(path: str | os.PathLike) -> None:
    """Refuse a target that is a folder now, before any work goes into it."""
    if Path(path).is_dir() and not Path(path).is_symlink():
        raise cannot_write(path, IsADirectoryError(21, os.strerror(21)))


def temporary_name(final_name: str, name_max: int = 255) -> str:
    """The hidden temporary name for ``final_name`` written by this process."""
    head = f"{PREFIX}{_digest(os.fsencode(final_name))}-{host_id()}-{os.getpid()}-" \
           f"{secrets.token_hex(4)}-"
    room = name_max - len(os.fsencode(head + SUFFIX))
    prefix = final_name
    while len(os.fsencode(prefix)) > room:     # whole characters, never half of one
        prefix = prefix[:-1]
    return head + prefix + SUFFIX


def temporary_beside(path: str | os.PathLike) -> Path:
    """A new empty file with a hidden name in ``path``'s folder, with a normal file's mode
    (the umask applies); stale temporaries of ``path`` go first."""
    return _new_beside(path, lambda tmp: os.close(
        os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)))


def temporary_folder_beside(path: str | os.PathLike, private: bool = True) -> Path:
    """A new folder with a hidden temporary name in ``path``'s folder: private, or (for
    one that becomes the output itself) with a normal folder's mode (the umask applies)."""
    return _new_beside(path, lambda tmp: os.mkdir(tmp, 0o700 if private else 0o777))


def _new_beside(path: str | os.PathLike, create) -> Path:
    """The first temporary name of ``path`` that ``create(name)`` makes without finding it
    taken (another run may be making one at the same moment)."""
    path = Path(path)
    remove_stale(path)
    try:
        for _ in range(100):
            tmp = path.parent / temporary_name(path.name, name_max(path.parent))
            try:
                create(tmp)
            except FileExistsError:
                continue
            return tmp
        raise FileExistsError(17, os.strerror(17))
    except OSError as e:
        raise cannot_write(path, e) from None


def remove_stale(path: str | os.PathLike) -> list[Path]:
    """Remove temporaries of ``path`` left by dead processes of this host; return them.

    Another host's, or a live process's (another run writing the same path now), stay.
    """
    path = Path(path)
    digest, host = _digest(os.fsencode(path.name)), host_id()
    removed = []
    try:
        entries = list(os.scandir(path.parent))
    except OSError:
        return removed                          # the writer itself will say what is wrong
    for entry in entries:
        match = TEMPORARY.fullmatch(entry.name)
        if not match or match[1] != digest or match[2] != host or _alive(int(match[3])):
            continue
        with contextlib.suppress(OSError):      # a racing run may have taken it already
            if entry.is_dir(follow_symlinks=False):
                shutil.rmtree(entry.path)
            else:
                os.unlink(entry.path)
            removed.append(Path(entry.path))
    return removed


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
    check_not_folder(path)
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


def name_max(folder: str | os.PathLike) -> int:
    """The longest file name, in bytes, that ``folder``'s filesystem takes."""
    try:
        return os.pathconf(folder, "PC_NAME_MAX")
    except (OSError, ValueError, AttributeError):
        return 255


def host_id() -> str:
    """8 hex digits for this host as process ids see it: its name and PID namespace
    (containers sharing a folder have their own pids)."""
    try:
        namespace = os.readlink("/proc/self/ns/pid")
    except OSError:
        namespace = ""
    return _digest(f"{socket.gethostname()}\0{namespace}".encode())


def _alive(pid: int) -> bool:
    if pid == os.getpid() or os.name != "posix":    # Windows' os.kill would end it
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (OSError, OverflowError):           # someone else's process, or not a pid here
        return True
    return True


def _digest(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()[:8]
