"""A scene camera's track (:func:`.cameras.camera_path`: an eye, a target and a field of
view for each frame) as the frame loop takes a camera: a pose and a field of view at
frame k, for k from -1 to F (the flow's neighbours of the first and last frames)."""

from __future__ import annotations

import numpy as np

from ..rendering.camera import look_at


class TrackCamera:
    """track: a CameraTrack of F + 2 rows, frames -1 .. F; ``centre`` and ``distance``
    (what a floor and the random views measure from) are those of frame 0."""

    def __init__(self, track):
        self.eye = np.asarray(track.eye, dtype=np.float64)
        self.target = np.asarray(track.target, dtype=np.float64)
        self.fov_y = np.asarray(track.fov_y, dtype=np.float64)
        self.up = np.asarray(track.up, dtype=np.float64)
        self.centre = self.target[1]
        self.distance = float(np.linalg.norm(self.eye - self.target, axis=1).max())

    def frame_pose(self, k: int) -> np.ndarray:
        """(4, 4) camera-to-world pose at frame k (looking down -z)."""
        return look_at(self.eye[k + 1], self.target[k + 1], self.up)

    def frame_yfov(self, k: int) -> float:
        """The vertical field of view at frame k, in radians."""
        return float(np.radians(self.fov_y[k + 1]))
