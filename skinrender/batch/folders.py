"""The output folders a batch makes: a manifest line's ``out`` (and ``annotations``) may
name a folder that does not exist yet, and the job makes it, with its missing parents,
when it runs.

Which: the folder that holds the output (for PNG frames into a new folder, ``"out":
"runs/a/"``, the folder that holds ``a/``: the command makes ``a/`` itself, as ever),
where the line's path is absolute, or relative and inside the manifest's folder once
``..`` is resolved (a relative path that leaves it needs its folder to exist, as the
commands do). They are made when the job starts, not when the manifest is checked, so a
batch that fails its checks makes nothing; with the mode a new folder gets (0777 less
the umask); and they stay when the job fails, as another job may share them.
"""

from __future__ import annotations

import os

from ..errors import SkinrenderError


def folders_to_make(paths: list[str], manifest_folder: str | os.PathLike) -> tuple[str, ...]:
    """The folders of the outputs at ``paths`` (as the manifest line gives them) that the
    batch makes: absolute and normalized, each once, in order."""
    root = os.path.normpath(os.fspath(manifest_folder))
    folders = []
    for text in paths:
        output = os.path.normpath(os.path.join(root, text))   # an absolute text stays itself
        folder = os.path.dirname(output)
        inside = os.path.commonpath([root, folder]) == root
        if (os.path.isabs(text) or inside) and folder not in folders:
            folders.append(folder)
    return tuple(folders)


def make_folders(folders: tuple[str, ...]) -> None:
    """Make each folder and its missing parents (those there are kept); raises
    SkinrenderError with the one that cannot be made."""
    for folder in folders:
        try:
            os.makedirs(folder, exist_ok=True)
        except FileExistsError:
            raise SkinrenderError(f"cannot make the folder {folder!r}: a file of that name "
                                  "is in the way") from None
        except NotADirectoryError:
            raise SkinrenderError(f"cannot make the folder {folder!r}: one of its parents "
                                  "is a file") from None
        except OSError as e:
            raise SkinrenderError(f"cannot make the folder {e.filename or folder!r}: "
                                  f"{e.strerror or e}") from None
