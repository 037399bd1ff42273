"""Which humanoid bone each joint of a file is: the conventions table
(:mod:`.conventions`) expanded once into name keys, and each file read in the convention
that explains the most of its names.

A role is a string: a central role (``"hips"``, ``"spine"``, ...) or a side and a sided
role (``"left_thigh"``, ``"right_forearm"``).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

from .conventions import CENTRAL_ROLES, CONVENTIONS, SIDED_ROLES
from .names import key

SIDE_MARKERS = {"{Left}": ("Left", "Right"), "{left}": ("left", "right"),
                "{L}": ("L", "R"), "{l}": ("l", "r")}
SIDES = ("left", "right")
ROLES = CENTRAL_ROLES + tuple(f"{side}_{role}" for side in SIDES for role in SIDED_ROLES)

# What retargeting needs: the hips, a spine joint, the head, and both legs to the foot.
LEGS = ("thigh", "shin", "foot")
SPINE_ROLES = ("spine", "chest", "upper_chest")


@dataclass(frozen=True)
class Convention:
    """One convention, expanded: name key -> role ("" for a name without a role)."""

    name: str
    title: str
    roles: dict

    def role(self, joint_name: str) -> str | None:
        """The joint's role in this convention, or None (not one of its names, or a name
        without a role)."""
        return self.roles.get(key(joint_name)) or None


def expand(template: str) -> list[tuple[str, str]]:
    """A table name -> [(side, name)]: both sides for a name with a side marker, else
    [("", name)]."""
    for marker, (left, right) in SIDE_MARKERS.items():
        if marker in template:
            return [("left", template.replace(marker, left)),
                    ("right", template.replace(marker, right))]
    return [("", template)]


def build(name: str, entry: dict) -> Convention:
    """A table entry expanded; a key given two roles, or a sided role's name without a
    side marker, is a mistake in the table (ValueError)."""
    roles: dict[str, str] = {}
    for role, templates in entry.items():
        if role == "title":
            continue
        for template in templates:
            for side, joint in expand(template):
                if role in SIDED_ROLES and not side:
                    raise ValueError(f"{name}: {template!r} ({role}) has no side marker")
                full = "" if role == "other" else (f"{side}_{role}" if side else role)
                k = key(joint)
                if k in roles and roles[k] != full:
                    raise ValueError(f"{name}: {joint!r} is both {roles[k] or 'other'} and "
                                     f"{full or 'other'}")
                roles[k] = full
    return Convention(name, entry["title"], roles)


@lru_cache(maxsize=1)
def conventions() -> tuple[Convention, ...]:
    """Every convention of the table, in its order (which settles ties)."""
    return tuple(build(name, entry) for name, entry in CONVENTIONS.items())


def detect(names) -> Convention | None:
    """The convention that explains the most of ``names`` (the first in the table on a
    tie), or None when none explains any."""
    keys = {key(n) for n in names}
    best, score = None, 0
    for convention in conventions():
        explained = len(keys & convention.roles.keys())
        if explained > score:
            best, score = convention, explained
    return best


def file_roles(names, convention: Convention | None) -> list[str | None]:
    """Each name's role in the file's convention (None where it has none)."""
    if convention is None:
        return [None] * len(names)
    return [convention.role(n) for n in names]


def missing_roles(present: set[str]) -> list[str]:
    """The required roles that ``present`` lacks, as phrases for a message: "the hips",
    "a spine joint", "the head", "the left leg's shin and foot"."""
    missing = []
    if "hips" not in present:
        missing.append("the hips")
    if not present & set(SPINE_ROLES):
        missing.append("a spine joint (spine, chest or upper chest)")
    if "head" not in present:
        missing.append("the head")
    for side in SIDES:
        lacking = [bone for bone in LEGS if f"{side}_{bone}" not in present]
        if lacking:
            missing.append(f"the {side} leg's {' and '.join(lacking)}" if len(lacking) < 3
                           else f"the {side} leg (thigh, shin, foot)")
    return missing


def describe_role(role: str | None) -> str:
    """``"left_upper_arm"`` -> ``"left upper arm"``."""
    return "" if role is None else role.replace("_", " ")
