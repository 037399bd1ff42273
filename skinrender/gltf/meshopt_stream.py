"""What the meshopt codecs (:mod:`.meshopt_codec`) share: the error of a stream that does
not decode, and how its header byte is told."""

from __future__ import annotations


class CodecError(ValueError):
    """A compressed stream that does not decode; the message says why."""


def header_problem(buf, expected: str) -> str:
    """The message for a stream whose first byte is not ``expected``."""
    if not len(buf):
        return "no data"
    return f"header byte 0x{int(buf[0]):02x} is not {expected}"
