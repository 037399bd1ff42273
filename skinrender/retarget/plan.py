"""What retargeting works out once, at rest, before any frame: which source joints drive
each model joint, the model's rest turned onto the source's (the aligned rest), and the
hips' travel.

Notation: R_s(t), R_m(t) are the world rotations of source and model joints, R_s0, R_m0
at rest. The model joint j driven by source joint s takes the world rotation
R_m(t) = D_s(t) · A_j, where D_s(t) = R_s(t) · R_s0^T is the source's change of world
orientation from its rest, and A_j = Q_j · G · R_m0 the model's aligned rest:

- G turns the model's body frame at rest (left: right thigh to left thigh; up: hips to
  head; forward: left x up) onto the source's: facing and up follow the source.
- Q_j turns the bone j points along (to the joint it drives' matched child, or, where
  there is none or it has no length, for a hand, fingers or foot to the mean of its
  children and End Sites) onto the source's bone: a T-pose source drives an A-pose
  character correctly. The twist about the bone comes from a second
  axis: for the joints of an arm or a leg, the axis its elbow or knee bends about
  (:mod:`.hinges`), which Q_j turns onto the source's; for the others the source's body
  axis farthest from both bones (forward, or left for a bone pointing forwards). A joint
  without a bone direction (no matched child, or no length: a head, toes) keeps its rest
  orientation relative to the body: Q_j is the identity.
- Joints strictly between the hips and the head follow the source's torso as a chain:
  each model segment takes the source's orientation change at the same fraction of the
  hips-to-head arc length (midpoints of segments, slerped between the two source
  segments around it), aligned to the source's rest direction there.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import RetargetError, SkinrenderError
from ..model import Skeleton
from ..rig import rest_world
from .body import body_frame, frame_map, hinge_map, rotation_part, unit
from .hinges import model_axes, source_axes
from .matching import JointMatch, is_descendant
from .torso import chain_drivers, shoulder_line

GROUND_KEYS = 600        # the model's lowest point is looked for at this many instants
# Joints that take only the swing of their source's turn (their bone's direction), not its
# twist about the bone: a clavicle's twist carries no motion a skin shows, and a take may
# put half a turn there that the upper arm undoes (Bandai Namco's runs do), which would
# fold the skin of a shoulder that follows its bones.
SWING_ROLES = ("left_shoulder", "right_shoulder")
TIP_ROLES = ("left_hand", "right_hand", "left_foot", "right_foot", "left_fingers",
             "right_fingers")


@dataclass(frozen=True)
class Level:
    """One depth of the model's hierarchy as retargeting poses it.

    nodes: (n,) the level's nodes; parents: (n,) their parents (-1 for roots); driven:
    (d,) positions in ``nodes`` of the driven ones; columns: (d,) their columns in the
    driven rotations; hips: position in ``nodes`` of the hips, or -1.
    """

    nodes: np.ndarray
    parents: np.ndarray
    driven: np.ndarray
    columns: np.ndarray
    hips: int


@dataclass(frozen=True)
class Plan:
    """Everything a frame of retargeting needs, as arrays.

    source: the source skeleton; clip: the source clip; drivers: (K,) source nodes whose
    change of orientation is used, rest_inverse: (K, 3, 3) their R_s0^T. Model joints
    driven one to one: direct: (M1,) model nodes, direct_driver: (M1,) indices into
    drivers, direct_aligned: (M1, 3, 3) their A_j. Torso chain: chain: (M2,) model nodes
    from the hips up, chain_a, chain_b: (M2,) indices into drivers, chain_w: (M2,) slerp
    weights, chain_aligned: (M2, 3, 3), chain_vectors: (M2, 3) each chain segment in its
    joint's rest frame (R_m0^T times the world segment); hips_vector: (3,) the hips'
    segment so. hips, head: the source's hips and head nodes (their world positions give
    the travel and the hips-to-head line); target_hips: the model's hips node, hips_column
    its column in direct. scale: the legs' length ratio, model over source; origin: (3,)
    the model's hips are at origin + scale · the source's hips (world). levels: the
    model's hierarchy (see :class:`Level`). swing: (W,) positions in direct of the joints
    that take their turn's swing alone (SWING_ROLES), swing_bones: (W, 3) their bones in
    their rest frames (unit), the direction the swing turns. shoulders: (2,) the source's
    left and right upper arms (empty where either is unmatched), shoulder_vectors: (M2 + 1,
    3) the model's right-to-left upper arm line at rest in the rest frame of the hips and
    of each chain joint: the torso's twist follows the source's shoulder line, not its
    chest joint's turn.
    """

    source: Skeleton
    clip: object
    drivers: np.ndarray
    rest_inverse: np.ndarray
    direct: np.ndarray
    direct_driver: np.ndarray
    direct_aligned: np.ndarray
    chain: np.ndarray
    chain_a: np.ndarray
    chain_b: np.ndarray
    chain_w: np.ndarray
    chain_aligned: np.ndarray
    chain_vectors: np.ndarray
    hips_vector: np.ndarray
    hips: int
    head: int
    target_hips: int
    hips_column: int
    scale: float
    origin: np.ndarray
    levels: tuple[Level, ...]
    swing: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    swing_bones: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    shoulders: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    shoulder_vectors: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))


def build_plan(target_model, source_model, clip, match: JointMatch) -> Plan:
    """The plan for retargeting ``clip`` (of Model ``source_model``) onto Model
    ``target_model``."""
    target, source = target_model.skeleton, source_model.skeleton
    t_world, s_world = rest_world(target), rest_world(source)
    t_rot, s_rot = rotation_part(t_world[:, :3, :3]), rotation_part(s_world[:, :3, :3])
    t_pos, s_pos = t_world[:, :3, 3], s_world[:, :3, 3]
    hips, head = match.role_pair("hips"), match.role_pair("head")
    t_frame, s_frame = body_frames(match, t_pos, s_pos)
    turn = s_frame @ t_frame.T                                     # G

    chain_t = [hips.target, *match.torso[0], head.target]
    chain_s = [hips.source, *match.torso[1], head.source]
    alignments: dict[int, np.ndarray] = {hips.target: np.eye(3)}  # Q_j (G apart)
    chain = chain_drivers(chain_t, chain_s, t_pos, s_pos, turn, s_frame, alignments)
    sources = {p.target: p.source for p in match.pairs if p.target not in chain_t[1:-1]}
    hinges = (model_axes(t_pos, match, t_frame),
              source_axes(source, clip, ground_times(clip), match, s_pos, s_rot, s_frame))
    ends = (end_points(target_model, t_world), end_points(source_model, s_world))
    size_t = extent(t_pos)
    for node in level_order(target, sources):
        if node not in alignments:
            alignments[node] = bone_alignment(node, sources, match, target, source, t_pos,
                                              s_pos, turn, s_frame, hinges, ends, size_t,
                                              extent(s_pos))

    direct = np.array(sorted(sources), dtype=np.int64)
    drivers = sorted({sources[n] for n in direct} | set(chain["a"]) | set(chain["b"]))
    column = {s: k for k, s in enumerate(drivers)}
    drivers = np.array(drivers, dtype=np.int64)
    chain_nodes = np.array(chain_t[1:-1], dtype=np.int64)
    scale, origin = travel(match, t_pos, s_pos)
    swing, swing_bones = swing_joints(match, direct, sources, target, source, t_pos, t_rot)
    shoulders, shoulder_vectors = shoulder_line(match, hips.target, chain_nodes, t_pos, t_rot)
    return Plan(
        source=source, clip=clip, drivers=drivers,
        rest_inverse=np.swapaxes(s_rot[drivers], -1, -2),
        direct=direct,
        direct_driver=np.array([column[sources[n]] for n in direct], dtype=np.int64),
        direct_aligned=aligned_rest(direct, alignments, turn, t_rot),
        chain=chain_nodes, chain_a=np.array([column[s] for s in chain["a"]], dtype=np.int64),
        chain_b=np.array([column[s] for s in chain["b"]], dtype=np.int64),
        chain_w=np.array(chain["w"], dtype=np.float64),
        chain_aligned=aligned_rest(chain_nodes, alignments, turn, t_rot),
        chain_vectors=np.array([t_rot[n].T @ v for n, v in zip(chain_nodes, chain["vectors"])])
        .reshape(-1, 3),
        hips_vector=t_rot[hips.target].T @ (t_pos[chain_t[1]] - t_pos[hips.target]),
        hips=hips.source, head=head.source, target_hips=hips.target,
        hips_column=int(np.searchsorted(direct, hips.target)),
        scale=scale, origin=origin,
        levels=levels(target, direct, chain_nodes, hips.target),
        swing=swing, swing_bones=swing_bones, shoulders=shoulders,
        shoulder_vectors=shoulder_vectors)


def swing_joints(match, direct, sources, target, source, t_pos, t_rot):
    """(W,) the positions in ``direct`` of the joints of SWING_ROLES with a matched child,
    and (W, 3) each one's bone to that child in its rest frame (unit)."""
    roles = {p.target: p.role for p in match.pairs}
    columns, bones = [], []
    for k, node in enumerate(direct.tolist()):
        child = matched_child(node, sources, target, source) \
            if roles.get(node) in SWING_ROLES else None
        if child is None:
            continue
        bone = t_rot[node].T @ (t_pos[child] - t_pos[node])
        if np.linalg.norm(bone) > 1e-9 * extent(t_pos):
            columns.append(k)
            bones.append(unit(bone))
    return np.array(columns, dtype=np.int64), np.array(bones, dtype=np.float64).reshape(-1, 3)


LEFT_RIGHT = ("thigh", "upper_arm", "shin", "foot")    # what tells left from right


def aligned_rest(nodes, alignments: dict, turn: np.ndarray, rest: np.ndarray) -> np.ndarray:
    """(M, 3, 3) A_j = Q_j · G · R_m0 of ``nodes``; rest: (N, 3, 3) R_m0 of every node."""
    if not len(nodes):
        return np.zeros((0, 3, 3))
    return np.stack([alignments[int(n)] @ turn @ rest[n] for n in nodes])


def body_frames(match: JointMatch, t_pos: np.ndarray, s_pos: np.ndarray):
    """The model's and the source's body frames at rest ((3, 3) each, see
    :func:`.body.body_frame`): up from the hips to the head, left from the right thigh to
    the left (the upper arms', shins' or feet' where the thighs do not tell)."""
    hips, head = match.role_pair("hips"), match.role_pair("head")
    for bone in LEFT_RIGHT:
        left, right = match.role_pair(f"left_{bone}"), match.role_pair(f"right_{bone}")
        if left is None or right is None:
            continue
        try:
            return (body_frame(t_pos[head.target] - t_pos[hips.target],
                               t_pos[left.target] - t_pos[right.target], match.target_label),
                    body_frame(s_pos[head.source] - s_pos[hips.source],
                               s_pos[left.source] - s_pos[right.source], match.source_label))
        except SkinrenderError as error:
            last = error
    raise last


def extent(positions: np.ndarray) -> float:
    """The largest side of the box around (N, 3) points (1 for a single point)."""
    size = float(np.ptp(positions, axis=0).max()) if len(positions) > 1 else 0.0
    return size if size > 0 else 1.0


def level_order(skeleton: Skeleton, nodes) -> list[int]:
    """``nodes`` ordered parents first."""
    return [int(n) for level in skeleton.levels for n in level if int(n) in nodes]


def bone_alignment(node, sources, match, target, source, t_pos, s_pos, turn, s_frame, hinges,
               ends, size_t, size_s) -> np.ndarray:
    """Q_j for a model joint driven one to one (see the module docstring); hinges: the
    model's and the source's bending axes at rest ({node: (3,)}, :mod:`.hinges`); ends:
    their bone tips that are not nodes ({node: [(3,) rest positions]})."""
    s = sources[node]
    child = matched_child(node, sources, target, source)
    role = next((p.role for p in match.pairs if p.target == node), None)
    found = []
    if child is not None:
        found.append((t_pos[child] - t_pos[node], s_pos[sources[child]] - s_pos[s]))
    if role in TIP_ROLES:
        found.append((tip(target, t_pos, node, size_t, ends[0]),
                      tip(source, s_pos, s, size_s, ends[1])))
    usable = [(d_t, d_s) for d_t, d_s in found if d_t is not None and d_s is not None
              and np.linalg.norm(d_t) > 1e-6 * size_t and np.linalg.norm(d_s) > 1e-6 * size_s]
    if not usable:
        return np.eye(3)
    d_t, d_s = usable[0]
    if node in hinges[0] and s in hinges[1]:
        bent = hinge_map(unit(turn @ d_t), turn @ hinges[0][node], unit(d_s), hinges[1][s])
        if bent is not None:
            return bent
    return frame_map(unit(turn @ d_t), unit(d_s), s_frame)


def matched_child(node: int, sources: dict, target: Skeleton, source: Skeleton) -> int | None:
    """The nearest model descendant of ``node`` driven one to one by a descendant of
    ``node``'s source joint (the lowest node index among the nearest), or None."""
    children = [np.flatnonzero(target.parents == node)]
    while len(children[-1]):
        hits = [int(c) for c in children[-1] if int(c) in sources
                and is_descendant(source.parents, sources[int(c)], sources[node])]
        if hits:
            return min(hits)
        children.append(np.flatnonzero(np.isin(target.parents, children[-1])))
    return None


def tip(skeleton: Skeleton, positions: np.ndarray, node: int, size: float, end_sites: dict):
    """(3,) from ``node`` to the mean of its children and bone tips (through children of
    no length), or None for a leaf."""
    ends, frontier = [], [node]
    while frontier:
        children = np.flatnonzero(np.isin(skeleton.parents, frontier))
        points = [*positions[children], *[p for n in frontier for p in end_sites.get(n, ())]]
        far = [p for p in points if np.linalg.norm(p - positions[node]) > 1e-6 * size]
        ends.extend(far)
        near = np.linalg.norm(positions[children] - positions[node], axis=-1) <= 1e-6 * size
        frontier = children[near].tolist()
    return None if not ends else np.mean(ends, axis=0) - positions[node]


def end_points(model, world: np.ndarray) -> dict[int, list[np.ndarray]]:
    """{node: the rest world positions of its bone tips that are not nodes} (a BVH's End
    Sites, ``Model.end_sites``: offsets in the node's frame)."""
    out: dict[int, list[np.ndarray]] = {}
    for node, offset in getattr(model, "end_sites", ()):
        out.setdefault(int(node), []).append(world[node, :3, :3] @ np.asarray(offset, float)
                                             + world[node, :3, 3])
    return out


def leg_length(positions: np.ndarray, match: JointMatch, side: str, which: str) -> float:
    """Thigh plus shin of one leg at rest (``which``: "target" or "source")."""
    nodes = [getattr(match.role_pair(f"{side}_{bone}"), which)
             for bone in ("thigh", "shin", "foot")]
    p = positions[nodes]
    return float(np.linalg.norm(p[1] - p[0]) + np.linalg.norm(p[2] - p[1]))


def travel(match: JointMatch, t_pos: np.ndarray, s_pos: np.ndarray):
    """The hips' travel: (scale, origin). The model's hips go to origin + scale · (the
    source's hips), scale being the ratio of the legs' lengths (thigh plus shin, model over
    source, both sides averaged); origin puts them at their rest place when the source's
    hips are at theirs. Its height is provisional: :func:`.clip.on_the_ground` sets it."""
    lengths = [(leg_length(t_pos, match, side, "target"),
                leg_length(s_pos, match, side, "source")) for side in ("left", "right")]
    model_legs, source_legs = (sum(x) / 2 for x in zip(*lengths))
    for legs, label in ((source_legs, match.source_label), (model_legs, match.target_label)):
        if legs <= 0:
            raise RetargetError(f"{label}: its legs have no length at rest")
    scale = model_legs / source_legs
    hips = match.role_pair("hips")
    return scale, t_pos[hips.target] - scale * s_pos[hips.source]


def ground_times(clip) -> np.ndarray:
    """The instants at which the model's lowest point over the clip is looked for: the
    clip's keys, at most GROUND_KEYS of them, evenly chosen."""
    times = key_times(clip)
    if len(times) > GROUND_KEYS:
        times = times[np.linspace(0, len(times) - 1, GROUND_KEYS).round().astype(np.int64)]
    return times


def key_times(clip) -> np.ndarray:
    """(K,) the clip's key times, ascending (every channel's, merged): a BVH's k · Frame
    Time. A clip without channels gives 30 instants a second over its duration, and its
    end."""
    channels = getattr(clip, "channels", ())
    if channels:
        return np.unique(np.concatenate([np.asarray(c.times, dtype=np.float64)
                                         for c in channels]))
    duration = float(clip.duration)
    count = max(1, int(np.ceil(duration * 30)))
    return np.linspace(0.0, duration, count + 1) if duration > 0 else np.zeros(1)


def levels(target: Skeleton, direct: np.ndarray, chain: np.ndarray,
           hips: int) -> tuple[Level, ...]:
    """The model's levels with their driven nodes' columns (direct first, then chain)."""
    column = {int(n): k for k, n in enumerate(direct)}
    column.update({int(n): len(direct) + k for k, n in enumerate(chain)})
    out = []
    for nodes in target.levels:
        driven = np.array([i for i, n in enumerate(nodes) if int(n) in column], dtype=np.int64)
        columns = np.array([column[int(nodes[i])] for i in driven], dtype=np.int64)
        out.append(Level(nodes=nodes, parents=target.parents[nodes], driven=driven,
                         columns=columns,
                         hips=next((i for i, n in enumerate(nodes) if int(n) == hips), -1)))
    return tuple(out)
