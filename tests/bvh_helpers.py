"""Small BVH files written in the tests, and an independent reading of BVH's semantics.

``reference_positions`` reads a Bvh with plain loops and its own rotation matrices (no
quaternions, nothing of skinrender's rig): a joint's local transform is T(t) · R, R the
product of its rotation channels' axis rotations in the order written, t its position
channels (a component without one is 0) or else its OFFSET; world transforms chain from
the root down.
"""

from __future__ import annotations

import math

import numpy as np

# Lines: 1 HIERARCHY, 2 ROOT, 5 root CHANNELS, 6 JOINT Spine, 9 its CHANNELS, 10 End Site,
# 15 JOINT LeftLeg, 18 its CHANNELS, 25 MOTION, 26 Frames, 27 Frame Time, 28.. the rows.
SIMPLE = """HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
  JOINT Spine
  {
    OFFSET 0 1 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 0.5 0
    }
  }
  JOINT LeftLeg
  {
    OFFSET 0.2 -1 0
    CHANNELS 3 Xrotation Yrotation Zrotation
    End Site
    {
      OFFSET 0 -1 0
    }
  }
}
MOTION
Frames: 3
Frame Time: 0.5
0 1 0 0 0 0 10 20 30 5 0 0
0.5 1 0 90 0 0 -10 40 0 0 45 0
1 1.5 0 180 10 0 0 0 170 60 -30 10
"""
SIMPLE_ROWS = 3


def lines_of(text: str = SIMPLE) -> list[str]:
    return text.split("\n")


def replace(number: int, new: str, text: str = SIMPLE) -> str:
    """``text`` with line ``number`` (1-based) replaced (several lines where ``new`` has
    newlines; none where it is None)."""
    lines = lines_of(text)
    lines[number - 1:number] = [] if new is None else new.split("\n")
    return "\n".join(lines)


def axis_matrix(axis: str, degrees: float) -> np.ndarray:
    c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
    if axis == "X":
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    if axis == "Y":
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def reference_positions(bvh, frame: int) -> np.ndarray:
    """(J, 3) every joint's world position in row ``frame``, by plain loops."""
    world = []
    column = 0
    for j, channels in enumerate(bvh.channels):
        translation = list(bvh.offsets[j])
        if any(c.endswith("position") for c in channels):
            translation = [0.0, 0.0, 0.0]
        rotation = np.eye(3)
        for c in channels:
            value = float(bvh.motion[frame, column])
            column += 1
            if c.endswith("position"):
                translation["XYZ".index(c[0])] = value
            else:
                rotation = rotation @ axis_matrix(c[0], value)
        local = np.eye(4)
        local[:3, :3] = rotation
        local[:3, 3] = translation
        parent = int(bvh.parents[j])
        world.append(local if parent < 0 else world[parent] @ local)
    return np.array([w[:3, 3] for w in world])


def skinrender_positions(model, times) -> np.ndarray:
    """(F, J, 3) the joints' world positions that skinrender poses at ``times``."""
    from skinrender.rig import local_transforms, world_transforms

    pose = model.clips[0].sample(model.skeleton, np.asarray(times, dtype=np.float64))
    return world_transforms(model.skeleton, local_transforms(model.skeleton, pose))[..., :3, 3]


def big_bvh(frames: int, joints: int, seed: int = 0) -> str:
    """A chain-and-branches skeleton of ``joints`` joints (the root with 6 channels, the
    others 3 in ZXY order) and ``frames`` rows of random angles, for speed and scale."""
    rng = np.random.default_rng(seed)
    lines = ["HIERARCHY", "ROOT j0", "{", "\tOFFSET 0 0 0",
             "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation"]
    # Five chains of equal length hang from the root.
    per_chain = (joints - 1 + 4) // 5
    made = 1
    for chain in range(5):
        depth = 0
        while depth < per_chain and made < joints:
            tab = "\t" * (depth + 1)
            lines += [f"{tab}JOINT j{made}", f"{tab}{{", f"{tab}\tOFFSET {chain - 2} 1 0.1",
                      f"{tab}\tCHANNELS 3 Zrotation Xrotation Yrotation"]
            made += 1
            depth += 1
        lines += [("\t" * (depth + 1)) + "End Site", ("\t" * (depth + 1)) + "{",
                  ("\t" * (depth + 2)) + "OFFSET 0 1 0", ("\t" * (depth + 1)) + "}"]
        lines += ["\t" * d + "}" for d in range(depth, 0, -1)]
    lines.append("}")
    width = 6 + 3 * (joints - 1)
    values = rng.uniform(-180, 180, (frames, width))
    body = "\n".join(" ".join(f"{v:.4f}" for v in row) for row in values)
    return "\n".join(lines + ["MOTION", f"Frames: {frames}", "Frame Time: .0083333", body]) + "\n"
