"""Grasp-and-lift on MJX: the brax / MuJoCo Playground environment interface, pure jit/vmap-able functions.

``reset(rng) -> State`` puts the hand at a stored validated grasp's pregrasp pose over the
object resting on the table (the lift test's placement: palm down, ``validate.lift``), and
``step(state, action) -> State`` applies one 20 Hz action: joint-target deltas for every
actuated hand joint (the hand's free joints: all of Allegro's and LEAP's, 18 of Shadow's 24;
Shadow's coupled distal targets follow their middle joints' and its held wrist stays at its
value, :meth:`~dexfactory.scene.hands.Hand.free_joint_map`) plus one wrist (mocap) height rate,
then runs the physics steps of one control period. Physics state, rollouts and episodes keep the
hand's full joint vector.
The scene is the lift test's (``scene.assemble`` with a table) with the protocol's physics,
gravity on (``EnvConfig.physics`` may override fields of :class:`~dexfactory.protocol.PhysicsOptions`).

Observation (one flat float32 vector): hand joint positions and velocities (every joint), the
previous action, the object position (palm frame) and orientation (first two columns of its
rotation matrix in the palm frame), the wrist height above its start, the stored grasp's joint
targets minus the current targets (actuated joints; the grasp library as the prior), and with
``EnvConfig.tactile`` set, one tactile reading per fingertip pad (``hand.yaml``'s
``tactile_sensors`` order): the tactile module's normal-force estimate (N) of the pad's depth
map (:func:`dexfactory.tactile.mujoco_io.read_pads`, computed from the MJX data inside the step;
0 for a pad the object does not reach).

Reward per step: ``w_contact`` x fraction of fingers touching the object, minus ``w_prior`` x
the mean distance (rad) of the actuated joints' targets from the stored grasp's, ``w_lift`` x the
object's rise over the target height (clipped to [0, 1]), ``w_hold`` while at the target
height, ``w_success`` once the hold lasted ``hold_steps``; penalties ``w_eject`` when the object
leaves the palm (the episode ends) and ``w_limit`` x rad the raw joint targets asked past the
hand's safe range (they are clipped to it). ``State.metrics``: ``contact_per_step``,
``prior_per_step`` (rad), ``height_per_step`` (m), ``limit_per_step``, ``success`` and
``ejected`` (1 on the step it happens).

Randomisation: given :class:`~dexfactory.randomize.WorldParams` (W drawn worlds), every reset
draws one of them (``info['world']``) and every physics step of that episode runs with that
world's model fields, the arrays ``sim.world_fields`` gives the engines (friction, object mass,
actuator gain, joint damping, table height), swapped into the MJX model as the mjx engine does;
the table height moves the object and the wrist start with the table top. Object scale is
geometry: one environment holds one scale (its reset set's).

:func:`observation` and :func:`task_step` are the observation layout and the success / ejection
bookkeeping as pure functions of arrays, so a policy can be run on other physics (the real
module's stand-in, ``rl/evaluate.py``) with the inputs it was trained on.
"""

from __future__ import annotations

from dataclasses import dataclass

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
from brax.envs.base import Env, State

from dexfactory.data.record import Grasps
from dexfactory.errors import ConfigError
from dexfactory.randomize import WorldParams
from dexfactory.rl.config import EnvConfig
from dexfactory.sim import world_fields
from dexfactory.tactile.geometry import object_arrays
from dexfactory.tactile.mujoco_io import model_pads, read_pads, sensor_specs
from dexfactory.validate.lift import tabletop_placement, tabletop_scene


@dataclass(frozen=True)
class ResetSet:
    """The grasps resets start from: one object at one scale, poses in the object frame."""

    object_id: str
    object_category: str
    scale: float
    grasps: Grasps
    grasp_type: np.ndarray  # (G,) Feix id of each grasp
    grasp_ids: list[str]  # where each came from (shard:row)


def select_reset_set(table, object_id: str | None = None) -> ResetSet:
    """Pick the grasps of one (object, scale) from a grasp table: ``object_id`` or the most common object.

    Args:
      table: a :class:`dexfactory.data.GraspTable` of validated grasps of one hand.
      object_id: the object to keep (None: the one with the most rows; ties by name).

    Returns:
      The rows of that object at its most common scale.

    Raises:
      ConfigError: no rows, or ``object_id`` has none.
    """
    if len(table) == 0:
        raise ConfigError("rl: no validated grasps of the selected types; choose other --types or another --grasps job")
    objects = np.asarray(table["object_id"]).astype(str)
    if object_id is None:
        names, counts = np.unique(objects, return_counts=True)
        object_id = str(names[np.argmax(counts)])
    rows = np.flatnonzero(objects == object_id)
    if not len(rows):
        raise ConfigError(f"rl: env.object {object_id!r} has no validated grasps of the selected types; "
                          f"objects with some: {sorted(set(objects))}")
    scales = np.round(np.asarray(table["object_scale"], float)[rows], 6)
    values, counts = np.unique(scales, return_counts=True)
    rows = rows[scales == values[np.argmax(counts)]]
    sub = table.select(rows)
    ids = [f"row:{int(r)}" for r in rows]
    return ResetSet(object_id, str(sub["object_category"][0]), float(values[np.argmax(counts)]), sub.grasps(),
                    np.asarray(sub["grasp_type"], int), ids)


def _rot6(m: jax.Array) -> jax.Array:
    """First two columns of a 3x3 rotation matrix, flattened (a continuous orientation code)."""
    return m[:, :2].T.reshape(-1)


def observation(q, qd, prev_action, palm_pos, palm_rot, obj_pos, obj_rot, lift, prior_delta,
                tactile=None) -> jax.Array:
    """The environment's observation vector from its parts (any physics that can measure them).

    Args:
      q, qd: (dof,) hand joint positions and velocities.
      prev_action: (n + 1,) the previous action (n actuated joints).
      palm_pos, palm_rot: the palm frame in the world, (3,) and (3, 3).
      obj_pos, obj_rot: the object body's pose in the world, (3,) and (3, 3).
      lift: m the wrist is above its start.
      prior_delta: (n,) the stored grasp's targets minus the current targets, actuated joints.
      tactile: (S,) per-pad tactile force (N), or None when the environment observes none.

    Returns:
      (2 dof + 2 n + 11 [+ S],) float32.
    """
    palm_rot = jnp.asarray(palm_rot)
    rel_pos = palm_rot.T @ (jnp.asarray(obj_pos) - palm_pos)
    rel_rot = palm_rot.T @ jnp.asarray(obj_rot)
    parts = [jnp.asarray(q), jnp.asarray(qd), jnp.asarray(prev_action), rel_pos, _rot6(rel_rot),
             jnp.reshape(lift, (1,)), jnp.asarray(prior_delta)]
    if tactile is not None:
        parts.append(jnp.asarray(tactile))
    return jnp.concatenate(parts).astype(jnp.float32)


def task_step(config: EnvConfig, rise, palm_gain, hold, succeeded):
    """One control step of the lift-and-hold bookkeeping.

    Args:
      config: the task (target height, tolerance, hold steps, eject distance).
      rise: m the object is above where it rested.
      palm_gain: m the object is farther from the palm than at reset.
      hold: control steps at the target height in a row before this one.
      succeeded: 1 if the episode already succeeded, else 0.

    Returns:
      ``(at_target, hold, newly, ejected)``: at the target height now, the new hold count, the
      hold completed on this step (the first time), the object left the palm.
    """
    at_target = rise >= config.target_height - config.height_tolerance
    hold = jnp.where(at_target, hold + 1, 0)
    newly = (hold >= config.hold_steps) & (succeeded == 0)
    return at_target, hold, newly, palm_gain > config.eject_distance


class GraspLiftEnv(Env):
    """Lift an object from the table with a hand started at a validated grasp's pregrasp pose.

    Args:
      hand: a :class:`dexfactory.scene.hands.Hand`.
      obj: the :class:`~dexfactory.scene.objects.ObjectAsset` of ``resets``.
      resets: the grasps resets draw from (:func:`select_reset_set`).
      config: the task's :class:`EnvConfig`.
      worlds: per-world physics each reset draws one row of (None: the scene's nominal physics).
    """

    def __init__(self, hand, obj, resets: ResetSet, config: EnvConfig | None = None,
                 worlds: WorldParams | None = None):
        from mujoco import mjx

        self.config = config or EnvConfig()
        self.hand, self.obj, self.resets = hand, obj, resets
        self.scene = tabletop_scene(hand, obj, resets.scale, self.config.physics_options())
        sc, m = self.scene, self.scene.model
        g = resets.grasps
        place = tabletop_placement(hand, obj, g, resets.scale)
        qpos = sc.initial_qpos(g.pregrasp_q, place.obj_pos, place.obj_quat, root_pos=place.mocap_pos[:, 0],
                               root_quat=place.mocap_quat[:, 0])
        self._mx = mjx.put_model(m, impl="jax")
        self._data0 = mjx.make_data(m, impl="jax")
        f32 = lambda a: jnp.asarray(a, jnp.float32)  # noqa: E731
        self._qpos0 = f32(qpos)
        self._mocap_pos0 = f32(place.mocap_pos[:, 0])
        self._mocap_quat0 = f32(place.mocap_quat[:, 0])
        self._pregrasp = f32(g.pregrasp_q)
        self._grasp_q = f32(np.clip(g.grasp_q, hand.safe_lower, hand.safe_upper))
        self._rest_z = f32(place.obj_pos[:, 2])
        # Actions move the free joints; each joint's target is ratio x its leader's + offset.
        E, offset = hand.free_joint_map()
        self._free_np = np.asarray(hand.free_joints, np.int32)
        src = np.argmax(np.abs(E), axis=1)  # held joints (zero rows): any column, ratio 0
        self._coupling = (src, E[np.arange(hand.dof), src], offset)
        self._free = jnp.asarray(self._free_np)
        self._lo, self._hi = f32(hand.safe_lower[self._free_np]), f32(hand.safe_upper[self._free_np])
        self._qadr = jnp.asarray(sc.hand_qpos_adr)
        self._dadr = jnp.asarray(sc.hand_dof_adr)
        self._act = jnp.asarray(sc.actuator_ids)
        self._root = int(sc.hand_bodies[0])
        self._obj_body = int(sc.object_body)
        self._obj_qadr = int(sc.object_qpos_adr)
        self._root_qadr = int(sc.root_qpos_adr)
        palm = hand.config.palm_frame
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, np.asarray(palm.quat, float))
        self._palm_pos, self._palm_rot = f32(palm.pos), f32(rot.reshape(3, 3))
        # Finger of each geom (-1: not a finger collider); object geoms flagged.
        finger_of = -np.ones(m.ngeom, np.int32)
        fingers = [f for f in hand.contact_groups() if f != "palm"]
        for k, f in enumerate(fingers):
            bodies = {mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, b) for b in hand.contact_groups()[f]}
            for gid in sc.hand_collider_geoms:
                if int(m.geom_bodyid[gid]) in bodies:
                    finger_of[gid] = k
        is_obj = np.zeros(m.ngeom, bool)
        is_obj[sc.object_geoms] = True
        self._finger_of, self._is_obj = jnp.asarray(finger_of), jnp.asarray(is_obj)
        self._n_fingers = max(len(fingers), 1)
        self._dof = int(hand.dof)
        self._dt = 1.0 / self.config.control_hz
        self.worlds = worlds
        n_w = 1 if worlds is None else worlds.n_worlds
        self._fields = {k: jnp.asarray(v).reshape((n_w,) + getattr(self._mx, k).shape)
                        for k, v in world_fields(sc, worlds).items()}
        self._table_z = f32(np.zeros(1) if worlds is None else worlds.table_height)
        self._tactile = self.config.tactile
        if self._tactile is not None:
            self._pads = model_pads(m, sensor_specs(hand))
            self.tactile_arrays = object_arrays(obj, resets.scale)

    # -- the interface ----------------------------------------------------------------------

    @property
    def observation_size(self) -> int:
        # q, qd, previous action (n + 1), object pose, wrist, prior (n), tactile (S)
        return 2 * self._dof + 2 * self.n_actuated + 1 + 3 + 6 + 1 + self.n_tactile

    @property
    def action_size(self) -> int:
        return self.n_actuated + 1

    @property
    def n_actuated(self) -> int:
        """Joints the actions move (the hand's free joints)."""
        return int(self._free_np.shape[0])

    @property
    def free_joints(self) -> np.ndarray:
        """(n,) indices of the actuated joints in the hand's joint vector."""
        return self._free_np

    @property
    def n_tactile(self) -> int:
        """Tactile pads in the observation (0 without ``EnvConfig.tactile``)."""
        return 0 if self._tactile is None else int(self._pads.body.shape[0])

    @property
    def backend(self) -> str:
        return "mjx"

    @property
    def dt(self) -> float:
        """Seconds per control step."""
        return self._dt

    @property
    def n_grasps(self) -> int:
        return int(self._qpos0.shape[0])

    @property
    def n_worlds(self) -> int:
        """Distinct physics worlds resets draw from (1: nominal)."""
        return int(self._table_z.shape[0])

    @property
    def palm_offset(self) -> tuple[np.ndarray, np.ndarray]:
        """The palm frame in the hand root's frame: position (3,) and rotation (3, 3)."""
        return np.asarray(self._palm_pos), np.asarray(self._palm_rot)

    @property
    def grasp_targets(self) -> np.ndarray:
        """(G, dof) the reset set's grasp joint targets, clipped to the safe range (the prior)."""
        return np.asarray(self._grasp_q)

    def expand_targets(self, free_targets, xp=jnp):
        """Every joint's target from the actuated joints': couplings and held joints applied, in the safe range.

        Args:
          free_targets: (..., n) targets of :attr:`free_joints`.
          xp: the array module (``jax.numpy``, traceable, or ``numpy``).

        Returns:
          (..., dof) targets (the actuated joints' unchanged when inside the safe range).
        """
        src, ratio, offset = self._coupling
        q = ratio * xp.asarray(free_targets)[..., src] + offset
        return xp.clip(q, self.hand.safe_lower, self.hand.safe_upper)

    def tactile(self, d) -> jax.Array:
        """(S,) per-pad tactile force (N) of a physics state: the tactile module's reading of the object.

        Args:
          d: the ``mjx.Data`` (kinematics current).

        Returns:
          Forces in ``hand.yaml``'s ``tactile_sensors`` order.

        Raises:
          ConfigError: the environment was built without ``EnvConfig.tactile``.
        """
        if self._tactile is None:
            raise ConfigError("rl: this environment observes no tactile readings; set env.tactile in the config")
        b = self._obj_body
        return read_pads(self._pads, d.xpos, d.xquat, d.xpos[b], d.xquat[b], self.tactile_arrays, self._tactile).force

    def model(self, world: jax.Array):
        """The MJX model of one world (the nominal model when there are no drawn worlds)."""
        if not self._fields:
            return self._mx
        return self._mx.tree_replace({k: v[world] for k, v in self._fields.items()})

    def _start(self, i, w) -> jax.Array:
        """The wrist (mocap) start of grasp ``i`` in world ``w`` (the table top moves it)."""
        return self._mocap_pos0[i] + jnp.array([0.0, 0.0, 1.0]) * self._table_z[w]

    def reset(self, rng: jax.Array) -> State:
        """A new episode from a uniformly drawn grasp of the reset set.

        Args:
          rng: a PRNG key.

        Returns:
          The first :class:`brax.envs.base.State` (``info['grasp']`` is the grasp's row,
          ``info['world']`` the drawn world's).
        """
        from mujoco import mjx

        rng, key = jax.random.split(rng)
        i = jax.random.randint(key, (), 0, self.n_grasps)
        return self._reset_at(rng, i, mjx)

    def reset_to(self, rng: jax.Array, grasp: jax.Array) -> State:
        """:meth:`reset` from a given grasp row (rollouts walk the reset set in order).

        Args:
          rng: a PRNG key.
          grasp: the row of the reset set.

        Returns:
          The first state.
        """
        from mujoco import mjx

        return self._reset_at(rng, jnp.asarray(grasp, jnp.int32), mjx)

    def _reset_at(self, rng, i, mjx) -> State:
        rng, key = jax.random.split(rng)
        w = jax.random.randint(key, (), 0, self.n_worlds)
        target = self._pregrasp[i]
        dz = self._table_z[w]
        qpos = self._qpos0[i].at[self._obj_qadr + 2].add(dz).at[self._root_qadr + 2].add(dz)
        d = self._data0.replace(qpos=qpos, ctrl=self._data0.ctrl.at[self._act].set(target),
                                mocap_pos=self._data0.mocap_pos.at[self.scene.mocap_id].set(self._start(i, w)),
                                mocap_quat=self._data0.mocap_quat.at[self.scene.mocap_id].set(self._mocap_quat0[i]))
        d = mjx.forward(self.model(w), d)
        zero = jnp.zeros(())
        info = {"rng": rng, "grasp": i, "world": w, "hold": jnp.zeros((), jnp.int32), "succeeded": zero,
                "palm_dist0": self._palm_distance(d)}
        metrics = {"contact_per_step": zero, "prior_per_step": zero, "height_per_step": zero,
                   "limit_per_step": zero, "success": zero, "ejected": zero}
        return State(d, self._obs(d, i, jnp.zeros(self.action_size), w), zero, zero, metrics, info)

    def step(self, state: State, action: jax.Array) -> State:
        """One control step: targets moved by the action, the physics of one control period.

        Args:
          state: the current state.
          action: (n + 1,) in [-1, 1] (clipped): target deltas of the n actuated joints in
            units of ``joint_delta``, then the wrist height rate in units of ``lift_speed``.

        Returns:
          The next state (``done`` = ejected or non-finite physics).
        """
        from mujoco import mjx

        c, info = self.config, dict(state.info)
        d = state.pipeline_state
        i, w = info["grasp"], info["world"]
        # Episode variables live in the physics state (targets = ctrl, wrist = mocap height), and
        # the counters restart where its clock does: brax's auto-reset swaps the first physics
        # state and observation back in, not ``info``.
        fresh = d.time <= 0.0
        a = jnp.clip(action, -1.0, 1.0)
        n = self.n_actuated
        raw = d.ctrl[self._act][self._free] + a[:n] * c.joint_delta
        free_target = jnp.clip(raw, self._lo, self._hi)
        abuse = jnp.sum(jnp.abs(raw - free_target))
        target = self.expand_targets(free_target)
        start = self._start(i, w)
        lift = d.mocap_pos[self.scene.mocap_id, 2] - start[2]
        lift = jnp.clip(lift + a[n] * c.lift_speed * self._dt, 0.0, c.max_lift)
        mocap = start + jnp.array([0.0, 0.0, 1.0]) * lift
        d = d.replace(ctrl=d.ctrl.at[self._act].set(target), mocap_pos=d.mocap_pos.at[self.scene.mocap_id].set(mocap))
        mx = self.model(w)
        d = jax.lax.fori_loop(0, c.substeps, lambda _, x: mjx.step(mx, x), d)

        touching = self._fingers_touching(d)
        rise = d.qpos[self._obj_qadr + 2] - self._rest_z[i] - self._table_z[w]
        succeeded = jnp.where(fresh, 0.0, info["succeeded"])
        at_target, hold, newly, ejected = task_step(c, rise, self._palm_distance(d) - info["palm_dist0"],
                                                    jnp.where(fresh, 0, info["hold"]), succeeded)
        finite = jnp.all(jnp.isfinite(d.qpos)) & jnp.all(jnp.isfinite(d.qvel))
        prior = jnp.mean(jnp.abs(self._grasp_q[i][self._free] - free_target))
        reward = (c.w_contact * touching - c.w_prior * prior + c.w_lift * jnp.clip(rise / c.target_height, 0.0, 1.0)
                  + c.w_hold * at_target + c.w_success * newly - c.w_eject * ejected - c.w_limit * abuse)
        reward = jnp.where(finite, reward, -c.w_eject)
        done = (ejected | ~finite).astype(jnp.float32)
        info.update(hold=hold, succeeded=jnp.maximum(succeeded, newly.astype(jnp.float32)))
        obs = jnp.where(finite, self._obs(d, i, a, w), 0.0)
        metrics = {"contact_per_step": touching, "prior_per_step": prior, "height_per_step": rise,
                   "limit_per_step": abuse, "success": newly.astype(jnp.float32),
                   "ejected": ejected.astype(jnp.float32)}
        return state.replace(pipeline_state=d, obs=obs, reward=reward.astype(jnp.float32), done=done,
                             metrics=metrics, info=info)

    # -- pieces -----------------------------------------------------------------------------

    def _palm(self, d):
        r = d.xmat[self._root]
        return d.xpos[self._root] + r @ self._palm_pos, r @ self._palm_rot

    def _palm_distance(self, d) -> jax.Array:
        p, _ = self._palm(d)
        return jnp.linalg.norm(d.xpos[self._obj_body] - p)

    def _fingers_touching(self, d) -> jax.Array:
        """Fraction of fingers with a collider within ``contact_margin`` of the object."""
        con = d._impl.contact  # MJX-JAX's contact rows: one per candidate of each explicit pair
        g1, g2 = con.geom[:, 0], con.geom[:, 1]
        finger = jnp.where(self._is_obj[g2], self._finger_of[g1], self._finger_of[g2])
        hit = (con.dist < self.config.contact_margin) & (self._is_obj[g1] | self._is_obj[g2]) & (finger >= 0)
        per_finger = jnp.zeros(self._n_fingers).at[jnp.where(hit, finger, 0)].max(hit.astype(jnp.float32))
        return jnp.mean(per_finger)

    def _obs(self, d, i, prev_action, w) -> jax.Array:
        p, r = self._palm(d)
        lift = d.mocap_pos[self.scene.mocap_id, 2] - self._start(i, w)[2]
        prior = (self._grasp_q[i] - d.ctrl[self._act])[self._free]
        tactile = None if self._tactile is None else self.tactile(d)
        return observation(d.qpos[self._qadr], d.qvel[self._dadr], prev_action, p, r, d.xpos[self._obj_body],
                           d.xmat[self._obj_body], lift, prior, tactile)
