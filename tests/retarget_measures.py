"""The measures the retargeting promises, computed from the posed rigs alone (world joint
positions of the model and of the source), independently of how the clip got there:
limb segments by role, the hips-to-head line, and the hips' travel against the legs'
length ratio."""

from __future__ import annotations

import numpy as np

from skinrender.rig import local_transforms, rest_world, world_transforms

LIMBS = (("shoulder", "upper_arm"), ("upper_arm", "forearm"), ("forearm", "hand"),
         ("hand", "fingers"), ("thigh", "shin"), ("shin", "foot"), ("foot", "toe"))


def posed_positions(skeleton, pose) -> np.ndarray:
    """(F, N, 3) world positions of every node."""
    return world_transforms(skeleton, local_transforms(skeleton, pose))[..., :3, 3]


def angle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Degrees between (..., 3) vectors."""
    cos = np.sum(a * b, axis=-1) / (np.linalg.norm(a, axis=-1) * np.linalg.norm(b, axis=-1))
    return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))


def role_nodes(match) -> dict:
    return {p.role: (p.target, p.source) for p in match.pairs if p.role}


def measure(model, source, clip, source_clip, match, times) -> dict:
    """{"limbs": {segment: worst degrees}, "torso": worst degrees, "travel": (worst
    relative error of |model hips travel| against leg ratio x |source hips travel|,
    leg ratio)} over (F,) times."""
    roles = role_nodes(match)
    pm = posed_positions(model.skeleton, clip.sample(model.skeleton, times))
    ps = posed_positions(source.skeleton, source_clip.sample(source.skeleton, times))
    limbs = {}
    for side in ("left", "right"):
        for a, b in LIMBS:
            ka, kb = f"{side}_{a}", f"{side}_{b}"
            if ka in roles and kb in roles:
                (ta, sa), (tb, sb) = roles[ka], roles[kb]
                model_bone, source_bone = pm[:, tb] - pm[:, ta], ps[:, sb] - ps[:, sa]
                if np.linalg.norm(source_bone, axis=-1).min() > 1e-9 * np.ptp(ps[0], axis=0).max():
                    limbs[f"{side} {a}"] = float(angle(model_bone, source_bone).max())
    (th, sh), (td, sd) = roles["hips"], roles["head"]
    torso = float(angle(pm[:, td] - pm[:, th], ps[:, sd] - ps[:, sh]).max())
    rest_m, rest_s = rest_world(model.skeleton)[:, :3, 3], rest_world(source.skeleton)[:, :3, 3]

    def legs(rest, which):
        total = 0.0
        for side in ("left", "right"):
            p = rest[[roles[f"{side}_{bone}"][which] for bone in ("thigh", "shin", "foot")]]
            total += np.linalg.norm(p[1] - p[0]) + np.linalg.norm(p[2] - p[1])
        return total / 2

    ratio = legs(rest_m, 0) / legs(rest_s, 1)
    moved_m = np.linalg.norm(pm[:, th] - pm[:1, th], axis=-1)
    moved_s = np.linalg.norm(ps[:, sh] - ps[:1, sh], axis=-1)
    far = moved_s > 0.1 * moved_s.max()
    error = float(np.abs(moved_m[far] / (ratio * moved_s[far]) - 1).max()) if far.any() else 0.0
    return {"limbs": limbs, "torso": torso, "travel": (error, ratio)}


def tip_angles(model, source, clip, source_clip, match, times) -> dict:
    """{"left foot": worst degrees, ...}: for a matched hand or foot whose next joint
    (fingers, toe) is not matched, the angle between the model's bone to its children and
    the source's to its children and End Sites."""
    from skinrender.retarget.plan import end_points, extent, tip

    roles = role_nodes(match)
    wm = world_transforms(model.skeleton, local_transforms(
        model.skeleton, clip.sample(model.skeleton, times)))
    ws = world_transforms(source.skeleton, local_transforms(
        source.skeleton, source_clip.sample(source.skeleton, times)))
    out = {}
    for side in ("left", "right"):
        for bone, after in (("hand", "fingers"), ("foot", "toe")):
            role = f"{side}_{bone}"
            if role not in roles or f"{side}_{after}" in roles:
                continue
            t, s = roles[role]
            worst = 0.0
            for k in range(len(times)):
                pt, ps = wm[k, :, :3, 3], ws[k, :, :3, 3]
                dt = tip(model.skeleton, pt, t, extent(pt), end_points(model, wm[k]))
                ds = tip(source.skeleton, ps, s, extent(ps), end_points(source, ws[k]))
                if dt is not None and ds is not None:
                    worst = max(worst, float(angle(dt, ds)))
            out[f"{side} {bone}"] = worst
    return out


STILL = 0.4             # legs a second: a source foot this slow ...
LOW = 0.1              # ... and this near its floor (legs) is planted, for the measures


def leg_lengths(model, match, which: int) -> float:
    """Thigh plus shin at rest, both sides averaged (which: 0 the model, 1 the source)."""
    roles = role_nodes(match)
    rest = rest_world(model.skeleton)[:, :3, 3]
    total = 0.0
    for side in ("left", "right"):
        p = rest[[roles[f"{side}_{bone}"][which] for bone in ("thigh", "shin", "foot")]]
        total += np.linalg.norm(p[1] - p[0]) + np.linalg.norm(p[2] - p[1])
    return total / 2


def skating(model, source, clip, source_clip, match, fps: float = 60.0) -> dict:
    """How far the model's feet slide where the source's are planted: {"left": ...,
    "right": ..., "mean": ...}, each the mean speed of the model's ankle (in its leg
    lengths a second) over the frames (at ``fps``, over the whole clip) where the source's
    ankle is slower than STILL legs a second and within LOW legs of the lowest either
    source ankle gets; and "planted": the share of frames so. Finite differences of
    world positions only: independent of how the clip was made."""
    roles = role_nodes(match)
    times = np.arange(0.0, float(source_clip.duration), 1.0 / fps)
    pm = posed_positions(model.skeleton, clip.sample(model.skeleton, times))
    ps = posed_positions(source.skeleton, source_clip.sample(source.skeleton, times))
    legs_m, legs_s = leg_lengths(model, match, 0), leg_lengths(source, match, 1)
    feet = [roles[f"{side}_foot"] for side in ("left", "right")]
    floor = ps[:, [s for _, s in feet], 1].min()
    out, planted = {}, []
    for side, (t, s) in zip(("left", "right"), feet):
        source_speed = np.linalg.norm(np.gradient(ps[:, s], times, axis=0), axis=-1) / legs_s
        still = (source_speed < STILL) & ((ps[:, s, 1] - floor) / legs_s < LOW)
        model_speed = np.linalg.norm(np.gradient(pm[:, t], times, axis=0), axis=-1) / legs_m
        out[side] = float(model_speed[still].mean()) if still.any() else 0.0
        planted.append(still.mean())
    out["mean"] = (out["left"] + out["right"]) / 2
    out["planted"] = float(np.mean(planted))
    return out


def accelerations(model, clip, nodes, times) -> np.ndarray:
    """(F, len(nodes)) the world acceleration of ``nodes`` at (F,) evenly spaced times
    (second differences), in the model's units a second squared."""
    p = posed_positions(model.skeleton, clip.sample(model.skeleton, times))[:, nodes]
    step = times[1] - times[0]
    a = np.zeros(p.shape[:2])
    a[1:-1] = np.linalg.norm(p[2:] - 2 * p[1:-1] + p[:-2], axis=-1) / step ** 2
    return a
