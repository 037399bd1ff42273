"""Typed reads of glTF JSON fields, each failure a FormatError at its JSON pointer.

The validation pass reads every field the loader uses through :class:`Fields`, so that a
wrong type, a value out of range or a dangling index is reported once, where it is, and
later code may index the JSON without checking again.
"""

from __future__ import annotations

import math
import os

from ..errors import FormatError
from ..formats._json import json_type
from ..formats._text import printable

# Top-level array -> what one of its entries is called in messages.
SINGULAR = {"accessors": "accessor", "animations": "animation", "buffers": "buffer",
            "bufferViews": "bufferView", "cameras": "camera", "images": "image",
            "materials": "material", "meshes": "mesh", "nodes": "node", "samplers": "sampler",
            "scenes": "scene", "skins": "skin", "textures": "texture"}


def pointer(*parts) -> str:
    """An RFC 6901 JSON pointer: pointer("meshes", 0, "a/b") is /meshes/0/a~1b."""
    return "".join("/" + str(p).replace("~", "~0").replace("/", "~1") for p in parts)


def is_int(value) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


class Fields:
    """Located, typed access to one parsed glTF document (``root``) from file ``path``."""

    def __init__(self, path: str | os.PathLike, root: dict):
        self.path = os.fspath(path)
        self.root = root

    def error(self, ptr: str, problem: str) -> FormatError:
        return FormatError(self.path, printable(problem), field=printable(ptr or "/"))

    def count(self, collection: str) -> int:
        return len(self.root.get(collection, ()))

    # -- plain values -------------------------------------------------------------------

    def _get(self, obj: dict, ptr: str, key: str, required: bool):
        if key not in obj:
            if required:
                raise self.error(ptr, f"'{key}' is required")
            return None
        if obj[key] is None:  # no glTF property may be null; absent is how to leave it out
            raise self.error(f"{ptr}/{key}", "must not be null")
        return obj[key]

    def integer(self, obj, ptr, key, required=False, minimum=None, maximum=None):
        value = self._get(obj, ptr, key, required)
        if value is None:
            return None
        where = f"{ptr}/{key}"
        if not is_int(value):
            raise self.error(where, f"must be an integer, not {json_type(value)} ({_short(value)})")
        if minimum is not None and value < minimum:
            raise self.error(where, f"must be at least {minimum}, not {value}")
        if maximum is not None and value > maximum:
            raise self.error(where, f"must be at most {maximum}, not {value}")
        return value

    def number(self, obj, ptr, key, required=False, minimum=None, maximum=None, above=None):
        """A finite number; ``above`` is an exclusive minimum."""
        value = self._get(obj, ptr, key, required)
        if value is None:
            return None
        self._check_number(value, f"{ptr}/{key}", minimum, maximum, above)
        return value

    def _check_number(self, value, where, minimum=None, maximum=None, above=None):
        if not is_number(value):
            raise self.error(where, f"must be a number, not {json_type(value)} ({_short(value)})")
        if not math.isfinite(value):
            raise self.error(where, f"must be a finite number, not {value}")
        if minimum is not None and value < minimum:
            raise self.error(where, f"must be at least {minimum}, not {value}")
        if maximum is not None and value > maximum:
            raise self.error(where, f"must be at most {maximum}, not {value}")
        if above is not None and value <= above:
            raise self.error(where, f"must be greater than {above}, not {value}")

    def boolean(self, obj, ptr, key):
        value = self._get(obj, ptr, key, False)
        if value is not None and not isinstance(value, bool):
            raise self.error(f"{ptr}/{key}", f"must be true or false, not {json_type(value)}")
        return value

    def string(self, obj, ptr, key, required=False):
        value = self._get(obj, ptr, key, required)
        if value is not None and not isinstance(value, str):
            raise self.error(f"{ptr}/{key}", f"must be a string, not {json_type(value)}")
        return value

    def enum(self, obj, ptr, key, allowed, required=False):
        """One of ``allowed`` (a dict value -> name, or a sequence of values)."""
        value = self._get(obj, ptr, key, required)
        if value is None:
            return None
        # type() rather than isinstance: True and 5126.0 would otherwise pass for 1 and 5126.
        if type(value) not in (int, str) or value not in allowed:
            if isinstance(allowed, dict):
                listed = ", ".join(f"{v} ({n})" for v, n in allowed.items())
            else:
                listed = ", ".join(_short(v) for v in allowed)
            raise self.error(f"{ptr}/{key}", f"{_short(value)} is not one of {listed}")
        return value

    def numbers(self, obj, ptr, key, length=None, minimum=None, maximum=None):
        """An array of finite numbers, of ``length`` items when given."""
        value = self.array(obj, ptr, key)
        if value is None:
            return None
        if length is not None and len(value) != length:
            raise self.error(f"{ptr}/{key}", f"must have {length} numbers, not {len(value)}")
        for i, item in enumerate(value):
            self._check_number(item, f"{ptr}/{key}/{i}", minimum, maximum)
        return value

    # -- containers ---------------------------------------------------------------------

    def array(self, obj, ptr, key, required=False, min_items=0):
        value = self._get(obj, ptr, key, required)
        if value is None:
            return None
        if not isinstance(value, list):
            raise self.error(f"{ptr}/{key}", f"must be an array, not {json_type(value)}")
        if len(value) < min_items:
            raise self.error(f"{ptr}/{key}", f"must have at least {min_items} item"
                             f"{'s' if min_items > 1 else ''}")
        return value

    def object(self, obj, ptr, key, required=False):
        value = self._get(obj, ptr, key, required)
        if value is not None and not isinstance(value, dict):
            raise self.error(f"{ptr}/{key}", f"must be an object, not {json_type(value)}")
        return value

    def objects(self, obj, ptr, key, required=False, min_items=0):
        """[(i, item, item_pointer)] for an array of objects."""
        items = self.array(obj, ptr, key, required, min_items) or []
        out = []
        for i, item in enumerate(items):
            if not isinstance(item, dict):
                raise self.error(f"{ptr}/{key}/{i}", f"must be an object, not {json_type(item)}")
            out.append((i, item, f"{ptr}/{key}/{i}"))
        return out

    # -- references ---------------------------------------------------------------------

    def index(self, obj, ptr, key, collection, required=False, within=None):
        """An index into top-level ``collection``, or into ``within=(items, owner)`` where the
        array lives inside another object (an animation's samplers)."""
        value = self.integer(obj, ptr, key, required)
        if value is not None:
            self.check_index(value, f"{ptr}/{key}", collection, within)
        return value

    def check_index(self, value, where, collection, within=None):
        if not is_int(value):
            raise self.error(where, f"must be an integer index, not {json_type(value)}")
        if within is not None:
            items, owner = within
            size, name = len(items), collection
        else:
            size, name, owner = self.count(collection), SINGULAR[collection], "file"
        if not 0 <= value < size:
            has = f"the {owner} has {size}" if size else f"the {owner} has none"
            raise self.error(where, f"{name} {value} does not exist ({has})")

    def indices(self, obj, ptr, key, collection, required=False, min_items=0):
        """An array of distinct indices into top-level ``collection``."""
        items = self.array(obj, ptr, key, required, min_items)
        if items is None:
            return None
        seen = {}
        for i, value in enumerate(items):
            self.check_index(value, f"{ptr}/{key}/{i}", collection)
            if value in seen:
                raise self.error(f"{ptr}/{key}/{i}", f"{SINGULAR[collection]} {value} is "
                                 f"listed twice (also at {ptr}/{key}/{seen[value]})")
            seen[value] = i
        return items


def _short(value) -> str:
    if isinstance(value, (list, dict)):
        return "[...]" if isinstance(value, list) else "{...}"
    text = repr(value) if isinstance(value, str) else str(value)
    return text if len(text) <= 40 else text[:37] + "..."
