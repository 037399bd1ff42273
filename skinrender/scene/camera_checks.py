"""A scene file's camera object checked value by value, each problem at its JSON pointer.

The fields, their defaults and which are required are in :data:`FIELDS` and
:data:`DEFAULTS` (and in docs/scene-cameras-and-crowds.md): a camera that passes
:func:`check_camera` is one :func:`skinrender.scene.cameras.camera_path` can follow.
"""

from __future__ import annotations

import math

FOV = 40.0                 # degrees, vertical, the default of every camera type
SMOOTHING = 0.5            # seconds, the follow camera's time constant
OFFSET = (0.0, 1.0, 4.0)   # the follow camera from the hips: 1 m up, 4 m towards +z
ORBIT_HEIGHT = 1.0         # metres above the centre
ORBIT_SPEED = 30.0         # degrees a second: a turn in 12 s
VERTICAL = 1e-9            # |sin| of the angle to y below which a view looks straight down

# type: (required fields, optional fields)
FIELDS = {
    "fixed": (("eye", "target"), ("fov",)),
    "orbit": (("centre", "radius"), ("height", "degrees_per_second", "fov")),
    "follow": (("character",), ("offset", "smoothing", "fov")),
    "path": (("keys",), ("fov",)),
}
KEY_FIELDS = (("time", "eye", "target"), ("fov",))
DEFAULTS = {"fov": FOV, "smoothing": SMOOTHING, "offset": list(OFFSET),
            "height": ORBIT_HEIGHT, "degrees_per_second": ORBIT_SPEED}


class SceneValueError(ValueError):
    """A bad value in a scene file: ``pointer`` is its JSON pointer from the file's root
    (``/camera/keys/2/time``), ``problem`` what is wrong, in words. ``str(error)`` is
    ``pointer: problem``; whoever read the file puts its path in front."""

    def __init__(self, pointer: str, problem: str):
        self.pointer = pointer
        self.problem = problem
        super().__init__(f"{pointer}: {problem}")


def pointer(where: str, *keys) -> str:
    """``where`` and keys as an RFC 6901 JSON pointer: pointer("/camera", "a/b") is
    /camera/a~1b."""
    return where + "".join("/" + str(k).replace("~", "~0").replace("/", "~1") for k in keys)


def check_camera(spec: dict, where: str = "/camera", characters: int | None = None) -> None:
    """Raise SceneValueError at the first bad value of a camera object; ``characters``,
    when given, is how many characters the scene has (a follow camera's ``character``
    must be one of them)."""
    if not isinstance(spec, dict):
        raise SceneValueError(where, f"a camera is an object, not {kind(spec)}")
    if "type" not in spec:
        raise SceneValueError(where, f"no \"type\" (one of {', '.join(FIELDS)})")
    camera_type = spec["type"]
    if not isinstance(camera_type, str) or camera_type not in FIELDS:
        raise SceneValueError(pointer(where, "type"), f"unknown camera type "
                              f"{camera_type!r} (one of {', '.join(FIELDS)})")
    required, optional = FIELDS[camera_type]
    check_fields(spec, where, ("type", *required), optional)
    if "fov" in spec:
        check_fov(spec["fov"], pointer(where, "fov"))
    if camera_type == "fixed":
        check_view(spec, where)
    elif camera_type == "orbit":
        vector(spec["centre"], pointer(where, "centre"))
        positive(spec["radius"], pointer(where, "radius"))
        for name in ("height", "degrees_per_second"):
            if name in spec:
                number(spec[name], pointer(where, name))
    elif camera_type == "follow":
        check_follow(spec, where, characters)
    else:
        check_keys(spec["keys"], pointer(where, "keys"))


def check_fields(spec: dict, where: str, required, optional) -> None:
    """Every required field there, no field unknown."""
    known = (*required, *optional)
    for name in spec:
        if name not in known:
            raise SceneValueError(pointer(where, name), f"unknown field {name!r} "
                                  f"(known: {', '.join(sorted(known))})")
    for name in required:
        if name not in spec:
            raise SceneValueError(where, f"no {name!r} (required: {', '.join(required)})")


def check_follow(spec: dict, where: str, characters: int | None) -> None:
    value = spec["character"]
    at = pointer(where, "character")
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise SceneValueError(at, f"a character is a whole number >= 0 (its place in the "
                              f"scene's list), not {value!r}")
    if characters is not None and value >= characters:
        raise SceneValueError(at, f"character {value} is not in the scene: it has "
                              f"{characters} (0 to {characters - 1})")
    if "offset" in spec:
        offset = vector(spec["offset"], pointer(where, "offset"))
        if not any(offset):
            raise SceneValueError(pointer(where, "offset"), "the offset is zero: the camera "
                                  "would sit in the hips")
        if vertical(offset):
            raise SceneValueError(pointer(where, "offset"), "the offset is straight up or "
                                  "down: with y up the camera's turn about its view is "
                                  "undefined")
    if "smoothing" in spec:
        smoothing = number(spec["smoothing"], pointer(where, "smoothing"))
        if smoothing < 0:
            raise SceneValueError(pointer(where, "smoothing"), f"smoothing is seconds >= 0, "
                                  f"not {smoothing!r}")


def check_keys(keys, where: str) -> None:
    """A path's keys: at least one, each a time, eye, target and optional fov, the times
    strictly increasing."""
    if not isinstance(keys, list):
        raise SceneValueError(where, f"the keys are a list, not {kind(keys)}")
    if not keys:
        raise SceneValueError(where, "a path needs at least 1 key")
    previous = None
    for i, key in enumerate(keys):
        at = pointer(where, i)
        if not isinstance(key, dict):
            raise SceneValueError(at, f"a key is an object, not {kind(key)}")
        check_fields(key, at, *KEY_FIELDS)
        time = number(key["time"], pointer(at, "time"))
        if previous is not None and not time > previous:
            raise SceneValueError(pointer(at, "time"), f"the keys' times must increase: "
                                  f"{time!r} is not after the previous key's {previous!r}")
        previous = time
        check_view(key, at)
        if "fov" in key:
            check_fov(key["fov"], pointer(at, "fov"))


def check_view(spec: dict, where: str) -> None:
    """An eye and a target: apart, and not one straight above the other."""
    eye = vector(spec["eye"], pointer(where, "eye"))
    target = vector(spec["target"], pointer(where, "target"))
    direction = [e - t for e, t in zip(eye, target)]
    if not any(direction):
        raise SceneValueError(pointer(where, "target"), "the target is the eye: the camera "
                              "looks nowhere")
    if vertical(direction):
        raise SceneValueError(pointer(where, "target"), "the target is straight above or "
                              "below the eye: with y up the camera's turn about its view "
                              "is undefined")


def vertical(direction) -> bool:
    """Whether a non-zero (3,) direction is along y (look_at's up) to rounding."""
    x, y, z = direction
    return math.hypot(x, z) <= VERTICAL * math.hypot(x, y, z)


def check_fov(value, where: str) -> float:
    fov = number(value, where)
    if not 0 < fov < 180:
        raise SceneValueError(where, f"the field of view is degrees in (0, 180), not {fov!r}")
    return fov


def positive(value, where: str) -> float:
    result = number(value, where)
    if not result > 0:
        raise SceneValueError(where, f"must be > 0, not {result!r}")
    return result


def number(value, where: str) -> float:
    """A finite JSON number (true and false are not numbers)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise SceneValueError(where, f"a number, not {kind(value)}")
    if not math.isfinite(value):
        raise SceneValueError(where, f"a finite number, not {value!r}")
    return float(value)


def vector(value, where: str) -> list[float]:
    """[x, y, z]: three finite numbers."""
    if not isinstance(value, (list, tuple)) or len(value) != 3:
        raise SceneValueError(where, f"[x, y, z], three numbers, not {kind(value)}")
    return [number(v, f"{where}/{i}") for i, v in enumerate(value)]


def kind(value) -> str:
    """What a JSON value is, in words, for messages."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (list, tuple)):
        return f"a list of {len(value)}"
    if isinstance(value, dict):
        return "an object"
    if isinstance(value, str):
        return f"the string {value!r}"
    return repr(value)
