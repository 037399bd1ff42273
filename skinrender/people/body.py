"""A SMPL, SMPL-H or SMPL-X body model read from its file (or a folder of them, one per
gender, as the smplx package or AMASS lays them out) and checked: the arrays of the
forward pass (:mod:`.smpl`) with the shape the user chose.

The family follows from ``posedirs``, as human_body_prior's BodyModel tells it: 9 (J - 1)
pose features for SMPL's 24 joints, SMPL-H's 52 or SMPL-X's 55.
"""

from __future__ import annotations

import dataclasses
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import FormatError, SkinrenderError
from ..formats._text import MAX_COORDINATE
from ..formats.folder import NEGATIVE_WEIGHT_TOLERANCE, WEIGHT_SUM_TOLERANCE, inside
from ..formats.smpl_files import bounded_float64, read_body_file
from .smpl import blend_shapes

FAMILIES = {24: "smpl", 52: "smplh", 55: "smplx"}        # joints -> family
TITLES = {"smpl": "SMPL", "smplh": "SMPL-H", "smplx": "SMPL-X"}
GENDERS = ("neutral", "female", "male")
BODY_SUFFIXES = (".npz", ".pkl")

BODY_JOINTS = ("pelvis", "left_hip", "right_hip", "spine1", "left_knee", "right_knee",
               "spine2", "left_ankle", "right_ankle", "spine3", "left_foot", "right_foot",
               "neck", "left_collar", "right_collar", "head", "left_shoulder",
               "right_shoulder", "left_elbow", "right_elbow", "left_wrist", "right_wrist")
HAND_JOINTS = tuple(f"{finger}{n}" for finger in ("index", "middle", "pinky", "ring", "thumb")
                    for n in (1, 2, 3))
JOINT_NAMES = {
    "smpl": BODY_JOINTS + ("left_hand", "right_hand"),
    "smplh": BODY_JOINTS + tuple(f"{side}_{j}" for side in ("left", "right")
                                 for j in HAND_JOINTS),
    "smplx": BODY_JOINTS + ("jaw", "left_eye_smplhf", "right_eye_smplhf")
    + tuple(f"{side}_{j}" for side in ("left", "right") for j in HAND_JOINTS),
}


@dataclass(frozen=True, eq=False)
class Body:
    """A body model and its shape.

    family: "smpl", "smplh" or "smplx"; gender: one of GENDERS, or "" when the file does
    not say; source: the file read; folder: the folder it was chosen from (a folder of
    genders), or None. Arrays, float64: v_template (V, 3); shapedirs (V, 3, S) the shape
    space; exprdirs (V, 3, E) SMPL-X's expressions, or None; pose_directions (P, V, 3)
    ``posedirs`` with the pose features first (P = 9 (J - 1)); J_regressor (J, V);
    weights (V, J); parents (J,) int64, -1 for the root; faces (F, 3) int64;
    hands_components (2, 45, 45) and hands_mean (2, 45) (left, right), or None for SMPL.
    betas: (B,) the shape, B <= S; betas_given: whether the user chose them (--betas),
    so that a motion's own betas do not replace them.
    """

    family: str
    gender: str
    source: str
    v_template: np.ndarray
    shapedirs: np.ndarray
    exprdirs: np.ndarray | None
    pose_directions: np.ndarray
    J_regressor: np.ndarray      # noqa: N815  (the files' own name)
    weights: np.ndarray
    parents: np.ndarray
    faces: np.ndarray
    hands_components: np.ndarray | None = None
    hands_mean: np.ndarray | None = None
    betas: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0))
    betas_given: bool = False
    folder: str | None = None

    @property
    def title(self) -> str:
        return TITLES[self.family]

    @property
    def joint_names(self) -> tuple[str, ...]:
        return JOINT_NAMES[self.family]

    @property
    def posedirs(self) -> np.ndarray:
        """(V, 3, P), the files' layout (a view)."""
        return self.pose_directions.transpose(1, 2, 0)

    def shaped(self, betas: np.ndarray, expression: np.ndarray | None = None) -> np.ndarray:
        """(B,) betas (B <= S) and (E,) or (F, E) expression coefficients -> (V, 3) or
        (F, V, 3) the shaped template v_template + Σ b_s S_s (+ Σ e_k E_k)."""
        betas = np.asarray(betas, dtype=np.float64)
        shaped = self.v_template + blend_shapes(betas, self.shapedirs[..., :len(betas)])
        if expression is not None and self.exprdirs is not None:
            expression = np.asarray(expression, dtype=np.float64)
            shaped = shaped + blend_shapes(expression, self.exprdirs[..., :expression.shape[-1]])
        return shaped

    def with_shape(self, betas, given: bool = True, what: str = "betas") -> "Body":
        """The body with (B,) betas; a SkinrenderError when B exceeds its shape space."""
        betas = np.asarray(betas, dtype=np.float64).reshape(-1)
        if len(betas) > self.shapedirs.shape[-1]:
            raise SkinrenderError(f"{what}: {len(betas)} coefficients, but {self.source} has "
                                  f"{self.shapedirs.shape[-1]} shape directions")
        with np.errstate(all="ignore"):     # an overflow is what is reported
            reach = np.abs(self.shaped(betas)).max(initial=0.0)
        if not reach <= MAX_COORDINATE:
            raise SkinrenderError(f"{what}: they shape the body beyond the limit of "
                                  f"{MAX_COORDINATE:g} in magnitude (a vertex at {reach:.3g})")
        return dataclasses.replace(self, betas=betas, betas_given=given)


def read_body(path: str | os.PathLike, gender: str | None = None) -> Body:
    """A body model file, or a folder of them (one per gender, ``SMPLX_MALE.npz`` or
    ``male/model.npz``), that of ``gender`` (default: neutral, else the first there)."""
    path = Path(path)
    if path.is_dir():
        choices = gender_files(path)
        if not choices:
            raise SkinrenderError(f"{path}: no body model files (SMPL_NEUTRAL.pkl, "
                                  "SMPLH_MALE.npz, SMPLX_FEMALE.npz, male/model.npz, ...)")
        pick = gender if gender in choices else next(g for g in GENDERS if g in choices)
        chosen = inside(path, os.path.relpath(choices[pick], path))   # no link out of it
        body = body_from_arrays(chosen, read_body_file(chosen), pick)
        return dataclasses.replace(body, folder=str(path))
    return body_from_arrays(path, read_body_file(path), gender_of_name(path.name))


def gender_files(folder: Path) -> dict[str, Path]:
    """gender -> the body model file of that gender in ``folder``, an .npz before a .pkl."""
    found: dict[str, Path] = {}
    try:
        entries = sorted(folder.iterdir())
    except OSError as e:
        raise SkinrenderError(f"{folder}: cannot list the folder: {e.strerror or e}") from None
    for entry in entries:
        name = entry.name.lower()
        stem, suffix = os.path.splitext(name)
        if suffix in BODY_SUFFIXES and entry.is_file():
            family, _, gender = stem.partition("_")
            if family in ("smpl", "smplh", "smplx") and gender in GENDERS:
                if gender not in found or suffix == ".npz":
                    found[gender] = entry
        elif name in GENDERS and (entry / "model.npz").is_file():
            found.setdefault(name, entry / "model.npz")
    return found


def gender_of_name(name: str) -> str:
    """The gender a file's name gives (SMPLX_MALE.npz, basicModel_f_lbs_...), or ""."""
    lower = name.lower()
    for gender in GENDERS:
        if gender in lower:
            return gender
    for mark, gender in (("_m_", "male"), ("_f_", "female")):
        if mark in lower:
            return gender
    return ""


def _check(path, key: str, array: np.ndarray, shape: tuple, what: str) -> np.ndarray:
    """The array, float64 (or int64 for "index"), with the shape ``shape`` (None: any)."""
    if array.ndim != len(shape) or any(s is not None and n != s
                                       for n, s in zip(array.shape, shape)):
        wanted = " x ".join("N" if s is None else str(s) for s in shape)
        raise FormatError(path, f"shape {' x '.join(map(str, array.shape)) or 'scalar'}, "
                          f"expected {wanted}", field=key)
    if not np.issubdtype(array.dtype, np.number):    # a bool is no number here
        raise FormatError(path, f"{array.dtype} values, not numbers", field=key)
    if np.iscomplexobj(array):
        raise FormatError(path, f"{array.dtype} values: complex, not real numbers", field=key)
    if what == "index":
        if np.issubdtype(array.dtype, np.floating):
            if not (np.isfinite(array).all() and (np.abs(array) < 2 ** 62).all()
                    and (array == np.round(array)).all()):
                raise FormatError(path, "indices that are not whole numbers (within "
                                  "int64's range)", field=key)
        return array.astype(np.int64)
    return bounded_float64(path, key, array)


def _check_weights(path, weights: np.ndarray) -> np.ndarray:
    """(V, J) weights, each at least 0 and each vertex's summing to 1 (within
    tolerance, as a model folder's): others skin a vertex off its joints."""
    negative = np.argwhere(weights < -NEGATIVE_WEIGHT_TOLERANCE)
    if negative.size:
        v, j = (int(i) for i in negative[0])
        raise FormatError(path, f"vertex {v}, joint {j}: negative weight {weights[v, j]:.6g}",
                          field="weights")
    sums = weights.sum(axis=1)
    off = np.flatnonzero(np.abs(sums - 1.0) > WEIGHT_SUM_TOLERANCE)
    if off.size:
        raise FormatError(path, f"vertex {off[0]}: weights sum to {sums[off[0]]:.6g}, not 1 "
                          f"(tolerance {WEIGHT_SUM_TOLERANCE:g})", field="weights")
    return weights


def body_from_arrays(path, arrays: dict, gender: str = "") -> Body:
    """A body model file's arrays (:func:`..formats.smpl_files.read_body_file`) checked
    against each other; FormatError naming the file and the key."""
    v_template = _check(path, "v_template", arrays["v_template"], (None, 3), "float")
    count = len(v_template)
    weights = _check(path, "weights", arrays["weights"], (count, None), "float")
    joints = weights.shape[1]
    if joints not in FAMILIES:
        raise FormatError(path, f"{joints} joints: not SMPL's 24, SMPL-H's 52 or SMPL-X's 55",
                          field="weights")
    weights = _check_weights(path, weights)
    family = FAMILIES[joints]
    shapedirs = arrays["shapedirs"]
    if shapedirs.ndim == 2:
        shapedirs = shapedirs[..., None]
    shapedirs = _check(path, "shapedirs", shapedirs, (count, 3, None), "float")
    posedirs = _check(path, "posedirs", arrays["posedirs"], (count, 3, 9 * (joints - 1)), "float")
    regressor = _check(path, "J_regressor", arrays["J_regressor"], (joints, count), "float")
    tree = _check(path, "kintree_table", arrays["kintree_table"], (2, joints), "index")
    faces = _check(path, "f", arrays["f"], (None, 3), "index")
    if not len(faces):
        raise FormatError(path, "no faces: a body with nothing to draw", field="f")
    if faces.min() < 0 or faces.max() >= count:
        raise FormatError(path, f"a face index outside the {count} vertices", field="f")
    parents = np.where((tree[0] < 0) | (tree[0] >= joints), -1, tree[0])
    parents[0] = -1
    if (parents[1:] < 0).any() or (parents[1:] >= np.arange(1, joints)).any():
        raise FormatError(path, "a joint's parent comes after it (or it has none)",
                          field="kintree_table")
    exprdirs = None
    if family == "smplx":    # smplx's split: 300 shape + 100 expression, or 10 + 10
        split = 300 if shapedirs.shape[-1] >= 400 else min(10, shapedirs.shape[-1])
        shapedirs, exprdirs = shapedirs[..., :split], shapedirs[..., split:split + 100]
    components = means = None
    if family != "smpl":
        hands = []
        for key, shape in (("hands_componentsl", (45, 45)), ("hands_componentsr", (45, 45)),
                           ("hands_meanl", (45,)), ("hands_meanr", (45,))):
            if key not in arrays:
                raise FormatError(path, f"no {key!r}, which a {TITLES[family]} model has",
                                  field=key)
            hands.append(_check(path, key, arrays[key], shape, "float"))
        components, means = np.stack(hands[:2]), np.stack(hands[2:])
    return Body(family=family, gender=gender, source=os.fspath(path), v_template=v_template,
                shapedirs=shapedirs, exprdirs=exprdirs,
                pose_directions=np.ascontiguousarray(posedirs.transpose(2, 0, 1)),
                J_regressor=regressor, weights=weights, parents=parents, faces=faces,
                hands_components=components, hands_mean=means,
                betas=np.zeros(min(10, shapedirs.shape[-1])))
