"""``--map MAP.json``: the joint pairs a user names, ``{"source joint": "model joint"}``,
read and checked against the two rigs."""

from __future__ import annotations

import difflib
import os

from ..errors import FormatError
from ..formats._json import BadJson, json_type, parse_json
from ..formats._text import read_text, shown
from .joints import candidate_joints, label


def pointer(name: str) -> str:
    """The JSON pointer (RFC 6901) of a member of the top-level object."""
    return "/" + name.replace("~", "~0").replace("/", "~1")


def read_map(path: str | os.PathLike, source=None, target=None) -> dict[str, str]:
    """A MAP.json as {source joint name: model joint name}, in the file's order.

    Refused, in one line naming the file and the JSON pointer: text that is not JSON, a
    top level that is not an object, a source joint named twice, a value that is not a
    string; and, when the source and target Models are given, a name that is not one of
    their joints, or a model joint given twice (:func:`check_map`).
    """
    text = read_text(path)

    def pairs(items):
        seen = {}
        for name, value in items:
            if name in seen:
                raise FormatError(path, f"source joint {shown(name)} is mapped twice",
                                  field=pointer(name))
            seen[name] = value
        return seen

    try:
        mapping = parse_json(text, object_pairs_hook=pairs)
    except BadJson as e:
        raise FormatError(path, str(e), line=e.line) from None
    if not isinstance(mapping, dict):
        raise FormatError(path, "not a joint map: the file must hold one JSON object, "
                          f'{{"source joint": "model joint", ...}}, not {json_type(mapping)}')
    for name, value in mapping.items():
        if not isinstance(value, str):
            raise FormatError(path, f"{json_type(value)} where a model joint's name (a string) "
                              "belongs", field=pointer(name))
    if source is not None and target is not None:
        check_map(mapping, source, target, os.fspath(path))
    return mapping


def check_map(mapping: dict, source, target, where: str = "the joint map") -> None:
    """Every key a joint of ``source`` and every value a joint of ``target`` (Models),
    no model joint given twice; FormatError at the pair's JSON pointer otherwise."""
    source_names = [source.skeleton.names[n] for n in candidate_joints(source)]
    target_names = [target.skeleton.names[n] for n in candidate_joints(target)]
    given: dict[str, str] = {}
    for name, value in mapping.items():
        if not isinstance(name, str) or not isinstance(value, str):
            raise FormatError(where, "names must be strings", field=pointer(str(name)))
        if name not in source_names:
            raise FormatError(where, f"{shown(name)} is not a joint of the motion "
                              f"{label(source)}{suggestion(name, source_names)}",
                              field=pointer(name))
        if value not in target_names:
            raise FormatError(where, f"{shown(value)} is not a joint of the model "
                              f"{label(target)}{suggestion(value, target_names)}",
                              field=pointer(name))
        for text, names, what in ((name, source_names, f"the motion {label(source)}"),
                                  (value, target_names, f"the model {label(target)}")):
            if names.count(text) > 1:
                raise FormatError(where, f"{shown(text)} names {names.count(text)} joints of "
                                  f"{what}; a map cannot tell them apart", field=pointer(name))
        if value in given:
            raise FormatError(where, f"model joint {shown(value)} is already mapped from "
                              f"{shown(given[value])} ({pointer(given[value])})",
                              field=pointer(name))
        given[value] = name


def suggestion(name: str, names: list[str]) -> str:
    """' (did you mean 'X'?)' for the closest of ``names``, or ''."""
    close = difflib.get_close_matches(name, names, n=1, cutoff=0.6)
    return f" (did you mean {shown(close[0])}?)" if close else ""


