"""The camera framed to what an animation shows: every drawn vertex of every framed pose
stays in view, and the camera looks at the centre of their bounding box (or of the
clip's centre pose, where it names one: the walk looks at the rest pose's centre).
Several views (``--views``) share that centre, each at the distance that frames the
model from its own direction."""

from __future__ import annotations

import numpy as np

from .. import stopping
from ..posing import Poser
from ..rendering.camera import VIEW_DIRECTION, CameraPath, fit_distance, orbit_angle, \
    orbit_direction, turned

# Posed points kept between the two passes over the framed poses (centre, then
# distance) when they fit; beyond this the poses are skinned again instead.
CACHE_POINTS = 4_000_000


def framed_points(poser: Poser, clip, timeline, poses=None):
    """Yield (n, 3) drawn vertices (those some face uses) of each framed pose (or of the
    given LocalPoses), in world space; for DQS, first check that every framed frame's
    joints are rigid."""
    skeleton = poser.model.skeleton
    used = [part.drawn for part in poser.model.parts]
    for pose in clip.framing(skeleton, timeline) if poses is None else poses:
        stopping.check()       # a long clip's framing takes a while before any frame
        world = poser.world(pose)
        poser.check_rigid(world)
        for frame in range(len(pose)):
            parts = poser.pose_frame(world, pose, frame)
            yield np.concatenate([p.vertices[u] for p, u in zip(parts, used)])


ORBIT_SAMPLES = 24     # directions along an orbit that its distance frames


def view_directions(orbit: bool, direction: np.ndarray | None = None) -> list[np.ndarray]:
    """Unit directions from the centre to the camera that a view uses: the homework's
    (``direction`` None) or ``direction``'s, fixed or along its orbit."""
    turns = np.linspace(0, 2 * np.pi, ORBIT_SAMPLES, endpoint=False)
    if direction is not None:
        return [turned(direction, p) for p in turns] if orbit else [direction]
    if orbit:
        directions = [orbit_direction(orbit_angle(p)) for p in turns]
    else:
        directions = [VIEW_DIRECTION]
    return [d / np.linalg.norm(d) for d in directions]


def frame_camera(posers: list[Poser], clip, timeline, aspect: float,
                 orbit: bool = False) -> CameraPath:
    """The camera for a render of ``clip`` along ``timeline`` (see the module docstring),
    framing what each of ``posers`` (one per skinning method shown) makes of it."""
    return frame_cameras(posers, clip, timeline, aspect, orbit)[0]


def frame_cameras(posers: list[Poser], clip, timeline, aspect: float, orbit: bool = False,
                  directions=()) -> list[CameraPath]:
    """One camera per view: per (3,) unit direction in ``directions``, or the homework's
    one camera without any (see :func:`frame_camera`)."""
    def every_point():
        for poser in posers:
            yield from framed_points(poser, clip, timeline)

    centre_pose = getattr(clip, "centre_pose", lambda skeleton: None)(posers[0].model.skeleton)
    centre_points = None if centre_pose is None else \
        np.concatenate(list(framed_points(posers[0], clip, timeline, [centre_pose])))
    return fitted_cameras(every_point, centre_points, aspect, orbit, directions)


def cast_points(cast, timeline):
    """Yield (n, 3) drawn vertices of every character of a scene (a
    :class:`.scene.cast.Cast`) in each frame of ``timeline``, placed, in world space."""
    drawn = cast.drawn()
    for chunk in timeline.chunks(range(timeline.frames)):
        stopping.check()
        state = cast.sample(timeline.times(chunk))
        cast.check_rigid(state)
        for i in range(len(chunk)):
            parts = cast.posed(state, i)
            yield np.concatenate([p.vertices[u] for p, u in zip(parts, drawn)])


def cast_cameras(cast, timeline, aspect: float, orbit: bool = False,
                 directions=()) -> list[CameraPath]:
    """One camera per view framing every character of the scene in every frame (a
    scene of one: exactly :func:`frame_cameras` of its model and clip)."""
    if cast.single:
        return frame_cameras(cast.posers[:1], cast.characters[0].clip, timeline, aspect,
                             orbit, directions)
    return fitted_cameras(lambda: cast_points(cast, timeline), None, aspect, orbit,
                          directions)


def cast_lowest_point(cast, timeline) -> float:
    """The lowest height any character's drawn vertex reaches in any frame."""
    if cast.single:
        return lowest_point(cast.posers[0], cast.characters[0].clip, timeline)
    lowest = min((float(points[:, 1].min()) for points in cast_points(cast, timeline)
                  if len(points)), default=np.inf)
    return lowest if np.isfinite(lowest) else 0.0


def fitted_cameras(every_point, centre_points, aspect: float, orbit: bool = False,
                   directions=()) -> list[CameraPath]:
    """The cameras of :func:`frame_cameras`: ``every_point()`` yields (n, 3) arrays of
    what they frame; ``centre_points`` (m, 3) the points whose bounds' centre they look
    at instead of all points' (or None)."""
    cache, kept = [], 0
    low, high = np.full(3, np.inf), np.full(3, -np.inf)
    for points in every_point():
        low, high = np.minimum(low, points.min(axis=0)), np.maximum(high, points.max(axis=0))
        kept += len(points)
        if cache is not None:
            cache = cache + [points] if kept <= CACHE_POINTS else None
    if centre_points is not None:
        low, high = centre_points.min(axis=0), centre_points.max(axis=0)
    centre = 0.5 * (low + high)
    views = [None] if not len(directions) else [np.asarray(d, dtype=np.float64)
                                                for d in directions]
    per_view = [view_directions(orbit, d) for d in views]
    distances = [0.0] * len(views)
    for points in cache if cache is not None else every_point():
        for v, directions_of_view in enumerate(per_view):
            distances[v] = max(distances[v], *(fit_distance(points, centre, d, aspect)
                                               for d in directions_of_view))
    return [CameraPath(centre, distance, orbit, view)
            for distance, view in zip(distances, views)]


def lowest_point(poser: Poser, clip, timeline) -> float:
    """The lowest height (world y) that a drawn vertex reaches in any frame of
    ``timeline`` (where a floor goes so that nothing sinks into it)."""
    used = [part.drawn for part in poser.model.parts]
    lowest = np.inf
    for chunk in timeline.chunks(range(timeline.frames)):
        stopping.check()
        pose = clip.sample(poser.model.skeleton, timeline.times(chunk))
        world = poser.world(pose)
        for i in range(len(chunk)):
            for posed, u in zip(poser.pose_frame(world, pose, i), used):
                if len(u):
                    lowest = min(lowest, float(posed.vertices[u, 1].min()))
    return lowest if np.isfinite(lowest) else 0.0
