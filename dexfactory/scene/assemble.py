"""Assemble a hand and an object into one MuJoCo model with ``mujoco.MjSpec``.

The hand is floating and mocap-rooted: its root body gets a free joint, welded by a stiff weld
equality to a mocap body that places it (and moves it, for the lift test). A weld rather than
making the root itself the mocap body, because MJX-JAX computes the children of a mocap body
from the model's body pose, not the mocap pose (mujoco/mjx/_src/smooth.py, kinematics), which
would leave the fingers behind. The object gets a free joint, and every hand collider is paired with every object geom through an
explicit ``<pair>`` (the hand files set contype/conaffinity to 0, so nothing else collides: MJX
is fastest with explicit pairs, and the pair is where the protocol's friction and solver
parameters live). An optional table is a static box whose top sits at z = 0.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import mujoco
import numpy as np

from dexfactory.errors import SimulationError
from dexfactory.scene.objects import add_mesh_asset
from dexfactory.protocol import PhysicsOptions  # noqa: F401  (the protocol's physics; re-exported)

COLLIDER_GROUP = 3
TABLE_HALF_SIZE = (0.4, 0.4, 0.02)


_INTEGRATORS = {
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
    "euler": mujoco.mjtIntegrator.mjINT_EULER,
    "rk4": mujoco.mjtIntegrator.mjINT_RK4,
    "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
}
_CONES = {"elliptic": mujoco.mjtCone.mjCONE_ELLIPTIC, "pyramidal": mujoco.mjtCone.mjCONE_PYRAMIDAL}
_SOLVERS = {"newton": mujoco.mjtSolver.mjSOL_NEWTON, "cg": mujoco.mjtSolver.mjSOL_CG}


@dataclass(frozen=True)
class Scene:
    """A compiled hand + object model and the indices the engines and tests need."""

    model: mujoco.MjModel
    hand: object  # dexfactory.scene.hands.Hand
    obj: object  # dexfactory.scene.objects.ObjectAsset
    scale: float
    physics: PhysicsOptions
    table: bool
    object_joint: str
    object_body: int
    object_qpos_adr: int  # start of the object's 7 free-joint qpos (-1 if fixed)
    object_dof_adr: int
    root_qpos_adr: int  # start of the hand root's 7 free-joint qpos
    mocap_id: int
    hand_qpos_adr: np.ndarray  # (dof,) qpos address of each hand joint, hand.yaml order
    hand_dof_adr: np.ndarray
    actuator_ids: np.ndarray  # (dof,) actuator of each hand joint
    hand_pairs: np.ndarray  # pair ids, hand collider x object geom
    table_pairs: np.ndarray  # pair ids, object x table
    hand_collider_geoms: np.ndarray
    object_geoms: np.ndarray
    hand_bodies: np.ndarray  # body ids of the hand (root first)
    nominal_kp: np.ndarray = field(repr=False)  # (nu,) actuator kp as compiled

    @property
    def dof(self) -> int:
        return int(self.hand_qpos_adr.shape[0])

    def body_id(self, name: str) -> int:
        """The id of a body of the scene.

        Args:
          name: a body name of the compiled model.

        Returns:
          Its body id.
        """
        i = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, name)
        if i < 0:
            raise KeyError(f"body {name!r} not in the assembled scene")
        return i

    def initial_qpos(
        self,
        hand_q: np.ndarray,
        object_pos=(0.0, 0.0, 0.0),
        object_quat=(1.0, 0.0, 0.0, 0.0),
        *,
        root_pos=(0.0, 0.0, 0.0),
        root_quat=(1.0, 0.0, 0.0, 0.0),
    ) -> np.ndarray:
        """qpos rows (N, nq): hand joints at ``hand_q`` (N, dof), hand root and object placed.

        Poses broadcast against the N rows. The hand root defaults to the world origin, where
        the mocap body starts; a root placed elsewhere needs the same mocap pose
        (``State.initial(..., mocap_pos=root_pos, mocap_quat=root_quat)``).

        Args:
          hand_q: (N, dof) hand joint positions, ``hand.yaml`` order.
          object_pos: (3,) or (N, 3) object position (free object only).
          object_quat: (4,) or (N, 4) wxyz object orientation.
          root_pos: (3,) or (N, 3) hand root position.
          root_quat: (4,) or (N, 4) wxyz hand root orientation.

        Returns:
          (N, nq) qpos rows.
        """
        hand_q = np.atleast_2d(np.asarray(hand_q, dtype=float))
        qpos = np.tile(self.model.qpos0, (hand_q.shape[0], 1))
        qpos[:, self.hand_qpos_adr] = hand_q
        r = self.root_qpos_adr
        qpos[:, r : r + 3] = np.asarray(root_pos, dtype=float).reshape(-1, 3)
        qpos[:, r + 3 : r + 7] = np.asarray(root_quat, dtype=float).reshape(-1, 4)
        if self.object_qpos_adr >= 0:
            qpos[:, self.object_qpos_adr : self.object_qpos_adr + 3] = np.asarray(object_pos, dtype=float)
            qpos[:, self.object_qpos_adr + 3 : self.object_qpos_adr + 7] = np.asarray(object_quat, dtype=float)
        return qpos


def place_hand(scene: Scene, data: mujoco.MjData, root_pos, root_quat, q) -> None:
    """Kinematics of the hand at a root pose (object frame) and joints ``q``; ``mj_jac``-ready.

    Args:
      scene: the assembled scene.
      data: its ``MjData``, overwritten (qpos, mocap pose, kinematics, ``cdof``).
      root_pos: (3,) hand root position in the object frame.
      root_quat: (4,) wxyz.
      q: (dof,) joint vector, ``hand.yaml`` order.
    """
    # Hand root and joints placed; a free object stays at its origin pose (qpos0).
    data.qpos[:] = scene.initial_qpos(q, root_pos=root_pos, root_quat=root_quat)[0]
    data.mocap_pos[scene.mocap_id] = root_pos
    data.mocap_quat[scene.mocap_id] = root_quat
    mujoco.mj_kinematics(scene.model, data)
    mujoco.mj_comPos(scene.model, data)  # cdof, needed by mj_jac


def _name_unnamed_geoms(body: mujoco.MjsBody, prefix: str, counter: list[int]) -> None:
    for g in body.geoms:
        if not g.name:
            g.name = f"{prefix}{counter[0]}"
            counter[0] += 1
    for child in body.bodies:
        _name_unnamed_geoms(child, prefix, counter)


def _iter_bodies(body: mujoco.MjsBody):
    yield body
    for child in body.bodies:
        yield from _iter_bodies(child)


def assemble(
    hand,
    obj,
    *,
    scale: float = 1.0,
    table: bool = False,
    object_joint: Literal["free", "fixed"] = "free",
    physics: PhysicsOptions | None = None,
    object_mass: float | None = None,
    mesh_pool=None,
) -> Scene:
    """Build one model: mocap-rooted ``hand``, ``obj`` (scaled by ``scale``), optional table.

    ``object_joint="fixed"`` welds the object to the world (stage-2 refinement holds it still).
    ``object_mass`` defaults to the protocol's; pass ``obj.mass`` for real masses.

    Args:
      hand: a ``dexfactory.scene.hands.Hand``.
      obj: an ``ObjectAsset``.
      scale: uniform object scale.
      table: add the table box (top at z = 0) and object-table pairs.
      object_joint: ``"free"`` (a free joint) or ``"fixed"`` (welded to the world).
      physics: the protocol's :class:`PhysicsOptions` (default: ``dexfactory.protocol``'s).
      object_mass: object mass, kg (default ``physics.object_mass``).
      mesh_pool: the meshes of several (object, scale) members, all added to the model in one
        order, ``obj``'s geoms using its own (see :mod:`dexfactory.scene.layout`): every
        member's model then has the same mesh arrays. None: only ``obj``'s meshes.

    Returns:
      A :class:`Scene`: the compiled model and the indices engines and tests use.

    Raises:
      SimulationError: the hand has no colliders, or the model does not compile.
    """
    physics = physics or PhysicsOptions()
    spec = hand.spec()
    opt = spec.option
    opt.timestep = physics.timestep
    opt.gravity = np.asarray(physics.gravity, dtype=float)
    opt.integrator = _INTEGRATORS[physics.integrator]
    opt.cone = _CONES[physics.cone]
    opt.impratio = physics.impratio
    opt.solver = _SOLVERS[physics.solver]
    opt.iterations = physics.iterations
    opt.ls_iterations = physics.ls_iterations

    root = spec.body(hand.config.root_body)
    if root is None:
        raise SimulationError(f"hand {hand.name}: root body {hand.config.root_body!r} missing from its MJCF")
    root.add_freejoint(name="hand_root_free")
    spec.worldbody.add_body(name="hand_mocap", mocap=True)
    spec.add_equality(
        type=mujoco.mjtEq.mjEQ_WELD,
        name="hand_root_weld",
        objtype=mujoco.mjtObj.mjOBJ_BODY,
        name1="hand_mocap",
        name2=hand.config.root_body,
        solref=list(physics.root_solref),
        solimp=list(physics.root_solimp),
    )
    _name_unnamed_geoms(root, "hand_geom_", [0])
    hand_colliders = [g.name for b in _iter_bodies(root) for g in b.geoms if g.group == COLLIDER_GROUP]
    if not hand_colliders:
        raise SimulationError(f"hand {hand.name}: no collider geoms in group {COLLIDER_GROUP}")

    body = spec.worldbody.add_body(name="object")
    if object_joint == "free":
        body.add_freejoint(name="object_free")
    own_meshes = None
    if mesh_pool is not None:
        for name, vertices in mesh_pool.assets:
            add_mesh_asset(spec, name, vertices)
        own_meshes = mesh_pool.names_of(obj, scale)
    geoms = obj.add_to_body(spec, body, scale=scale, name_prefix="object", mass=object_mass or physics.object_mass,
                            mesh_names=own_meshes)
    object_geoms = [g.name for g in geoms]

    pair_kw = dict(
        condim=physics.condim,
        friction=[physics.friction[0], physics.friction[0], physics.friction[1], physics.friction[2], physics.friction[2]],
        solref=list(physics.solref),
        solimp=list(physics.solimp),
    )
    hand_pair_names, table_pair_names = [], []
    for hg in hand_colliders:
        for og in object_geoms:
            name = f"pair_{hg}__{og}"
            spec.add_pair(name=name, geomname1=hg, geomname2=og, **pair_kw)
            hand_pair_names.append(name)
    if table:
        spec.worldbody.add_geom(
            name="table",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=list(TABLE_HALF_SIZE),
            pos=[0.0, 0.0, -TABLE_HALF_SIZE[2]],
            rgba=[0.55, 0.45, 0.35, 1.0],
            contype=0,
            conaffinity=0,
            group=COLLIDER_GROUP,
        )
        # Only the object touches the table: the lift test turns every grasp palm-down, and a
        # wrapping grasp's fingertips would otherwise dig into the table top before the lift.
        for g in object_geoms:
            name = f"pair_{g}__table"
            spec.add_pair(name=name, geomname1=g, geomname2="table", **pair_kw)
            table_pair_names.append(name)
    spec.worldbody.add_light(pos=[0.3, -0.3, 0.8], dir=[-0.3, 0.3, -0.8], diffuse=[0.8, 0.8, 0.8])

    try:
        model = spec.compile()
    except ValueError as exc:
        raise SimulationError(f"hand {hand.name} + object {obj.id}: model does not compile: {exc}") from exc

    def ids(obj_type, names):
        return np.array([mujoco.mj_name2id(model, obj_type, n) for n in names], dtype=np.int32)

    joint_ids = ids(mujoco.mjtObj.mjOBJ_JOINT, hand.joint_names)
    if (joint_ids < 0).any():
        missing = [n for n, i in zip(hand.joint_names, joint_ids) if i < 0]
        raise SimulationError(f"hand {hand.name}: joints {missing} missing from the compiled model")
    actuator_ids = np.array(
        [int(np.flatnonzero((model.actuator_trnid[:, 0] == j) & (model.actuator_trntype == 0))[0]) for j in joint_ids],
        dtype=np.int32,
    )
    object_body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "object")
    root_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, hand.config.root_body)
    hand_bodies = np.array([b for b in range(model.nbody) if model.body_rootid[b] == root_id], dtype=np.int32)
    if object_joint == "free":
        jnt = model.body_jntadr[object_body]
        qadr, dadr = int(model.jnt_qposadr[jnt]), int(model.jnt_dofadr[jnt])
    else:
        qadr = dadr = -1
    mocap_body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "hand_mocap")
    return Scene(
        model=model,
        hand=hand,
        obj=obj,
        scale=float(scale),
        physics=physics,
        table=table,
        object_joint=object_joint,
        object_body=object_body,
        object_qpos_adr=qadr,
        object_dof_adr=dadr,
        root_qpos_adr=int(model.jnt_qposadr[model.body_jntadr[root_id]]),
        mocap_id=int(model.body_mocapid[mocap_body]),
        hand_qpos_adr=model.jnt_qposadr[joint_ids].astype(np.int32),
        hand_dof_adr=model.jnt_dofadr[joint_ids].astype(np.int32),
        actuator_ids=actuator_ids,
        hand_pairs=ids(mujoco.mjtObj.mjOBJ_PAIR, hand_pair_names),
        table_pairs=ids(mujoco.mjtObj.mjOBJ_PAIR, table_pair_names),
        hand_collider_geoms=ids(mujoco.mjtObj.mjOBJ_GEOM, hand_colliders),
        object_geoms=ids(mujoco.mjtObj.mjOBJ_GEOM, object_geoms),
        hand_bodies=hand_bodies,
        nominal_kp=model.actuator_gainprm[:, 0].copy(),
    )
