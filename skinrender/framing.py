"""The camera framed to what an animation shows: every drawn vertex of every framed pose
stays in view, and the camera looks at the centre of their bounding box (or of the
clip's centre pose, where it names one: the walk looks at the rest pose's centre)."""

from __future__ import annotations

import numpy as np

from .posing import Poser
from .rendering.camera import VIEW_DIRECTION, CameraPath, fit_distance, orbit_angle, \
    orbit_direction

# Posed points kept between the two passes over the framed poses (centre, then
# distance) when they fit; beyond this the poses are skinned again instead.
CACHE_POINTS = 4_000_000


def framed_points(poser: Poser, clip, timeline, poses=None):
    """Yield (n, 3) drawn vertices (those some face uses) of each framed pose (or of the
    given LocalPoses), in world space; for DQS, first check that every framed frame's
    joints are rigid."""
    skeleton = poser.model.skeleton
    used = [np.unique(part.faces) for part in poser.model.parts]
    for pose in clip.framing(skeleton, timeline) if poses is None else poses:
        world = poser.world(pose)
        poser.check_rigid(world)
        for frame in range(len(pose)):
            parts = poser.pose_frame(world, pose, frame)
            yield np.concatenate([p.vertices[u] for p, u in zip(parts, used)])


def view_directions(orbit: bool) -> list[np.ndarray]:
    """Unit directions from the centre to the camera that the views use."""
    if orbit:
        directions = [orbit_direction(orbit_angle(p))
                      for p in np.linspace(0, 2 * np.pi, 24, endpoint=False)]
    else:
        directions = [VIEW_DIRECTION]
    return [d / np.linalg.norm(d) for d in directions]


def frame_camera(posers: list[Poser], clip, timeline, aspect: float,
                 orbit: bool = False) -> CameraPath:
    """The camera for a render of ``clip`` along ``timeline`` (see the module docstring),
    framing what each of ``posers`` (one per skinning method shown) makes of it."""
    def every_point():
        for poser in posers:
            yield from framed_points(poser, clip, timeline)

    cache, kept = [], 0
    low, high = np.full(3, np.inf), np.full(3, -np.inf)
    for points in every_point():
        low, high = np.minimum(low, points.min(axis=0)), np.maximum(high, points.max(axis=0))
        kept += len(points)
        if cache is not None:
            cache = cache + [points] if kept <= CACHE_POINTS else None
    centre_pose = getattr(clip, "centre_pose", lambda skeleton: None)(posers[0].model.skeleton)
    if centre_pose is not None:
        points = np.concatenate(list(framed_points(posers[0], clip, timeline, [centre_pose])))
        low, high = points.min(axis=0), points.max(axis=0)
    centre = 0.5 * (low + high)
    directions = view_directions(orbit)
    distance = 0.0
    for points in cache if cache is not None else every_point():
        distance = max(distance, *(fit_distance(points, centre, d, aspect) for d in directions))
    return CameraPath(centre, distance, orbit)


def lowest_point(poser: Poser, clip, timeline) -> float:
    """The lowest height (world y) that a drawn vertex reaches in any frame of
    ``timeline`` (where a floor goes so that nothing sinks into it)."""
    used = [np.unique(part.faces) for part in poser.model.parts]
    lowest = np.inf
    for chunk in timeline.chunks(range(timeline.frames)):
        pose = clip.sample(poser.model.skeleton, timeline.times(chunk))
        world = poser.world(pose)
        for i in range(len(chunk)):
            for posed, u in zip(poser.pose_frame(world, pose, i), used):
                if len(u):
                    lowest = min(lowest, float(posed.vertices[u, 1].min()))
    return lowest if np.isfinite(lowest) else 0.0
