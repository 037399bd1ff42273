"""A scene file, read and checked field by field (``scene.schema.json`` beside this module
is its schema; the docs' Scenes page describes every field): the characters (a model,
its motion, where it stands), an optional set, the camera, the duration and the frame
rate, and an optional crowd drawn from a seed. Every problem is one
:class:`SceneFileError` naming the file and the JSON pointer of the bad value (exit 2);
relative paths resolve against the scene file's folder.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import FormatError

TOP_FIELDS = ("$schema", "characters", "set", "camera", "duration", "fps", "crowd")
CHARACTER_FIELDS = ("model", "clip", "motion", "motion_clip", "map", "foot_lock",
                    "position", "heading", "start", "speed", "scale", "body", "rig",
                    "seed", "betas", "name")
SET_FIELDS = ("file", "position", "heading", "scale")
CROWD_FIELDS = ("count", "models", "motions", "seed", "body")
CAMERA_TYPES = ("fixed", "orbit", "follow", "path")
MAX_CHARACTERS = 1000
MAX_FPS = 240.0


class SceneFileError(FormatError):
    """A bad value in a scene file: ``path: pointer: problem``; a usage error (exit 2)."""

    exit_code = 2

    def __init__(self, path, pointer: str, problem: str):
        super().__init__(path, problem, field=pointer or "/")
        self.pointer = pointer


@dataclass(frozen=True)
class CharacterSpec:
    """One character as the file gives it, paths resolved (see the docs' Scenes page)."""

    model: str
    clip: str | int | None = None
    motion: str | None = None
    motion_clip: str | int | None = None
    map: str | None = None
    foot_lock: bool = True
    position: tuple[float, float] = (0.0, 0.0)
    heading: float = 0.0
    start: float = 0.0
    speed: float = 1.0
    scale: float = 1.0
    body: str | None = None
    rig: str | None = None
    seed: int | None = None
    betas: tuple[float, ...] | None = None
    name: str | None = None


@dataclass(frozen=True)
class SetSpec:
    """The static environment: a glTF or OBJ file, placed as a character is."""

    file: str
    position: tuple[float, float] = (0.0, 0.0)
    heading: float = 0.0
    scale: float = 1.0


@dataclass(frozen=True)
class CrowdSpec:
    """N characters drawn from ``models`` (paths, folders or ``human``) and the motions
    in the folder ``motions``, placed with ``seed``."""

    count: int
    models: tuple[str, ...]
    motions: str | None = None
    seed: int = 0
    body: str | None = None


@dataclass(frozen=True)
class SceneSpec:
    """A checked scene file: ``source`` its path (None for a scene built in code)."""

    characters: tuple[CharacterSpec, ...] = ()
    set: SetSpec | None = None
    camera: dict | None = None
    duration: float | None = None
    fps: float | None = None
    crowd: CrowdSpec | None = None
    source: str | None = field(default=None, compare=False)


def read_scene(path: str | os.PathLike) -> SceneSpec:
    """The scene file at ``path``, checked (:class:`SceneFileError`)."""
    from ..formats._json import BadJson, parse_json

    path = os.fspath(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise SceneFileError(path, "", "no such scene file") from None
    except (OSError, UnicodeDecodeError) as e:
        raise SceneFileError(path, "", f"cannot read it ({e})") from None
    try:
        document = parse_json(text, object_pairs_hook=_no_repeats(path))
    except BadJson as e:
        where = "" if e.line is None else f" at line {e.line}"
        raise SceneFileError(path, "", f"{e}{where}") from None
    return check_scene(document, path, Path(path).resolve().parent)


def _no_repeats(path: str):
    def pairs(items):
        seen = {}
        for key, value in items:
            if key in seen:
                raise SceneFileError(path, "", f"the key {key!r} is given twice")
            seen[key] = value
        return seen
    return pairs


class _Checker:
    """Checks values, each by its JSON pointer, against the file's rules."""

    def __init__(self, path: str, folder: Path | None, known=()):
        self.path, self.folder, self.known = path, folder, tuple(known)

    def fail(self, pointer: str, problem: str):
        raise SceneFileError(self.path, pointer, problem)

    def object(self, value, pointer: str, fields: tuple) -> dict:
        if not isinstance(value, dict):
            self.fail(pointer, f"must be an object, not {_type(value)}")
        for key in value:
            if key not in fields:
                self.fail(f"{pointer}/{_escape(key)}", f"unknown field; the fields are "
                          f"{', '.join(f for f in fields if f != '$schema')}")
        return value

    def number(self, value, pointer: str, low=None, high=None, above=None) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(pointer, f"must be a number, not {_type(value)}")
        if not math.isfinite(value):        # JSON's 1e309 reads as infinity
            self.fail(pointer, f"must be a finite number, not {value}")
        if above is not None and not value > above:
            self.fail(pointer, f"must be above {above:g}, not {value:g}")
        if (low is not None and value < low) or (high is not None and value > high):
            self.fail(pointer, f"must be in {low:g}..{high:g}, not {value:g}")
        return float(value)

    def integer(self, value, pointer: str, low: int, high: int) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            self.fail(pointer, f"must be a whole number, not {_type(value)}")
        if not low <= value <= high:
            self.fail(pointer, f"must be in {low}..{high}, not {value}")
        return int(value)

    def text(self, value, pointer: str) -> str:
        if not isinstance(value, str) or not value:
            self.fail(pointer, f"must be a non-empty string, not {_type(value)}")
        return value

    def key(self, value, pointer: str) -> str | int:
        """A clip by name or by index."""
        if isinstance(value, bool) or not isinstance(value, (str, int)):
            self.fail(pointer, f"must be a clip's name or index, not {_type(value)}")
        if isinstance(value, int) and value < 0:
            self.fail(pointer, f"must be an index 0 or more, not {value}")
        return value

    def pair(self, value, pointer: str) -> tuple[float, float]:
        if not isinstance(value, list) or len(value) != 2:
            self.fail(pointer, "must be [x, z], two numbers (metres on the floor)")
        return tuple(self.number(v, f"{pointer}/{i}") for i, v in enumerate(value))

    def file(self, value, pointer: str, bundled=()) -> str:
        """A path resolved against the scene file's folder (a bundled name as it is),
        that must be there."""
        value = self.text(value, pointer)
        if value in bundled or value in self.known:
            return value
        path = value if self.folder is None or os.path.isabs(value) else str(self.folder / value)
        if not os.path.exists(path):
            self.fail(pointer, f"no such file or folder: {path}")
        return path


def check_scene(document, path: str = "scene", folder: Path | None = None,
                known=()) -> SceneSpec:
    """A parsed scene document checked into a :class:`SceneSpec` (``path`` names it in
    errors; ``folder`` is what relative paths resolve against, None: as given;
    ``known``: names that stand for models given in code, taken as they are)."""
    check = _Checker(path, folder, known)
    check.object(document, "", TOP_FIELDS)
    characters = document.get("characters", [])
    if not isinstance(characters, list):
        check.fail("/characters", f"must be a list, not {_type(characters)}")
    if not characters and "crowd" not in document:
        check.fail("/characters", "no characters (give at least one, or a crowd)")
    if len(characters) > MAX_CHARACTERS:
        check.fail("/characters", f"{len(characters)} characters; at most {MAX_CHARACTERS}")
    specs = tuple(_character(check, c, f"/characters/{i}") for i, c in enumerate(characters))
    set_spec = None if document.get("set") is None else _set(check, document["set"])
    camera = document.get("camera")
    if camera is not None:
        _camera(check, camera, len(specs) + _crowd_count(document))
    duration = None if "duration" not in document else \
        check.number(document["duration"], "/duration", above=0.0)
    fps = None if "fps" not in document else \
        check.number(document["fps"], "/fps", 0.01, MAX_FPS)
    crowd = None if document.get("crowd") is None else _crowd(check, document["crowd"])
    return SceneSpec(specs, set_spec, camera, duration, fps, crowd, source=path)


def _character(check: _Checker, value, pointer: str) -> CharacterSpec:
    from ..loading import bundled_model_names

    check.object(value, pointer, CHARACTER_FIELDS)
    if "model" not in value:
        check.fail(f"{pointer}/model", "missing: every character names its model")
    get = value.get
    spec = CharacterSpec(model=check.file(value["model"], f"{pointer}/model",
                                          (*bundled_model_names(), "human")))
    fields = {}
    if get("clip") is not None:
        fields["clip"] = check.key(get("clip"), f"{pointer}/clip")
    if get("motion") is not None:
        if "clip" in fields:
            check.fail(f"{pointer}/motion", "excludes clip: a clip is one of the model's own")
        fields["motion"] = check.file(get("motion"), f"{pointer}/motion")
    for name in ("motion_clip", "map"):
        if get(name) is not None:
            if "motion" not in fields:
                check.fail(f"{pointer}/{name}", "needs motion (another file's motion)")
            fields[name] = check.key(get(name), f"{pointer}/{name}") if name == "motion_clip" \
                else check.file(get(name), f"{pointer}/{name}")
    if "foot_lock" in value:
        if not isinstance(value["foot_lock"], bool):
            check.fail(f"{pointer}/foot_lock", "must be true or false")
        fields["foot_lock"] = value["foot_lock"]
    if "position" in value:
        fields["position"] = check.pair(value["position"], f"{pointer}/position")
    for name, low, high, above in (("heading", -3600.0, 3600.0, None),
                                   ("start", 0.0, 1e6, None),
                                   ("speed", None, None, 0.0), ("scale", None, None, 0.0)):
        if name in value:
            fields[name] = check.number(value[name], f"{pointer}/{name}", low, high, above)
    for name in ("rig", "name"):
        if get(name) is not None:
            fields[name] = check.text(get(name), f"{pointer}/{name}")
    if get("body") is not None:     # "random", "gender=0.2,...", or {"gender": 0.2, ...}
        body = get("body")
        if not isinstance(body, (str, dict)) or not body:
            check.fail(f"{pointer}/body", f"must be a string or an object, not {_type(body)}")
        fields["body"] = body
    if get("seed") is not None:
        fields["seed"] = check.integer(get("seed"), f"{pointer}/seed", 0, 2 ** 63 - 1)
    if get("betas") is not None:
        betas = get("betas")
        if not isinstance(betas, list) or not betas:
            check.fail(f"{pointer}/betas", "must be a list of numbers")
        fields["betas"] = tuple(check.number(b, f"{pointer}/betas/{i}")
                                for i, b in enumerate(betas))
    import dataclasses

    return dataclasses.replace(spec, **fields)


def _set(check: _Checker, value) -> SetSpec:
    if isinstance(value, str):
        value = {"file": value}
    check.object(value, "/set", SET_FIELDS)
    if "file" not in value:
        check.fail("/set/file", "missing: the set's glTF or OBJ file")
    file = check.file(value["file"], "/set/file")
    if not file.lower().endswith((".gltf", ".glb", ".obj")):
        check.fail("/set/file", f"{value['file']!r} is no .gltf, .glb or .obj file")
    fields = {}
    if "position" in value:
        fields["position"] = check.pair(value["position"], "/set/position")
    if "heading" in value:
        fields["heading"] = check.number(value["heading"], "/set/heading", -3600.0, 3600.0)
    if "scale" in value:
        fields["scale"] = check.number(value["scale"], "/set/scale", above=0.0)
    return SetSpec(file, **fields)


def _camera(check: _Checker, value, characters: int) -> None:
    """The camera's type here; its fields by :func:`.cameras.check_camera`."""
    if not isinstance(value, dict):
        check.fail("/camera", f"must be an object, not {_type(value)}")
    kind = value.get("type")
    if kind not in CAMERA_TYPES:
        check.fail("/camera/type", f"must be one of {', '.join(CAMERA_TYPES)}, not "
                   f"{kind!r}" if "type" in value else "missing: the camera's type "
                   f"({', '.join(CAMERA_TYPES)})")
    if kind == "follow" and isinstance(value.get("character"), int) \
            and not isinstance(value.get("character"), bool) \
            and not 0 <= value["character"] < max(characters, 1):
        check.fail("/camera/character", f"no character {value['character']}: the scene "
                   f"has {characters}")
    from .cameras import SceneValueError, check_camera

    try:
        check_camera(value, "/camera")
    except SceneValueError as e:
        check.fail(getattr(e, "pointer", "/camera"), getattr(e, "problem", str(e)))


def _crowd_count(document) -> int:
    crowd = document.get("crowd")
    count = crowd.get("count") if isinstance(crowd, dict) else None
    return count if isinstance(count, int) and not isinstance(count, bool) else 0


def _crowd(check: _Checker, value) -> CrowdSpec:
    check.object(value, "/crowd", CROWD_FIELDS)
    for name in ("count", "models"):
        if name not in value:
            check.fail(f"/crowd/{name}", "missing")
    count = check.integer(value["count"], "/crowd/count", 1, MAX_CHARACTERS)
    models = value["models"]
    if isinstance(models, str):
        models = [models]
    if not isinstance(models, list) or not models:
        check.fail("/crowd/models", "must be a list of models (paths, folders or human)")
    from ..loading import bundled_model_names

    resolved = tuple(check.file(m, f"/crowd/models/{i}", (*bundled_model_names(), "human"))
                     for i, m in enumerate(models))
    motions = None if value.get("motions") is None else \
        check.file(value["motions"], "/crowd/motions")
    seed = check.integer(value.get("seed", 0), "/crowd/seed", 0, 2 ** 63 - 1)
    body = None if value.get("body") is None else check.text(value["body"], "/crowd/body")
    return CrowdSpec(count, resolved, motions, seed, body)


def _escape(key: str) -> str:
    """A key as one token of a JSON pointer (RFC 6901)."""
    return str(key).replace("~", "~0").replace("/", "~1")


def _type(value) -> str:
    from ..formats._json import json_type

    return json_type(value)
