"""The one exception type that user-facing code raises for bad input."""

from __future__ import annotations

import os


class SkinrenderError(Exception):
    """A problem the user can fix, reported as a single line without a traceback."""


class FormatError(SkinrenderError):
    """A file that does not follow its format, located by file and line or field.

    ``str(error)`` reads ``path:line: problem`` (or ``path: field: problem``), the
    convention of compilers, so that editors can jump to it.
    """

    def __init__(self, path: str | os.PathLike, problem: str, line: int | None = None,
                 field: str | None = None):
        self.path = os.fspath(path)
        self.problem = problem
        self.line = line
        self.field = field
        where = self.path
        if line is not None:
            where += f":{line}"
        if field is not None:
            where += f": {field}"
        super().__init__(f"{where}: {problem}")
