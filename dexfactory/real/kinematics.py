"""Forward kinematics of a compiled MjModel in JAX (jittable, differentiable).

Written here rather than calling MJX because the retargeter needs only the body chain
(body_pos, body_quat, jnt_axis, jnt_pos, parent ids) of a 16-joint hand: a few dozen small
matrix products that jit to microseconds, without MJX's full data structure. Follows
``mj_kinematics``: child frame = parent frame ∘ (body_pos, body_quat), then each hinge/slide
joint of the body rotates/translates about its anchor by ``qpos - qpos0``.
"""

from __future__ import annotations

import jax.numpy as jnp
import mujoco
import numpy as np

from dexfactory.scene.frames import axis_angle_jax, quat_to_mat

from dexfactory.errors import AssetError

_HINGE, _SLIDE = int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE)


class JaxKinematics:
    """FK for the hinge/slide joints named ``joint_names`` (q in that order); other joints held at qpos0.

    Positions are expressed in the frame of ``root_body`` (default: the world), so a mocap or
    fixed root does not matter to the retargeter.
    """

    def __init__(self, model: mujoco.MjModel, joint_names, root_body: str | None = None):
        self.joint_names = tuple(joint_names)
        self._jid = []
        for name in self.joint_names:
            j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
            if j < 0:
                raise AssetError(f"kinematics: joint {name!r} is not in the model")
            if int(model.jnt_type[j]) not in (_HINGE, _SLIDE):
                raise AssetError(f"kinematics: joint {name!r} is not a hinge or slide joint")
            self._jid.append(j)
        self.nbody = model.nbody
        self.parent = model.body_parentid.copy()
        self.body_pos = model.body_pos.copy()
        self.body_mat = np.stack([quat_to_mat(q) for q in model.body_quat])
        index_of = {j: i for i, j in enumerate(self._jid)}
        self.body_joints: list[list[tuple]] = [[] for _ in range(model.nbody)]
        for j in range(model.njnt):
            if int(model.jnt_type[j]) not in (_HINGE, _SLIDE):
                continue   # free/ball joints (the object) are not part of the hand chain
            self.body_joints[model.jnt_bodyid[j]].append(
                (index_of.get(j), int(model.jnt_type[j]), model.jnt_axis[j].copy(), model.jnt_pos[j].copy(),
                 float(model.qpos0[model.jnt_qposadr[j]])))
        self.root = 0
        if root_body is not None:
            self.root = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, root_body)
            if self.root < 0:
                raise AssetError(f"kinematics: body {root_body!r} is not in the model")
        self.site_body = model.site_bodyid.copy()
        self.site_pos = model.site_pos.copy()
        self._model = model

    def site_ids(self, names) -> np.ndarray:
        ids = [mujoco.mj_name2id(self._model, mujoco.mjtObj.mjOBJ_SITE, n) for n in names]
        missing = [n for n, i in zip(names, ids) if i < 0]
        if missing:
            raise AssetError(f"kinematics: sites {missing} are not in the model")
        return np.asarray(ids)

    def body_ids(self, names) -> np.ndarray:
        ids = [mujoco.mj_name2id(self._model, mujoco.mjtObj.mjOBJ_BODY, n) for n in names]
        missing = [n for n, i in zip(names, ids) if i < 0]
        if missing:
            raise AssetError(f"kinematics: bodies {missing} are not in the model")
        return np.asarray(ids)

    def forward(self, q):
        """World ``(xpos (nbody, 3), xmat (nbody, 3, 3))`` for joint vector ``q``."""
        xpos = [jnp.zeros(3)]
        xmat = [jnp.eye(3)]
        for b in range(1, self.nbody):
            p = self.parent[b]
            pos = xpos[p] + xmat[p] @ self.body_pos[b]
            mat = xmat[p] @ self.body_mat[b]
            for qi, jtype, axis, anchor, q0 in self.body_joints[b]:
                angle = (q[qi] if qi is not None else q0) - q0
                if jtype == _HINGE:
                    xanchor = pos + mat @ anchor
                    mat = mat @ axis_angle_jax(axis, angle)
                    pos = xanchor - mat @ anchor
                else:
                    pos = pos + mat @ (axis * angle)
            xpos.append(pos)
            xmat.append(mat)
        return jnp.stack(xpos), jnp.stack(xmat)

    def in_root(self, points, xpos, xmat):
        """Express world points in the root body frame."""
        return (points - xpos[self.root]) @ xmat[self.root]

    def sites(self, q, site_ids):
        """Site positions ``(k, 3)`` in the root frame."""
        xpos, xmat = self.forward(q)
        pts = xpos[self.site_body[site_ids]] + jnp.einsum("kij,kj->ki", xmat[self.site_body[site_ids]],
                                                            self.site_pos[site_ids])
        return self.in_root(pts, xpos, xmat)

    def bodies(self, q, body_ids):
        xpos, xmat = self.forward(q)
        return self.in_root(xpos[body_ids], xpos, xmat)
