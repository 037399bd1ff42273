"""What one rendered frame is: its image, the camera it was drawn with and what a dataset
asks for beside it (:class:`Frame`), and what every frame of a render shares
(:class:`RenderInfo`). The frame loop (:mod:`.scene.frames`) makes them."""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from .annotations import intrinsics, project, to_camera, world_to_camera
from .rendering.camera import YFOV


@dataclass(frozen=True)
class Camera:
    """The pinhole camera a frame was drawn with.

    pose: (4, 4) camera-to-world, as OpenGL looks (down -z, y up); size: (width, height)
    of the image in pixels; yfov: the vertical field of view in radians. The OpenCV view
    of it (x right, y down, z forward; pixel (0, 0) is the image's top-left corner, so
    the top-left pixel's centre is (0.5, 0.5)) is what the annotations give:
    ``world_to_camera``, ``fx``, ``fy``, ``cx``, ``cy``, ``K``.
    """

    pose: np.ndarray
    size: tuple[int, int]
    yfov: float = YFOV

    @property
    def world_to_camera(self) -> np.ndarray:
        """(4, 4) OpenCV world-to-camera: [x, y, z, 1]_camera = M · [x, y, z, 1]_world."""
        return world_to_camera(self.pose)

    @property
    def intrinsics(self) -> tuple[float, float, float, float]:
        """(fx, fy, cx, cy) in pixels."""
        return intrinsics(self.size, self.yfov)

    @property
    def fx(self) -> float:
        return self.intrinsics[0]

    @property
    def fy(self) -> float:
        return self.intrinsics[1]

    @property
    def cx(self) -> float:
        return self.intrinsics[2]

    @property
    def cy(self) -> float:
        return self.intrinsics[3]

    @property
    def K(self) -> np.ndarray:  # noqa: N802  (the usual name of the intrinsic matrix)
        """(3, 3) the intrinsic matrix [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]."""
        fx, fy, cx, cy = self.intrinsics
        return np.array([[fx, 0.0, cx], [0.0, fy, cy], [0.0, 0.0, 1.0]])

    def to_camera(self, points: np.ndarray) -> np.ndarray:
        """(N, 3) world points -> (N, 3) OpenCV camera coordinates (z: the depth)."""
        return to_camera(points, self.world_to_camera)

    def project(self, points: np.ndarray) -> np.ndarray:
        """(N, 3) world points -> (N, 2) pixel coordinates (u right, v down); NaN for a
        point not in front of the camera."""
        return project(self.to_camera(points), self.size, self.yfov)


@dataclass(frozen=True)
class CharacterFrame:
    """One character of a scene in one frame and view.

    index: its place in the scene; joints_world: (J, 3); joints_visible: (J,) bool, seen
    (not hidden by itself, another character or the set); bbox_world: (2, 3) min and
    max corner of its posed drawn vertices; pixels: how many pixels show it (its
    instance's), or None without instances; amodal: (H, W) bool, its whole silhouette as
    if nothing covered it, or None without ``amodal``.
    """

    index: int
    joints_world: np.ndarray
    joints_visible: np.ndarray
    bbox_world: np.ndarray
    pixels: int | None = None
    amodal: np.ndarray | None = None

    @property
    def visible_fraction(self) -> float | None:
        """Visible pixels / amodal pixels (AGORA's occlusion: 1 unhidden, 0 hidden);
        None without both, or where the character is nowhere in the frame."""
        if self.pixels is None or self.amodal is None:
            return None
        whole = int(self.amodal.sum())
        return None if whole == 0 else min(1.0, self.pixels / whole)


@dataclass(frozen=True)
class RenderInfo:
    """What every frame of one render shares: fps (a Fraction; frame k is shown at
    k / fps), frames: how many frames, views: how many views each frame is drawn in
    (``by_view``: given as ``views``, each view in a folder of its own when written),
    size: (width, height), model: the model's name, joint_names: the names of the
    joints the annotations list, in order, joint_parents: (J,) each joint's parent
    joint (-1 for a root); part_names: the parts' names (label i is part_names[i - 1])
    where parts are drawn, else None; seed: the seed of a run that draws at random, else
    None; model_annotations: the model's own entries (:attr:`.model.Model.annotations`);
    characters: a scene's characters in scene order, each a dict (``model``,
    ``joint_names``, ``joint_parents``, and more as the scene has them), or None for a
    render of one model."""

    fps: Fraction
    frames: int
    views: int
    by_view: bool
    size: tuple[int, int]
    model: str
    joint_names: tuple[str, ...]
    joint_parents: tuple[int, ...]
    part_names: tuple[str, ...] | None = None
    seed: int | None = None
    model_annotations: tuple = ()
    characters: tuple | None = None

    def header(self) -> dict:
        """What the annotations file gives at its top beside the image size and the
        joint names: the seed and the part names, where the run has them, and the model's
        own entries (a human's body)."""
        header = {} if self.seed is None else {"seed": self.seed}
        header.update(dict(self.model_annotations))
        if self.part_names is not None:
            header["part_names"] = list(self.part_names)
        if self.characters is not None:
            header["characters"] = [dict(c) for c in self.characters]
        return header


@dataclass(frozen=True)
class Frame:
    """One frame of a render in one view.

    index: the frame number; view: which of the render's views (0 with one); time: the
    clip's time, in seconds; t: the walk parameter (a walk only, else None); image:
    (H, W, 3) uint8 RGB; camera: the ``Camera`` it was drawn with. When asked for,
    else None: depth: (H, W) float32 camera-plane distance of the model's surface at each
    pixel centre, in the model's units, 0 where there is none; mask: (H, W) bool, where
    the model covers the pixel's centre (exactly depth > 0); joints_world: (J, 3) the
    joints' world positions; joints_visible: (J,) bool, whether each joint is seen;
    bbox_world: (2, 3) min and max corner of the posed drawn vertices; flow_forward,
    flow_backward: (H, W, 2) float32 where the surface point at each pixel centre is in
    the next (previous) frame of the view, (du right, dv down) in pixels, 0 where no
    surface; normals: (H, W, 3) float32 unit shading normals in the camera's OpenCV axes,
    turned towards the camera, 0 where no surface; parts: (H, W) uint8 (uint16 above 255
    parts) 0 where no surface, else 1 + the part; covered: (H, W) bool, the pixels where
    the surface pass saw the model (the mask's), with a flow format that marks where the
    flow is defined (``flow_format="kitti"`` or ``"flo"``). The flow, the normals and
    ``covered`` of a frame rendered in this process are read-only: once nothing holds
    them, their memory takes a later frame's (copy one to change it; with ``jobs`` above
    1 they arrive as copies). variation: in a run that draws at
    random, where this frame's camera looked from, its background image and its key
    light (``azimuth``, ``elevation``, ``background``, ``light``). info: what the
    render's frames share (``RenderInfo``). instances: (H, W) uint16, 0 where no
    character is, else 1 + the character's index in the scene. characters: in a scene
    (also a scene of one) with annotations, one :class:`CharacterFrame` per character
    in scene order; joints_world and the other frame-level joint fields are those of a
    scene of one only.
    """

    index: int
    view: int
    time: float
    t: float | None
    image: np.ndarray
    camera: Camera
    depth: np.ndarray | None = None
    mask: np.ndarray | None = None
    joints_world: np.ndarray | None = None
    joints_visible: np.ndarray | None = None
    bbox_world: np.ndarray | None = None
    flow_forward: np.ndarray | None = None
    flow_backward: np.ndarray | None = None
    normals: np.ndarray | None = None
    parts: np.ndarray | None = None
    covered: np.ndarray | None = None
    variation: dict | None = None
    info: RenderInfo | None = None
    instances: np.ndarray | None = None
    characters: tuple | None = None

    @property
    def joints_camera(self) -> np.ndarray | None:
        """(J, 3) the joints in OpenCV camera coordinates (z: the depth), or None."""
        return None if self.joints_world is None else self.camera.to_camera(self.joints_world)

    @property
    def joints_pixel(self) -> np.ndarray | None:
        """(J, 2) the joints' pixel coordinates (u, v), NaN for a joint behind the camera;
        or None."""
        return None if self.joints_world is None else self.camera.project(self.joints_world)
