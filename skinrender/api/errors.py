"""The API's error for options: a value no option takes, or options that exclude each
other (the CLI reports it as a usage error, exit 2)."""

from __future__ import annotations

from ..errors import SkinrenderError


class OptionError(SkinrenderError):
    """A value no option takes, or options that exclude each other.

    ``names``: the options at fault (Python names, ``"size"``; the CLI shows them as
    ``--size``); ``problem``: what is wrong, in words that fit after "Invalid value for
    '--size': ".
    """

    def __init__(self, names: str | tuple[str, ...], problem: str):
        self.names = (names,) if isinstance(names, str) else tuple(names)
        self.problem = problem
        super().__init__(f"{' and '.join(self.names)}: {problem}")
