"""A SMPL-family body as a skinrender Model: its regressed joints as the skeleton (rest
rotations the identity, as the body's rest pose is), one skin whose inverse bind
matrices undo the rest joints, one part (the shaped template, its faces and weights,
``posedirs`` as pose correctives), so that posing and skinning give smplx's vertices.

G(j) · IBM(j) = G(j) · T(-J_j) is smplx's A_j (``batch_rigid_transform``), and the root's
translation J_0 + trans puts smplx's ``transl`` (and AMASS's ``trans``) after the pose.
"""

from __future__ import annotations

import numpy as np

from ..model import MeshPart, Model, PoseCorrectives, Skeleton, Skin
from ..rig import compose
from ..skinning import Influences
from .body import Body
from .smpl import regress_joints


def rest_joints(body: Body) -> np.ndarray:
    """(J, 3) the joints regressed from the body's shaped template."""
    return regress_joints(body.J_regressor, body.shaped(body.betas))


def body_skeleton(body: Body, joints: np.ndarray) -> Skeleton:
    """The joints as nodes: each at its offset from its parent, unrotated, unscaled."""
    count = len(joints)
    offsets = joints.copy()
    offsets[1:] -= joints[body.parents[1:]]
    rotations = np.tile([1.0, 0.0, 0.0, 0.0], (count, 1))
    ones = np.ones((count, 3))
    return Skeleton(names=body.joint_names, parents=body.parents.copy(), translations=offsets,
                    rotations=rotations, scales=ones,
                    rest_local=compose(offsets, rotations, ones))


def body_model(body: Body, notices: tuple[str, ...] = ()) -> Model:
    """The Model of ``body`` with its betas (see the module docstring)."""
    shaped = body.shaped(body.betas)
    joints = regress_joints(body.J_regressor, shaped)
    count = len(joints)
    inverse_bind = np.tile(np.eye(4), (count, 1, 1))
    inverse_bind[:, :3, 3] = -joints
    influences = Influences.from_dense(body.weights)
    correctives = PoseCorrectives(joints=np.arange(1, count), directions=body.pose_directions)
    part = MeshPart(vertices=shaped, faces=body.faces, smooth_normals=True, skin=0,
                    joints=influences.joints, weights=influences.weights,
                    correctives=correctives, name="body", source=body.source)
    return Model(skeleton=body_skeleton(body, joints),
                 skins=(Skin(joints=np.arange(count), inverse_bind=inverse_bind, name="body"),),
                 parts=(part,), name=model_name(body), source=body.folder or body.source,
                 kind="smpl", info={"body": describe_body(body)}, notices=notices, body=body)


def model_name(body: Body) -> str:
    return f"{body.title} {body.gender}".strip() if body.gender else body.title


def describe_body(body: Body) -> list[str]:
    """What ``info`` lists of the body: family, gender, file, shape space, betas."""
    shown = ", ".join(f"{b:.4g}" for b in body.betas)
    where = "--betas" if body.betas_given else "default"
    lines = [f"{body.title}, {body.gender or 'gender not given'}, from {body.source}",
             f"{body.shapedirs.shape[-1]} shape directions, betas ({where}): {shown}",
             f"{len(body.pose_directions)} pose corrective directions"]
    if body.exprdirs is not None:
        lines.append(f"{body.exprdirs.shape[-1]} expression directions")
    return lines
