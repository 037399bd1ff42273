"""The torso's part of a retargeting plan: which source joints drive each model joint
between the hips and the head (the chain, by arc length), and the shoulder line the
chain's twist follows (see :mod:`.plan` and :mod:`.clip`)."""

from __future__ import annotations

import numpy as np

from .body import frame_map, unit


def chain_drivers(chain_t, chain_s, t_pos, s_pos, turn, s_frame, alignments) -> dict:
    """The torso's drivers: for each model node strictly between hips and head, the two
    source joints around its segment's midpoint fraction of the arc and the slerp weight
    between them; its Q (into ``alignments``) and its world segment at rest.

    chain_t, chain_s: the nodes from the hips to the head; t_pos, s_pos: (N, 3) rest
    positions; turn: G; s_frame: the source's body frame. Returns {"a", "b", "w",
    "vectors"}: lists, one entry per model node strictly between hips and head."""
    s_segments = s_pos[chain_s[1:]] - s_pos[chain_s[:-1]]
    s_lengths = np.linalg.norm(s_segments, axis=-1)
    total = s_lengths.sum()
    keep = s_lengths > 1e-6 * total          # zero-length joints turn nothing they carry
    middles = ((np.cumsum(s_lengths) - s_lengths / 2) / total)[keep]
    owners = np.asarray(chain_s[:-1])[keep]
    directions = s_segments[keep] / s_lengths[keep, None]
    t_segments = t_pos[chain_t[1:]] - t_pos[chain_t[:-1]]
    t_lengths = np.linalg.norm(t_segments, axis=-1)
    fractions = (np.cumsum(t_lengths) - t_lengths / 2) / t_lengths.sum()
    out = {"a": [], "b": [], "w": [], "vectors": []}
    for i in range(1, len(chain_t) - 1):
        k = int(np.clip(np.searchsorted(middles, fractions[i], side="right") - 1, 0,
                        len(middles) - 1))
        if fractions[i] <= middles[0] or k == len(middles) - 1:
            a = b = k
            w = 0.0
        else:
            a, b = k, k + 1
            w = float((fractions[i] - middles[a]) / (middles[b] - middles[a]))
        direction = unit((1 - w) * directions[a] + w * directions[b])
        node = chain_t[i]
        if t_lengths[i] > 1e-6 * t_lengths.sum():
            alignments[node] = frame_map(turn @ (t_segments[i] / t_lengths[i]), direction, s_frame)
        else:
            alignments[node] = alignments[chain_t[i - 1]]
        out["a"].append(int(owners[a]))
        out["b"].append(int(owners[b]))
        out["w"].append(w)
        out["vectors"].append(t_segments[i])
    return out


def shoulder_line(match, hips: int, chain_nodes, t_pos, t_rot):
    """(2,) the source's left and right upper arms and (M2 + 1, 3) the model's line
    between its own at rest in the rest frames of the hips and of each chain joint;
    empty where the arms or the chain are missing."""
    left, right = match.role_pair("left_upper_arm"), match.role_pair("right_upper_arm")
    if left is None or right is None or not len(chain_nodes):
        return np.zeros(0, dtype=np.int64), np.zeros((0, 3))
    line = t_pos[left.target] - t_pos[right.target]
    frames = t_rot[[hips, *chain_nodes.tolist()]]
    return (np.array([left.source, right.source], dtype=np.int64),
            np.einsum("nji,j->ni", frames, line))
