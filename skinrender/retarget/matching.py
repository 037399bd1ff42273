"""Which joint of the motion's rig drives which joint of the model: by the user's map,
then by exact name, then by normalized name, then through the humanoid conventions.

Each file is first read in the convention that explains the most of its joint names
(:func:`.roles.detect`), which gives its joints their roles (hips, left thigh, ...). A
pair found by name must not contradict those roles: two joints are compatible when
their roles agree, or when neither has one, or when the one without a role faces a role
that its own file gives to no joint. So 3ds Max's LeftShoulder (the upper arm) never
pairs with Mixamo's LeftShoulder (the clavicle), and KayKit's hand.l (its fingers) leaves
CMU's LeftHand to KayKit's wrist.l.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..errors import RetargetError, SkinrenderError
from .joints import candidate_joints, label
from .mapfile import check_map
from .names import normalized
from .roles import describe_role, detect, file_roles, missing_roles

# Exact binding needs the same rest local transforms: rotation and scale entries within
# this, translations within this share of the model's size (files of one rig agree to
# float32 rounding, 1e-7).
REST_TOLERANCE = 1e-4

HOW = ("map", "exact", "normalized", "convention")


@dataclass(frozen=True)
class Pair:
    """target: the model's node; source: the motion rig's node; how: one of HOW; role:
    the humanoid bone they are (from either file's convention), or None."""

    target: int
    source: int
    how: str
    role: str | None


@dataclass(frozen=True)
class JointMatch:
    """The joints of a motion's rig (source) matched to a model's (target).

    pairs: matched joints, in the model's node order; exact: the two rigs share these
    names and rest transforms, so the clip is bound by name as it is; rebased: (with
    exact) the names and rest positions but not the rest orientations (a model's own BVH
    export), so the clip is bound through world rotations (:mod:`.rebase`); torso: for
    retargeting, the model's and the source's nodes strictly between the hips and the
    head (retargeted as chains by arc length); ignored: pairs above the hips, which
    retargeting leaves at rest; at_rest: the model's joints that nothing drives; unused:
    the source's joints that drive nothing. Node indices are each skeleton's own.
    """

    source_label: str
    target_label: str
    source_names: tuple[str, ...]
    target_names: tuple[str, ...]
    pairs: tuple[Pair, ...]
    exact: bool
    conventions: tuple[str | None, str | None]
    torso: tuple[tuple[int, ...], tuple[int, ...]] = ((), ())
    ignored: tuple[Pair, ...] = ()
    at_rest: tuple[int, ...] = ()
    unused: tuple[int, ...] = ()
    rebased: bool = False

    @property
    def mapping(self) -> dict[int, int]:
        """{model node: source node} of the pairs."""
        return {p.target: p.source for p in self.pairs}

    def role_pair(self, role: str) -> Pair | None:
        """The pair with this role, or None."""
        return next((p for p in self.pairs if p.role == role), None)


def match_joints(source, target, mapping: dict | None = None) -> JointMatch:
    """Match the joints of ``source`` (a Model whose clips give the motion) to those of
    ``target`` (the Model to animate); ``mapping`` {source joint name: model joint name}
    overrides and completes the automatic matching (see the module docstring).

    Raises SkinrenderError when no joint matches, or, where the rigs differ (not an exact
    binding), when the hips, a spine joint, the head and both legs (thigh, shin, foot)
    are not all matched, naming those missing and pointing to --map.
    """
    if mapping:
        check_map(mapping, source, target)
    s_nodes, t_nodes = candidate_joints(source), candidate_joints(target)
    s_names = [source.skeleton.names[n] for n in s_nodes]
    t_names = [target.skeleton.names[n] for n in t_nodes]
    s_convention, t_convention = detect(s_names), detect(t_names)
    s_role = dict(zip(s_nodes.tolist(), file_roles(s_names, s_convention)))
    t_role = dict(zip(t_nodes.tolist(), file_roles(t_names, t_convention)))
    found = find_pairs(s_nodes, s_names, s_role, t_nodes, t_names, t_role, mapping or {})
    pairs = tuple(Pair(t, s, how, t_role[t] or s_role[s])
                  for t, (s, how) in sorted(found.items()))
    match = JointMatch(
        source_label=label(source), target_label=label(target),
        source_names=tuple(source.skeleton.names), target_names=tuple(target.skeleton.names),
        pairs=pairs, exact=False,
        conventions=(s_convention and s_convention.title, t_convention and t_convention.title))
    if not pairs:
        raise RetargetError(f"{match.source_label}: none of its joints matches a joint of "
                              f"the model {match.target_label}; name the pairs in a MAP.json "
                              '({"source joint": "model joint"}) and pass --map MAP.json')
    if same_rig(source.skeleton, target.skeleton, pairs):
        return finish(match, True, s_nodes, t_nodes)
    if rebased_rig(source.skeleton, target.skeleton, pairs, s_nodes):
        return finish(dataclasses.replace(match, rebased=True), True, s_nodes, t_nodes)
    missing = missing_roles({p.role for p in pairs if p.role})
    if missing:
        raise RetargetError(
            f"{match.source_label}: cannot retarget onto {match.target_label}: no joint "
            f"matched for {', '.join(missing)}; name the pairs in a MAP.json "
            '({"source joint": "model joint"}) and pass --map MAP.json')
    return finish(match, False, s_nodes, t_nodes, source.skeleton, target.skeleton)


def find_pairs(s_nodes, s_names, s_role, t_nodes, t_names, t_role,
               mapping: dict) -> dict[int, tuple[int, str]]:
    """{model node: (source node, how)}: the map's pairs, then exact names, normalized
    names and roles, each joint taken once (the module docstring says which pairs are
    compatible). Nodes: (J,) arrays; names: their names; roles: node -> role or None."""
    s_present, t_present = set(s_role.values()) - {None}, set(t_role.values()) - {None}

    def compatible(t: int, s: int) -> bool:
        rt, rs = t_role[t], s_role[s]
        if rt and rs:
            return rt == rs
        return (rt or rs) is None or (rt not in s_present if rt else rs not in t_present)

    found: dict[int, tuple[int, str]] = {}
    used: set[int] = set()

    def take(t: int, s: int, how: str) -> None:
        found[t] = (s, how)
        used.add(s)

    s_by_name = first_by(s_nodes, s_names, lambda n: n)
    t_by_name = first_by(t_nodes, t_names, lambda n: n)
    for s_name, t_name in mapping.items():
        take(t_by_name[t_name][0], s_by_name[s_name][0], "map")
    for how, form in (("exact", lambda n: n), ("normalized", normalized)):
        candidates = first_by(s_nodes, s_names, form)
        for t, name in zip(t_nodes.tolist(), t_names):
            if t in found:
                continue
            s = next((s for s in candidates.get(form(name), ()) if s not in used
                      and compatible(t, s)), None)
            if s is not None:
                take(t, s, how)
    by_role = first_by(s_nodes, [s_role[s] for s in s_nodes.tolist()], lambda r: r)
    for t in t_nodes.tolist():
        if t not in found and t_role[t]:
            s = next((s for s in by_role.get(t_role[t], ()) if s not in used), None)
            if s is not None:
                take(t, s, "convention")
    return found


def first_by(nodes: np.ndarray, labels, form) -> dict:
    """{form(label): [nodes with that form, in node order]} (labels None skipped)."""
    out: dict = {}
    for node, text in zip(nodes.tolist(), labels):
        if text is not None:
            out.setdefault(form(text), []).append(node)
    return out


def same_rig(source, target, pairs: tuple[Pair, ...]) -> bool:
    """Whether every pair has the same name and rest local transform in both skeletons
    (within REST_TOLERANCE): one rig in two files."""
    if any(source.names[p.source] != target.names[p.target] for p in pairs):
        return False
    from ..rig import rest_world

    positions = rest_world(target)[target_joints(pairs), :3, 3]
    size = max(float(np.ptp(positions, axis=0).max()), 1e-12) if len(positions) else 1.0
    s = source.rest_local[[p.source for p in pairs]]
    t = target.rest_local[target_joints(pairs)]
    return bool(np.abs(s[:, :3, :3] - t[:, :3, :3]).max() <= REST_TOLERANCE
                and np.abs(s[:, :3, 3] - t[:, :3, 3]).max() <= REST_TOLERANCE * size)


def rebased_rig(source, target, pairs: tuple[Pair, ...], s_nodes) -> bool:
    """Whether every joint of the source pairs with the model's joint of its name at the
    same rest position (orientations aside): one rig whose rest frames one file lost."""
    from .rebase import rest_positions_agree

    return (len(pairs) == len(s_nodes)
            and all(source.names[p.source] == target.names[p.target] for p in pairs)
            and rest_positions_agree(source, target, pairs, REST_TOLERANCE))


def target_joints(pairs) -> list[int]:
    return [p.target for p in pairs]


def path_between(parents: np.ndarray, low: int, high: int) -> list[int] | None:
    """The nodes strictly between ancestor ``low`` and its descendant ``high``, from low
    upwards; None when ``low`` is not an ancestor of ``high``."""
    path = []
    node = int(parents[high])
    while node >= 0 and node != low:
        path.append(node)
        node = int(parents[node])
    return None if node != low else path[::-1]


def is_descendant(parents: np.ndarray, node: int, ancestor: int) -> bool:
    node = int(parents[node])
    while node >= 0:
        if node == ancestor:
            return True
        node = int(parents[node])
    return False


def finish(match: JointMatch, exact: bool, s_nodes, t_nodes, source=None,
           target=None) -> JointMatch:
    """The match with its torso chains, the pairs retargeting ignores, and the joints left
    at rest and unused."""
    torso, ignored = ((), ()), ()
    pairs = match.pairs
    if not exact:
        hips, head = match.role_pair("hips"), match.role_pair("head")
        t_torso = path_between(target.parents, hips.target, head.target)
        s_torso = path_between(source.parents, hips.source, head.source)
        for path, names, what, rig in ((t_torso, target.names, match.target_label, "model"),
                                       (s_torso, source.names, match.source_label, "motion")):
            if path is None:
                raise RetargetError(f"{what}: the {rig}'s head joint is not below its hips "
                                      "joint; name the pairs in a MAP.json and pass --map "
                                      "MAP.json")
        torso = (tuple(t_torso), tuple(s_torso))
        kept, dropped = [], []
        for p in pairs:
            below = p.target == hips.target or (
                is_descendant(target.parents, p.target, hips.target)
                and (p.source == hips.source
                     or is_descendant(source.parents, p.source, hips.source)))
            (kept if below else dropped).append(p)
        pairs, ignored = tuple(kept), tuple(dropped)
        lost = missing_roles({p.role for p in pairs if p.role})
        if lost:     # pairs that cross: say one below the hips in one rig, above in the other
            names = f"{target.names[hips.target]} <- {source.names[hips.source]}"
            raise RetargetError(
                f"{match.source_label}: cannot retarget onto {match.target_label}: the "
                f"joints for {', '.join(lost)} are not below the hips pair ({names}) in "
                "both rigs; the pairs cross: check the joint map (--map)")
    driven_t = {p.target for p in pairs} | set(torso[0])
    driven_s = {p.source for p in pairs} | set(torso[1])
    at_rest = tuple(int(n) for n in t_nodes if int(n) not in driven_t)
    unused = tuple(int(n) for n in s_nodes if int(n) not in driven_s)
    return dataclasses.replace(match, pairs=pairs, exact=exact, torso=torso, ignored=ignored,
                               at_rest=at_rest, unused=unused)


def describe(match: JointMatch) -> list[str]:
    """What ``skinrender info --model M --motion F`` prints about the mapping: how it
    plays, the pairs (one a line), the torso chains, the model's joints left at rest, the
    source's joints unused."""
    s, t = match.source_names, match.target_names
    conventions = [f"{what} ({name or 'no known naming convention'})"
                   for what, name in zip((match.source_label, match.target_label),
                                         match.conventions)]
    how = ("bound by name, as the two files share the rig" if match.exact
           else "retargeted")
    if match.rebased:
        how += " (its rest orientations re-expressed: a BVH joint has none)"
    lines = [f"motion: {conventions[0]} onto {conventions[1]}: {how}"]
    width = max((len(t[p.target]) for p in match.pairs), default=0)
    lines.append(f"matched   {len(match.pairs)} (model joint <- source joint: how, role)")
    lines += [f"  {t[p.target]:<{width}} <- {s[p.source]} ({p.how}"
              + (f", {describe_role(p.role)})" if p.role else ")") for p in match.pairs]
    if any(match.torso):
        lines.append("torso, hips to head, by arc length: model "
                     f"{', '.join(t[n] for n in match.torso[0]) or '(none)'} <- source "
                     f"{', '.join(s[n] for n in match.torso[1]) or '(none)'}")
    if match.ignored:
        lines.append(f"matched above the hips, kept at rest ({len(match.ignored)}): "
                     + ", ".join(f"{t[p.target]} <- {s[p.source]}" for p in match.ignored))
    lines.append(f"model joints left at rest ({len(match.at_rest)}): "
                 + (", ".join(t[n] for n in match.at_rest) or "none"))
    lines.append(f"source joints unused ({len(match.unused)}): "
                 + (", ".join(s[n] for n in match.unused) or "none"))
    return lines
