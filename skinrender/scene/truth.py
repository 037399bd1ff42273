"""What the frame loop reads of a scene besides its image, per character: the joints and
whether each is seen, the bounds, the skeleton overlay, the instance image and each
character's whole (amodal) silhouette, all from the renderer's passes over what it drew
last (:mod:`..rendering.passes`).

Whose pixel is whose comes from the triangle pass: the characters' triangles are drawn
in scene order, so the triangle a pixel shows names its character (and a set's
triangles, drawn after them, name none). A joint is seen when no back-facing surface is
in front of it (its own body closes around it, see :func:`..annotations.joints_visible`)
and the surface seen at its pixel is its own body's or lies behind it: where another
character or the set shows there, nearer than the joint, it hides the joint (a wall need
not be closed, and another body may cover only the near side of this one).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..annotations import depth_at_points, drawn_bounds, hidden_in_front, joints_visible
from ..frame import CharacterFrame
from ..overlays import draw_skeleton


@dataclass(frozen=True)
class PosedCast:
    """One frame of the characters: per character (J_k, 3) world joints and (2, 3)
    bounds (None where not asked for)."""

    joints: list | None
    bounds: list | None


def instance_image(triangles: np.ndarray, starts: np.ndarray) -> np.ndarray:
    """(H, W) triangle ids (0: nothing, else 1 + the triangle in draw order) and (N + 1,)
    each character's first triangle (and the characters' total) -> (H, W) uint16: 0
    where no character is, else 1 + the character's index."""
    triangle = triangles.astype(np.int64) - 1
    owner = np.searchsorted(starts, triangle, side="right")      # 1 + the character
    owner[(triangle < 0) | (triangle >= starts[-1])] = 0
    return owner.astype(np.uint16)


class SceneTruth:
    """The per-character reading of each frame of a :class:`.cast.Cast` that ``extras``
    (a :class:`..frames.Extras`) asks for; ``skeleton``: draw every character's joints
    over the image."""

    def __init__(self, cast, extras, skeleton: bool = False):
        self.cast, self.extras, self.skeleton = cast, extras, skeleton
        self.starts = cast.triangle_starts()
        self.drawn = [[part.drawn for part in c.model.parts] for c in cast.characters]
        self.parents = [c.model.joint_parents for c in cast.characters]

    def pose(self, state, frame: int, parts: list) -> PosedCast:
        """The joints (for the skeleton or the annotations) and the bounds (for the
        annotations) of frame ``frame`` of a sampled batch, whose posed parts are
        ``parts``."""
        annotations = self.extras.annotations
        joints = self.cast.joints(state, frame) if self.skeleton or annotations else None
        bounds = None
        if annotations:
            bounds = [drawn_bounds(self.cast.of_character(parts, k), drawn)
                      for k, drawn in enumerate(self.drawn)]
        return PosedCast(joints, bounds)

    def overlay(self, image: np.ndarray, posed: PosedCast, camera) -> np.ndarray:
        """The image with every character's skeleton drawn over it, if asked for."""
        if not self.skeleton:
            return image
        for joints, parents in zip(posed.joints, self.parents):
            image = draw_skeleton(image, joints, parents, camera.pose, camera.yfov)
        return image

    def read(self, frame, renderer, posed: PosedCast):
        """The frame with the depth, mask, instances, joints and per-character records
        that the extras ask for, read from what the renderer drew last."""
        extras, cast = self.extras, self.cast
        if not (extras.depth_pass or extras.annotations or extras.instances or extras.amodal):
            return frame
        has_set = cast.set is not None
        crowded = len(cast) > 1 or has_set     # something else may hide a joint
        depth = renderer.depth() if extras.depth_pass or (extras.annotations and crowded) \
            else None
        instances = None
        if extras.instances or extras.amodal or (extras.mask and has_set) \
                or (extras.annotations and crowded):
            instances = instance_image(renderer.triangles(), self.starts)
        mask = None
        if extras.mask:
            mask = instances > 0 if has_set else depth > 0
        amodal = [None] * len(cast)
        if extras.amodal:
            amodal = [renderer.depth(parts=cast.part_indices(k)) > 0 for k in range(len(cast))]
        fields = dict(depth=depth if extras.depth else None, mask=mask,
                      instances=instances if extras.instances else None)
        if extras.annotations:
            visible = self._visible(frame.camera, renderer, posed.joints,
                                    (depth, instances) if crowded else None)
            counts = None if instances is None else \
                np.bincount(instances.reshape(-1), minlength=len(cast) + 1)[1:]
            characters = tuple(
                CharacterFrame(k, posed.joints[k], visible[k], posed.bounds[k],
                               None if counts is None else int(counts[k]), amodal[k])
                for k in range(len(cast)))
            fields["characters"] = characters
            if len(cast) == 1:          # a scene of one: the frame's own fields as well
                fields.update(joints_world=posed.joints[0], joints_visible=visible[0],
                              bbox_world=posed.bounds[0])
        return dataclasses.replace(frame, **fields)

    def _visible(self, camera, renderer, joints: list, seen=None) -> list[np.ndarray]:
        """Per character (J_k,) bool: whether each joint is seen (the module's rule);
        ``seen``: (the depth, the instances) of the frame where something besides a
        character's own body may hide its joints."""
        points = camera.to_camera(np.concatenate(joints))
        visible = joints_visible(points, renderer.depth(back=True), yfov=camera.yfov)
        if seen is not None:
            depth, instances = seen
            owner = np.repeat(np.arange(1, len(joints) + 1), [len(j) for j in joints])
            inside, whose = depth_at_points(points, instances.astype(np.float64), camera.yfov)
            in_front = hidden_in_front(points, depth, yfov=camera.yfov)
            visible &= ~(in_front & inside & (whose != owner))
        ends = np.cumsum([len(j) for j in joints])[:-1]
        return np.split(visible, ends)
