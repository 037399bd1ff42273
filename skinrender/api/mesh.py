"""``skinrender.mesh``: one pose of a model as geometry and joints, for other tools (an OBJ
of the deformed mesh, or the joints as JSON) rather than as a picture."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path

from ..errors import SkinrenderError
from .options import REST, OptionError, RenderOptions

TYPE_CHECKING = False
if TYPE_CHECKING:     # the annotations' names, for type checkers
    import numpy as np

    from ..model import Model


@dataclass(frozen=True)
class PosedMesh:
    """A model in one pose, in world space.

    vertices: (V, 3), every drawn part's vertices in draw order, each part's in its own
    order (never merged or reordered); faces: (F, 3) counter-clockwise triangles into
    them; normals: (M, 3) unit normals and normal_faces: (F, 3) the normal of each face
    corner (vertex normals, or a flat part's face normal); joint_names: the model's
    joints, as the annotations list them; joints_world: (J, 3) their positions;
    joints_rotation: (J, 4) their world rotations as unit quaternions (w, x, y, z);
    time: the clip's time in seconds (0 for a key pose or the rest); what: a phrase
    saying which pose it is; model: the model's name; method: the skinning method;
    inputs: the files the model (and a motion) were read from, which ``write`` refuses
    to write over.
    """

    vertices: np.ndarray
    faces: np.ndarray
    normals: np.ndarray
    normal_faces: np.ndarray
    joint_names: tuple[str, ...]
    joints_world: np.ndarray
    joints_rotation: np.ndarray
    time: float
    what: str
    model: str
    method: str
    inputs: tuple = ()

    def joints_json(self) -> dict:
        """What ``.json`` holds: the joints' names, world positions and rotations, and the
        time."""
        return {"joint_names": list(self.joint_names),
                "joints_world": self.joints_world.tolist(),
                "joints_rotation": self.joints_rotation.tolist(), "time": self.time}

    def write(self, out) -> Path:
        """Write ``out``: ``.obj`` (the mesh) or ``.json`` (the joints), atomically."""
        from ..output.targets import file_writes
        from .targets import refuse_inputs

        path = check_mesh_target(out)
        refuse_inputs(file_writes(path), self)
        if path.suffix.lower() == ".obj":
            from ..formats import write_obj

            write_obj(path, self.vertices, self.faces, self.normals,
                      normal_faces=self.normal_faces,
                      header=f"{self.model} at {self.what}, skinned by skinrender "
                             f"({self.method})")
        else:
            from ..output.atomic import atomic_path

            text = json.dumps(self.joints_json(), allow_nan=False) + "\n"
            with atomic_path(path) as tmp:
                tmp.write_text(text, encoding="utf-8")
        return path


MESH_SUFFIXES = (".obj", ".json")


def check_mesh_target(out) -> Path:
    """OUT for a posed mesh: a ``.obj`` or ``.json`` in an existing folder."""
    from .targets import check_output_folder

    path = check_output_folder(os.fspath(out))
    if path.suffix.lower() not in MESH_SUFFIXES:
        raise OptionError("out", f"{os.fspath(out)!r}: a posed mesh is written as .obj (the "
                          "mesh) or .json (the joints)")
    return path


def still_options(pose=None, t=None, clip=None, at=None, method="lbs", up="y",
                  motion=None, motion_clip=None, map=None, foot_lock=True) -> RenderOptions:
    """The options of one still: a key pose, a point of the walk, a clip's instant (0
    without ``at``), or the rest pose when none is given."""
    if pose is None and t is None and clip is None and at is None and motion is None:
        pose = REST
    if (clip is not None or motion is not None) and at is None:
        at = 0.0
    return RenderOptions.checked(pose=pose, t=t, clip=clip, at=at, method=method, up=up,
                                 motion=motion, motion_clip=motion_clip, map=map,
                                 foot_lock=foot_lock,
                                 size=(1, 1))


def mesh(model, *, pose: int | str | None = None, t: float | None = None,
         clip: str | int | None = None, at: float | None = None,
         method: str = "lbs", up: str = "y", motion: str | os.PathLike | Model = None,
         motion_clip: str | int | None = None, map: str | dict | None = None,
         foot_lock: bool = True) -> PosedMesh:
    """The model posed once: ``pose`` (a key pose, counted from 1, or ``"rest"``), ``t``
    (a point of the walk, -1 to 1), or ``clip`` at ``at`` seconds (default 0); with none,
    the rest (bind) pose; ``motion`` (with ``motion_clip``, ``map`` and ``foot_lock``):
    another file's motion, at ``at`` seconds (see ``render``). ``method``: ``"lbs"`` or
    ``"dqs"``; ``up``:
    the model's up axis (``"z"``: turned upright, as ``render`` turns it). Returns a
    ``PosedMesh`` (write it with ``skinrender.write`` to ``.obj`` or ``.json``).

    Example:

        posed = skinrender.mesh(skinrender.load("Fox.glb"), clip="Run", at=0.5)
        print(posed.vertices.shape, posed.joints_world[0])
        skinrender.write(posed, "fox.obj")
    """
    from .render import model_of

    options = still_options(pose, t, clip, at, method, up, motion, motion_clip, map,
                            foot_lock)
    return posed_mesh(model_of(model), options)


def posed_mesh(model, options: RenderOptions, loader=None) -> PosedMesh:
    """The PosedMesh of a still's checked ``options`` (``loader`` loads a motion file)."""
    from ..scene import single
    from ..posing import Poser
    from ..quaternions import matrix_to_quaternion
    from .motion import options_motion
    from .shots import shot_for

    motion = options_motion(model, options, loader)
    if motion is not None:
        model = motion.model_for(model)
    shot = shot_for(model, options, motion)
    if not model.parts:
        raise SkinrenderError(model.nothing_to_draw())
    vertices, faces, normals, normal_faces = single.posed_mesh(shot)
    poser = Poser(model, options.method, options.up)
    time = shot.timeline.times([0])
    joints = poser.world(shot.clip.sample(model.skeleton, time))[0, model.joints]
    return PosedMesh(
        vertices=vertices, faces=faces, normals=normals, normal_faces=normal_faces,
        joint_names=tuple(model.joint_names), joints_world=joints[:, :3, 3].copy(),
        joints_rotation=matrix_to_quaternion(rotation_part(joints[:, :3, :3])),
        time=float(time[0]), what=describe_still(model, options, motion), model=model.name,
        method=options.method, inputs=tuple(model.inputs) + (
            () if motion is None else tuple(motion.source.inputs)) + (
            (os.fspath(options.map),) if isinstance(options.map, (str, os.PathLike)) else ()))


def rotation_part(linear: np.ndarray) -> np.ndarray:
    """(..., 3, 3) linear maps -> (..., 3, 3) their rotations (the polar decomposition's
    orthogonal factor, a reflection's sign left out), so that a scaled joint still has a
    unit quaternion."""
    import numpy as np

    u, _, vt = np.linalg.svd(linear)
    rotation = u @ vt
    flip = np.linalg.det(rotation) < 0
    u[flip, :, -1] *= -1
    return np.where(flip[..., None, None], u @ vt, rotation)


def describe_still(model, options: RenderOptions, motion=None) -> str:
    """Which pose a still shows, in words (for the OBJ's header)."""
    if options.pose == REST:
        return "the rest pose"
    if options.pose is not None:
        return f"pose {options.pose}"
    if options.t is not None:
        return f"t = {options.t:g}"
    if motion is not None:
        return f"the motion {motion.name!r} at {options.at:g} s"
    from .choices import pick_clip

    clip = pick_clip(model, 0 if options.clip is None else options.clip)
    return f"clip {clip.name or model.clips.index(clip)!r} at {options.at:g} s"
