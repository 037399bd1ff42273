"""What Pillow's failures to read an image say, in skinrender's words: one short clause
for a message that names the file (a glTF image, a background)."""

from __future__ import annotations

import re

# Pillow's guard against decompression bombs (Image.MAX_IMAGE_PIXELS): a warning past
# the limit (glTF images make it an error), an error past twice the limit.
_BOMB = re.compile(r"\((\d+) pixels\) exceeds limit of (\d+) pixels")
# Pillow names the stream it read from ("cannot identify image file <_io.BytesIO object
# at 0x7f...>"): an address that says nothing and changes every run.
_STREAM = re.compile(r" ?<_io\.\w+ object at 0x[0-9a-fA-F]+>")


def pillow_reason(e: BaseException, limit: int | None = None) -> str:
    """A one-line reason for an image Pillow could not open or decode; ``limit``: the
    most pixels the caller decodes, where it is not Pillow's own (which the message
    says otherwise)."""
    bomb = _BOMB.search(str(e))
    if bomb:
        pixels, pillows = (int(n) for n in bomb.groups())
        limit = pillows if limit is None else limit
        return (f"{pixels:,} pixels, more than the {limit:,} that are decoded (a guard "
                f"against decompression bombs): make the image smaller")
    lines = _STREAM.sub("", str(e)).strip().splitlines()
    text = lines[0] if lines else type(e).__name__
    return text if len(text) <= 100 else text[:97] + "..."


def image_problem(e: BaseException, what: str) -> str:
    """``what`` went wrong, with Pillow's reason: "not an image Pillow can read (...)";
    an image too large says so alone."""
    reason = pillow_reason(e)
    return reason if _BOMB.search(str(e)) else f"{what} ({reason})"
