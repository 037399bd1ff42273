"""Optical flow from the surface itself: where the point seen at each pixel centre is in
the neighbouring frame of the same view.

The point is fixed on the mesh by its triangle and barycentric coordinates
(:mod:`.surface`); the same coordinates on the same triangle posed at the neighbour's
sample time, seen through that time's camera (so an orbiting camera's own motion is in
the flow), give its pixel there. The flow is that pixel less this pixel's centre, (du
right, dv down) in pixels. A point hidden in the neighbour frame still gets its
displacement (Kubric's convention): the flow says where the surface went, not what is
seen there. A point that lands behind the neighbour's camera (framing keeps the model
in front of it, so this does not happen in a framed shot) has no pixel: NaN.

The neighbours are the timeline's: frame k +- 1, at times start + (k +- 1) · step and the
orbit's phases likewise, also past either end (frame -1 and frame N): a looping walk's
frame N is its frame 0 again, a clip holds its first and last values as it does when
played. :class:`PoseWindow` poses them with a small cache, so that a frame loop asking
for k - 1, k and k + 1 in turn poses each frame once.
"""

from __future__ import annotations

from collections import OrderedDict

import numpy as np

from ..annotations import intrinsics, to_camera, world_to_camera
from .surface import SurfaceSamples, SurfaceTable


def surface_flow(samples: SurfaceSamples, neighbour_posed, neighbour_camera) -> np.ndarray:
    """(P, 2) float64 displacement of each sample's surface point to where it projects
    in a neighbouring frame: neighbour_posed, that frame's PosedParts; neighbour_camera,
    its (4, 4) camera-to-world pose."""
    height, width = samples.shape
    fx, fy, cx, cy = intrinsics((width, height))
    vertices = to_camera(SurfaceTable.vertices(neighbour_posed), world_to_camera(neighbour_camera))
    # The point there, times n · d (which the projection divides out; its sign tells
    # whether the point is in front of the camera).
    moved = samples.through(samples.corner_matrix(vertices.take(samples.corners_used, axis=0)))
    depth = moved[:, 2:3]
    in_front = (depth[:, 0] * samples.along) > 0
    # This pixel's centre is where the point projects now: depth · ray has x/z = ray x.
    flow = np.divide(moved[:, :2], depth, out=np.full((len(depth), 2), np.nan),
                     where=in_front[:, None])
    flow -= samples.rays[:, :2]
    flow *= (fx, fy)
    return flow


def flow_image(samples: SurfaceSamples, neighbour_posed, neighbour_camera) -> np.ndarray:
    """(H, W, 2) float32: :func:`surface_flow` at each covered pixel, 0 elsewhere."""
    return samples.image(surface_flow(samples, neighbour_posed, neighbour_camera))


def neighbours(frame: int) -> tuple[int, int]:
    """The frames whose flow frame ``frame`` has: (backward, forward) = (k - 1, k + 1),
    past either end too (Timeline.times and phases extend linearly)."""
    return frame - 1, frame + 1


class PoseWindow:
    """A clip's frames posed on demand, the last ``keep`` kept: ``posed(k)`` for any k
    the timeline's formula gives a time for (k = -1 and k = N included).

    poser: a Poser; clip: anything with ``sample``; timeline: the run's Timeline. The
    frames are sampled and their forward kinematics done ``BLOCK`` at a time (one
    vectorized step, as the frame loop's chunks; a frame sampled alone costs nearly as
    much as a block), and skinned one at a time as they are asked for.
    """

    BLOCK = 16

    @classmethod
    def of_cast(cls, cast, timeline, keep: int = 4) -> "PoseWindow":
        """The window of a scene's characters (a :class:`..scene.cast.Cast`): each
        frame's posed parts are every character's, placed, in scene order."""
        window = cls.__new__(cls)
        window.poser, window.clip, window.timeline, window.keep = None, None, timeline, keep
        window._posed, window._blocks, window._cameras = OrderedDict(), OrderedDict(), {}
        window._sample = cast.sample
        window._pose = cast.posed
        return window

    def __init__(self, poser, clip, timeline, keep: int = 4):
        self.poser, self.clip, self.timeline, self.keep = poser, clip, timeline, keep
        self._sample = lambda times: (lambda pose: (poser.world(pose), pose))(
            clip.sample(poser.model.skeleton, times))
        self._pose = lambda state, row: poser.pose_frame(*state, row)
        self._posed: OrderedDict[int, list] = OrderedDict()
        self._blocks: OrderedDict[int, tuple] = OrderedDict()   # block -> (world, pose)
        self._cameras: dict[int, tuple] = {}     # id(path) -> (path, {frame: pose})

    def posed(self, frame: int) -> list:
        """Frame ``frame``'s PosedParts."""
        if frame in self._posed:
            self._posed.move_to_end(frame)
            return self._posed[frame]
        block, row = divmod(frame, self.BLOCK)
        parts = self._pose(self._block(block), row)
        self._posed[frame] = parts
        while len(self._posed) > self.keep:
            self._posed.popitem(last=False)
        return parts

    def _block(self, block: int) -> tuple:
        """The sampled state (for a poser: world (BLOCK, N, 4, 4) and the LocalPose) of
        frames block · BLOCK onwards; the last two blocks kept (a frame's neighbours
        straddle at most two)."""
        if block not in self._blocks:
            frames = np.arange(block * self.BLOCK, (block + 1) * self.BLOCK)
            self._blocks[block] = self._sample(self.timeline.times(frames))
            while len(self._blocks) > 2:
                self._blocks.popitem(last=False)
        self._blocks.move_to_end(block)
        return self._blocks[block]

    def camera(self, path, frame: int) -> np.ndarray:
        """(4, 4) the pose of camera ``path`` at frame ``frame``: a CameraPath at the
        frame's phase, or a scene's camera track (anything with ``frame_pose``) at it.
        The last ``keep`` frames' poses of each path are kept: a frame's next neighbour
        is the one after's previous."""
        _, poses = self._cameras.setdefault(id(path), (path, OrderedDict()))
        if frame in poses:
            return poses[frame]
        if hasattr(path, "frame_pose"):
            pose = path.frame_pose(frame)
        else:
            pose = path.pose(float(self.timeline.phases([frame])[0]))
        poses[frame] = pose
        while len(poses) > self.keep:
            poses.popitem(last=False)
        return pose
