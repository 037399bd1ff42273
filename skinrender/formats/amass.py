"""AMASS motion files (``.npz``), in both of AMASS's layouts, read and checked.

SMPL-H (AMASS's first release): ``poses`` (T, 156), the axis-angles of SMPL-H's 52
joints (root 3, body 63, left hand 45, right hand 45), ``trans`` (T, 3), ``betas``,
``gender``, ``mocap_framerate`` and ``dmpls`` (T, 8), soft-tissue coefficients of the
separate DMPL model, which skinrender does not apply.

SMPL-X (AMASS's SMPL-X release): ``root_orient`` (T, 3), ``pose_body`` (T, 63),
``pose_hand`` (T, 90: left, then right), ``pose_jaw`` (T, 3), ``pose_eye`` (T, 6: left,
then right), ``trans``, ``betas``, ``gender``, ``mocap_frame_rate`` and
``surface_model_type``; a file with only ``poses`` (T, 165) is split in SMPL-X's order.

Both are joined here into (T, J, 3) axis-angles in the family's joint order, which is
how human_body_prior's BodyModel concatenates them: root, body, (jaw, eyes,) hands.
"""

from __future__ import annotations

import io
import os
from dataclasses import dataclass

import numpy as np

from ..errors import FormatError
from ..files import read_bytes
from ._text import MAX_COORDINATE
from .smpl_files import bounded_float64, npz_array, npz_keys

SMPLH_WIDTH = 156
MAX_FRAME_SECONDS = 86400.0       # a frame's longest time, as a BVH's Frame Time
SMPLX_PARTS = (("root_orient", 3), ("pose_body", 63), ("pose_jaw", 3), ("pose_eye", 6),
               ("pose_hand", 90))           # BodyModel's order for SMPL-X
SMPLX_WIDTH = sum(width for _, width in SMPLX_PARTS)
LAYOUT_TITLES = {"smplh": "SMPL-H", "smplx": "SMPL-X"}


@dataclass(frozen=True)
class AmassMotion:
    """One AMASS file.

    source: the file; layout: "smplh" or "smplx"; poses: (T, J, 3) axis-angles, J = 52
    or 55 in the family's joint order; trans: (T, 3); betas: (B,); gender: as the file
    says ("" when it does not); fps: its mocap frame rate; dmpls: (T, D) or None.
    """

    source: str
    layout: str
    poses: np.ndarray
    trans: np.ndarray
    betas: np.ndarray
    gender: str
    fps: float
    dmpls: np.ndarray | None = None

    @property
    def frames(self) -> int:
        return len(self.poses)

    @property
    def duration(self) -> float:
        """Seconds from the first frame to the last."""
        return (self.frames - 1) / self.fps

    @property
    def title(self) -> str:
        return LAYOUT_TITLES[self.layout]


def is_amass(keys) -> bool:
    """Whether an .npz archive's array names are those of an AMASS motion."""
    keys = set(keys)
    return "trans" in keys and ("poses" in keys or "root_orient" in keys)


def read_amass(path: str | os.PathLike, data: bytes | None = None) -> AmassMotion:
    """An AMASS .npz file (its ``data`` where already read); FormatError naming the file
    and the key for anything else."""
    data = read_bytes(path) if data is None else data
    keys = npz_keys(path, data)
    if not is_amass(keys):
        missing = "trans" if "poses" in keys or "root_orient" in keys else "poses"
        raise FormatError(path, f"no {missing!r}: not an AMASS motion (an AMASS file has "
                          "'poses' (SMPL-H) or 'root_orient', 'pose_body', ... (SMPL-X), "
                          "and 'trans')", field=missing)
    with np.load(io.BytesIO(data), allow_pickle=False) as archive:
        def get(key):
            return npz_array(path, archive, key)

        smplx = "root_orient" in keys or _text(path, "surface_model_type", get, keys) == "smplx"
        poses = _smplx_poses(path, get, keys) if smplx else _smplh_poses(path, get)
        frames = len(poses)
        trans = _numbers(path, "trans", get("trans"), (frames, 3))
        betas = get("betas") if "betas" in keys else np.zeros(0)
        betas = _numbers(path, "betas", betas.reshape(-1) if betas.ndim == 2 and
                         betas.shape[0] == 1 else betas, (None,))
        rate_key = next((k for k in ("mocap_framerate", "mocap_frame_rate") if k in keys), None)
        if rate_key is None:
            raise FormatError(path, "no 'mocap_framerate' or 'mocap_frame_rate': the frame "
                              "rate is not given", field="mocap_framerate")
        fps = _numbers(path, rate_key, get(rate_key), ())
        if not fps > 0 or 1 / fps > MAX_FRAME_SECONDS:
            raise FormatError(path, f"{float(fps):g} frames per second: it must be above 0, "
                              f"a frame lasting at most {MAX_FRAME_SECONDS:g} s (as a BVH's "
                              "Frame Time)", field=rate_key)
        dmpls = None
        if "dmpls" in keys:
            dmpls = _numbers(path, "dmpls", get("dmpls"), (frames, None))
        gender = _text(path, "gender", get, keys)
    return AmassMotion(source=os.fspath(path), layout="smplx" if smplx else "smplh",
                       poses=poses, trans=trans, betas=betas, gender=gender,
                       fps=float(fps), dmpls=dmpls)


def _numbers(path, key: str, array: np.ndarray, shape: tuple) -> np.ndarray:
    """float64 of ``shape`` (None: any length), finite and at most MAX_COORDINATE in
    magnitude (metres, radians); FormatError naming the key."""
    if not np.issubdtype(array.dtype, np.number):    # a bool is no number here
        raise FormatError(path, f"{array.dtype} values, not numbers", field=key)
    if array.ndim != len(shape) or any(s is not None and n != s
                                       for n, s in zip(array.shape, shape)):
        wanted = " x ".join("N" if s is None else str(s) for s in shape) or "one number"
        got = " x ".join(map(str, array.shape)) or "one number"
        raise FormatError(path, f"shape {got}, expected {wanted}", field=key)
    if np.iscomplexobj(array):
        raise FormatError(path, f"{array.dtype} values: complex, not real numbers", field=key)
    return bounded_float64(path, key, array)


def _pose_part(path, key: str, array: np.ndarray, width: int, frames: int | None) -> np.ndarray:
    if array.ndim != 2 or array.shape[1] != width:
        got = " x ".join(map(str, array.shape)) or "one number"
        raise FormatError(path, f"shape {got}: a pose vector of the wrong width (expected "
                          f"{frames if frames is not None else 'T'} x {width})", field=key)
    if frames is not None and len(array) != frames:
        raise FormatError(path, f"{len(array)} frames, but 'root_orient' has {frames}",
                          field=key)
    if len(array) == 0:
        raise FormatError(path, "no frames", field=key)
    return _numbers(path, key, array, (len(array), width))


def _smplh_poses(path, get) -> np.ndarray:
    poses = _pose_part(path, "poses", get("poses"), SMPLH_WIDTH, None)
    return poses.reshape(len(poses), -1, 3)


def _smplx_poses(path, get, keys) -> np.ndarray:
    if "root_orient" not in keys:
        poses = _pose_part(path, "poses", get("poses"), SMPLX_WIDTH, None)
        return poses.reshape(len(poses), -1, 3)
    frames = None
    parts = []
    for key, width in SMPLX_PARTS:
        if key not in keys:
            raise FormatError(path, f"no {key!r}, which an AMASS SMPL-X motion has", field=key)
        parts.append(_pose_part(path, key, get(key), width, frames))
        frames = len(parts[0])
    return np.concatenate(parts, axis=1).reshape(frames, -1, 3)


def _text(path, key: str, get, keys) -> str:
    """A string-valued key (``gender``, ``surface_model_type``) as text, "" when absent."""
    if key not in keys:
        return ""
    value = get(key)
    text = value.reshape(()).item() if value.size == 1 else None
    if not isinstance(text, (str, bytes)):
        raise FormatError(path, f"{value.dtype} of shape {value.shape}, not a word", field=key)
    if isinstance(text, bytes):
        text = text.decode("latin1")
    if not text.isprintable():     # it is shown in info and notes: no terminal escapes
        raise FormatError(path, f"{text!r}: not a word (it holds control characters)",
                          field=key)
    return text.strip().lower()
