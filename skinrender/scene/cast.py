"""The characters of a shot, posed together: each a model and its clip, started at its own
time, played at its own speed and placed on the floor (turned about the vertical,
scaled, moved). A single-character render is a cast of one, placed nowhere: its poses
are the model's own, to the bit.

Data flows as in the frame loop (:mod:`.frames`): scene times -> each character's
clip times -> local poses -> world transforms -> posed parts, then the placement, one
(4, 4) similarity per character, applied to the posed vertices, normals and joints.
Characters that share a model share its :class:`..posing.Poser` (the model is loaded
and set up once); each is skinned once per frame.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..posing import Poser, PosedPart


@dataclass(frozen=True)
class Character:
    """One character: ``model`` playing ``clip`` (anything with ``sample`` and
    ``framing``, see ``..animation``); at scene time s it shows clip time
    ``start + speed * s``; ``position`` (x, z) on the floor, ``heading`` degrees about
    +y (0: as the model stands, +z towards +x), ``scale`` a factor; ``name`` what the
    annotations call it (the model's name by default)."""

    model: object
    clip: object
    start: float = 0.0
    speed: float = 1.0
    position: tuple[float, float] = (0.0, 0.0)
    heading: float = 0.0
    scale: float = 1.0
    name: str | None = None

    def clip_times(self, times: np.ndarray) -> np.ndarray:
        """(F,) scene times -> (F,) times of the character's clip."""
        if self.start == 0.0 and self.speed == 1.0:
            return times                 # a scene of one samples exactly as before
        return self.start + self.speed * np.asarray(times, dtype=np.float64)

    @property
    def placement(self) -> np.ndarray | None:
        """(4, 4) model-to-world similarity (scale, turn about y, move on the floor), or
        None where it is the identity."""
        if self.position == (0.0, 0.0) and self.heading == 0.0 and self.scale == 1.0:
            return None
        return placement_matrix(self.position, self.heading, self.scale)


def placement_matrix(position, heading: float, scale: float) -> np.ndarray:
    """(4, 4): x' = scale * R_y(heading) x + (position x, 0, position z)."""
    a = np.radians(float(heading))
    c, s = np.cos(a), np.sin(a)
    matrix = np.eye(4)
    matrix[:3, :3] = float(scale) * np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
    matrix[0, 3], matrix[2, 3] = float(position[0]), float(position[1])
    return matrix


def placed_part(part: PosedPart, matrix: np.ndarray) -> PosedPart:
    """A posed part moved by a (4, 4) similarity: (V, 3) vertices, normals turned."""
    linear, offset = matrix[:3, :3], matrix[:3, 3]
    turn = linear / np.cbrt(np.linalg.det(linear))       # the rotation, scale removed
    return dataclasses.replace(
        part, vertices=part.vertices @ linear.T + offset,
        normals=None if part.normals is None else part.normals @ turn.T,
        face_normals=None if part.face_normals is None else part.face_normals @ turn.T)


def placed_points(points: np.ndarray, matrix: np.ndarray | None) -> np.ndarray:
    """(..., 3) points moved by a (4, 4) similarity (None: as they are)."""
    if matrix is None:
        return points
    return points @ matrix[:3, :3].T + matrix[:3, 3]


class Cast:
    """Poses every character of a shot: ``sample`` a batch of scene times, then
    ``posed`` one frame of it (every character's parts in scene order, placed) and
    ``joints`` (each character's (J_k, 3) joints in world space).

    method, up: the skinning method and the up axis (as :class:`..posing.Poser`);
    set: a static environment (a Character whose clip holds one pose) drawn after the
    characters: its parts are posed once and come last in every frame's parts.
    """

    def __init__(self, characters, method: str = "lbs", up: str = "y", set=None):
        self.characters = tuple(characters)
        self.set = set
        self._set_parts = None
        posers: dict[int, Poser] = {}
        for character in self.characters:
            if id(character.model) not in posers:
                posers[id(character.model)] = Poser(character.model, method, up)
        self.posers = [posers[id(c.model)] for c in self.characters]
        self.placements = [c.placement for c in self.characters]
        counts = [len(c.model.parts) for c in self.characters]
        self.part_slices = [slice(a, a + n) for a, n in
                            zip(np.cumsum([0] + counts[:-1]).tolist(), counts)]

    def __len__(self) -> int:
        return len(self.characters)

    @property
    def single(self) -> bool:
        """A scene of one, placed nowhere: posed exactly as the model alone is."""
        only = self.characters[0]
        return len(self.characters) == 1 and self.placements[0] is None \
            and only.start == 0.0 and only.speed == 1.0

    def sample(self, times: np.ndarray) -> list[tuple]:
        """(F,) scene times -> per character (LocalPose, (F, N, 4, 4) world transforms)."""
        state = []
        for character, poser in zip(self.characters, self.posers):
            pose = character.clip.sample(character.model.skeleton, character.clip_times(times))
            state.append((pose, poser.world(pose)))
        return state

    def check_rigid(self, state) -> None:
        """DQS only: every character's joints rigid in every sampled frame."""
        for (pose, world), poser in zip(state, self.posers):
            poser.check_rigid(world)

    def posed(self, state, frame: int) -> list[PosedPart]:
        """Frame ``frame`` of a sampled batch: every character's posed parts, placed, in
        scene order, then the set's (the renderer's draw order)."""
        parts = []
        for (pose, world), poser, matrix in zip(state, self.posers, self.placements):
            own = poser.pose_frame(world, pose, frame)
            parts += own if matrix is None else [placed_part(p, matrix) for p in own]
        return parts + self.set_parts()

    def set_parts(self) -> list[PosedPart]:
        """The set's posed parts (posed once), or [] without a set."""
        if self.set is None:
            return []
        if self._set_parts is None:
            model, matrix = self.set.model, self.set.placement
            poser = Poser(model)
            pose = self.set.clip.sample(model.skeleton, np.zeros(1))
            own = poser.pose_frame(poser.world(pose), pose, 0)
            self._set_parts = own if matrix is None else [placed_part(p, matrix) for p in own]
        return self._set_parts

    def draw_models(self) -> list:
        """The models drawn, in draw order: each character's, then the set's."""
        return [c.model for c in self.characters] + \
            ([] if self.set is None else [self.set.model])

    def part_indices(self, k: int) -> list[int]:
        """The indices, in the draw order, of character k's parts."""
        return list(range(self.part_slices[k].start, self.part_slices[k].stop))

    def set_part_indices(self) -> list[int]:
        """The indices, in the draw order, of the set's parts ([] without a set)."""
        first = self.part_slices[-1].stop if self.part_slices else 0
        return list(range(first, first + (0 if self.set is None else len(self.set.model.parts))))

    def joints(self, state, frame: int) -> list[np.ndarray]:
        """Frame ``frame`` of a sampled batch: per character (J_k, 3) world joints."""
        return [placed_points(poser.joint_positions(world[frame]), matrix)
                for (pose, world), poser, matrix in zip(state, self.posers, self.placements)]

    def of_character(self, parts: list, k: int) -> list:
        """Character k's share of a frame's parts (or DrawParts)."""
        return parts[self.part_slices[k]]

    def triangle_starts(self) -> np.ndarray:
        """(N + 1,) the index of each character's first triangle in the draw order (the
        triangle pass's ids less 1), and the total, for telling whose a triangle is."""
        counts = [sum(len(p.faces) for p in c.model.parts) for c in self.characters]
        return np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)

    def drawn(self) -> list[np.ndarray]:
        """Per drawn part of the cast, the vertex indices some face uses."""
        return [part.drawn for c in self.characters for part in c.model.parts]
