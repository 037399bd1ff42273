"""Small JSON documents from strangers (a joint map, a parts map, a batch line): parsed
with every failure as one :class:`BadJson` that says where, and the names of JSON's
types for messages. (glTF's own container parses its JSON chunk itself, with its byte
offsets: :mod:`..gltf.container`.)"""

from __future__ import annotations

import json


class BadJson(ValueError):
    """Text that is not JSON: ``msg``, and the ``line`` and ``column`` (1-based) where the
    parser stopped, None where no place applies (nesting too deep, a NaN)."""

    def __init__(self, msg: str, line: int | None = None, column: int | None = None):
        super().__init__(msg)
        self.msg, self.line, self.column = msg, line, column

    def __str__(self) -> str:
        where = "" if self.column is None else f" (column {self.column})"
        return f"not JSON: {self.msg}{where}"


def _no_constant(name: str):
    raise BadJson(f"{name} is not a JSON number")


def parse_json(text: str, object_pairs_hook=None):
    """``text`` parsed as JSON (NaN and Infinity refused: JSON has no such numbers);
    ``object_pairs_hook`` as for ``json.loads`` (to refuse a key given twice, say)."""
    try:
        return json.loads(text, parse_constant=_no_constant, object_pairs_hook=object_pairs_hook)
    except json.JSONDecodeError as e:
        raise BadJson(e.msg, e.lineno, e.colno) from None
    except RecursionError:
        raise BadJson("nested too deeply") from None
    except BadJson:
        raise
    except ValueError as e:      # an integer literal of thousands of digits
        raise BadJson(str(e)) from None


def json_type(value) -> str:
    """The JSON name of a parsed value's type, for messages: "null", "a boolean", ..."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, (int, float)):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return "an array"
    return "an object"
