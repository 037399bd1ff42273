"""The one exception type that user-facing code raises for bad input, and how numerical
failures become one."""

from __future__ import annotations

import contextlib
import os
import warnings

# The start of numpy's floating-point warnings (RuntimeWarning), matched without importing
# numpy, which `skinrender --help` must not pay for.
FP_WARNING = r"(overflow|underflow|divide by zero|invalid value) encountered"


class SkinrenderError(Exception):
    """A problem the user can fix, reported as a single line without a traceback."""


class RetargetError(SkinrenderError):
    """A motion whose skeleton does not map onto a model's (no joint matched for a role
    the retargeting needs, or pairs that cross)."""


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


@contextlib.contextmanager
def numerical_failures():
    """numpy's floating-point warnings ("overflow encountered in multiply", ...) raised
    as a one-line SkinrenderError: a result they spoil is never written, nor are they
    printed as multi-line warnings."""
    with warnings.catch_warnings():
        warnings.filterwarnings("error", category=RuntimeWarning, message=FP_WARNING)
        try:
            yield
        except RuntimeWarning as e:
            raise SkinrenderError(f"numerical failure ({e}): the model's numbers are beyond "
                                  "what can be computed") from None
