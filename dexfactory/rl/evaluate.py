"""A trained policy's lift-and-hold success per grasp type, in sim and on the real module's stand-in.

Every episode starts from one grasp of the run's reset set (``n`` per grasp type, the type's
grasps in order, then around again) and runs the deterministic policy for ``env.episode_steps``
control steps twice:

- **sim**: the MJX environment the policy was trained in, each episode in a world drawn from a
  randomisation preset (the run's, or ``randomization``; seeded by ``seed``);
- **stand-in**: the real module's simulated station (:class:`dexfactory.real.sim.SimRig` under a
  reality profile, CPU MuJoCo) driven only as a real station would be, the way the transfer
  evaluation drives it (``mix/transfer.py``): joint targets through the safety layer
  (:class:`dexfactory.real.safety.SafeHand`, which clamps them to the station's safe range and
  velocity limit), joint positions and velocities from the driver's readings (with the
  profile's encoder noise and command latency), the wrist moved by the arm
  (``SimRig.set_root_pose``). The object's pose comes from the rig, noise-free: a real station
  needs an object tracker for this policy; so are the pads' tactile forces where the policy
  observes them (the environment's reading, on the rig's simulation). The rig's physics is the
  validation protocol's at the environment's time step, with the reality profile's friction,
  gains, damping and mass.

Success on either side is the environment's (:func:`dexfactory.rl.grasp_lift.task_step`): the
object held ``target_height`` above where it rested for ``hold_steps`` control steps in a row,
before it left the palm. Each episode is one trial row in the transfer evaluation's format
(``trials.jsonl``, kind ``policy``: ``sim_success`` and ``real_success`` of the same grasp), so the
mixing layer reads the directory like a transfer directory (``dexfactory gaps DIR``), and the
per-type rows are :func:`dexfactory.mix.gaps.compute_gaps`'s (``evaluate.json``, ``evaluate.md``).
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dexfactory.errors import ConfigError, SimulationError
from dexfactory.rl.config import RLConfig
from dexfactory.rl.rollout import load_policy, resolve_checkpoint
from dexfactory.rl.train import load_run

EVALUATE_JSON = "evaluate.json"
EVALUATE_MD = "evaluate.md"
TRIALS = "trials.jsonl"  # the transfer evaluation's trial file name (mix/transfer.py)


@dataclass
class EvaluateSummary:
    out: Path
    trials: list[dict]  # one row per episode
    rows: list  # dexfactory.mix.gaps.GapRow per (hand, type) and category
    policy_id: str


def episode_plan(grasp_type: np.ndarray, n: int) -> list[int]:
    """Reset-set rows of the episodes: ``n`` per grasp type, each type's rows in order, then around again.

    Args:
      grasp_type: (G,) Feix id of each reset-set row.
      n: episodes per type.

    Returns:
      E = n x types row indices, grouped by type (ascending id).
    """
    plan = []
    for t in sorted(set(np.asarray(grasp_type, int).tolist())):
        rows = np.flatnonzero(np.asarray(grasp_type) == t)
        plan += [int(rows[k % len(rows)]) for k in range(n)]
    return plan


def sim_episodes(env, policy, plan: list[int], seed: int) -> list[dict]:
    """The episodes of ``plan`` in the MJX environment, batched (one world each, drawn by the reset).

    Args:
      env: the run's :class:`~dexfactory.rl.grasp_lift.GraspLiftEnv` (its worlds drawn from the preset).
      policy: ``policy(obs, key) -> (action, extras)`` (deterministic).
      plan: reset-set rows (:func:`episode_plan`).
      seed: PRNG seed of the resets (the world each episode draws).

    Returns:
      Per episode ``{"success", "ejected", "max_rise", "world"}``.
    """
    import jax
    import jax.numpy as jnp

    reset = jax.jit(jax.vmap(env.reset_to))
    step = jax.jit(jax.vmap(env.step))
    keys = jax.random.split(jax.random.PRNGKey(seed), len(plan))
    state = reset(keys, jnp.asarray(plan, jnp.int32))
    e = len(plan)
    success, ended = np.zeros(e, bool), np.zeros(e, bool)
    rise = np.full(e, -np.inf)
    key = jax.random.PRNGKey(seed + 1)
    for _ in range(env.config.episode_steps):
        key, sub = jax.random.split(key)
        action, _ = policy(state.obs, sub)
        state = step(state, action)
        live = ~ended
        success |= live & (np.asarray(state.metrics["success"]) > 0)
        rise = np.where(live, np.maximum(rise, np.asarray(state.metrics["height_per_step"])), rise)
        ended |= np.asarray(state.done) > 0
    worlds = np.asarray(state.info["world"])
    return [{"success": bool(success[i]), "ejected": bool(ended[i]), "max_rise": float(rise[i]),
             "world": int(worlds[i])} for i in range(e)]


class StandIn:
    """The run's task on the real module's stand-in: one rig at the reset set's object and scale."""

    def __init__(self, env, hardware: str | None = None, reality: str = "default"):
        from dexfactory.real.profiles import load_hardware, load_reality, station_hardware
        from dexfactory.real.sim import SimRig
        from dexfactory.validate.lift import tabletop_placement

        self.env, self.config = env, env.config
        self.profile = load_hardware(hardware or station_hardware(env.hand.name))
        if self.profile.hand != env.hand.name:
            raise ConfigError(f"hardware profile {self.profile.name!r} drives {self.profile.hand!r}, the policy "
                              f"{env.hand.name!r}; pass --hardware with a profile for {env.hand.name!r}")
        self.reality = load_reality(reality)
        self.rig = SimRig(env.hand, env.obj, self.profile, self.reality, scale=env.resets.scale, cameras=False,
                          tactile=False, table=True, timestep=self.config.physics_options().timestep)
        self.place = tabletop_placement(env.hand, env.obj, env.resets.grasps, env.resets.scale)
        self._root = self.rig.model.body(env.hand.config.root_body).id
        self._tactile = None
        if env.n_tactile:
            self._tactile = self._tactile_reader()

    def _tactile_reader(self):
        """The environment's tactile reading (:func:`~dexfactory.tactile.mujoco_io.read_pads`) on the rig's model."""
        import jax

        from dexfactory.tactile.mujoco_io import model_pads, read_pads, sensor_specs

        pads = model_pads(self.rig.model, sensor_specs(self.env.hand))
        arrays, config = self.env.tactile_arrays, self.config.tactile
        return jax.jit(lambda xpos, xquat, op, oq: read_pads(pads, xpos, xquat, op, oq, arrays, config).force)

    @property
    def name(self) -> str:
        return f"sim:{self.profile.name}"

    def _palm(self):
        d = self.rig.data
        r = d.xmat[self._root].reshape(3, 3)
        off_pos, off_rot = self.env.palm_offset
        return d.xpos[self._root] + r @ off_pos, r @ off_rot

    def reset(self, g: int) -> np.ndarray:
        """Start an episode from reset-set row ``g``: the hand at its pregrasp over the resting object.

        Args:
          g: the reset-set row.

        Returns:
          The first observation (the environment's layout, :func:`~dexfactory.rl.grasp_lift.observation`).
        """
        from dexfactory.real.safety import SafeHand

        env, rig, p = self.env, self.rig, self.place
        pregrasp = env.resets.grasps.pregrasp_q[g]
        self._g, self._quat = g, p.mocap_quat[g, 0]
        rig.reset(q0=pregrasp, wrist_pos=p.mocap_pos[g, 0], wrist_quat=self._quat)
        rig.place_object(p.obj_pos[g], p.obj_quat[g])
        self._start = rig.data.mocap_pos[rig.scene.mocap_id].copy()  # where the workspace clamp put it
        self._safe = SafeHand(rig.driver, rig.limits, env.dt)
        self._safe.start_episode()
        self._target = np.asarray(pregrasp, float).copy()  # the environment's reset targets
        self._q, self._qd = rig.data.qpos[rig.scene.hand_qpos_adr].copy(), np.zeros(env.hand.dof)
        self._prev = np.zeros(env.action_size)
        self._palm0 = np.linalg.norm(rig.object_pos() - self._palm()[0])
        self._rest_z = rig.object_pos()[2]
        self._lift, self._hold, self._k = 0.0, 0, 0
        return self.observe()

    def observe(self) -> np.ndarray:
        """The observation now: joint readings, the previous action, object pose (palm frame), wrist, prior
        (and the pads' tactile forces, read from the rig's simulation, where the environment observes them)."""
        from dexfactory.rl.grasp_lift import observation

        rig, free = self.rig, self.env.free_joints
        palm_pos, palm_rot = self._palm()
        b = rig.scene.object_body
        obj_rot = rig.data.xmat[b].reshape(3, 3)
        tactile = None
        if self._tactile is not None:
            tactile = self._tactile(rig.data.xpos, rig.data.xquat, rig.data.xpos[b], rig.data.xquat[b])
        return np.asarray(observation(self._q, self._qd, self._prev, palm_pos, palm_rot, rig.object_pos(), obj_rot,
                                      self._lift, (self.env.grasp_targets[self._g] - self._target)[free], tactile))

    def step(self, action: np.ndarray, succeeded: float) -> dict:
        """One control step: targets through the safety layer, the wrist by the arm, one control period.

        Args:
          action: (n + 1,) the policy's action (clipped to [-1, 1]; n actuated joints).
          succeeded: 1 if this episode already succeeded.

        Returns:
          ``{"obs", "rise", "newly", "ejected", "diverged"}``.
        """
        import jax.numpy as jnp

        from dexfactory.rl.grasp_lift import task_step

        env, c, rig = self.env, self.config, self.rig
        free, n = env.free_joints, env.n_actuated
        a = np.clip(np.asarray(action, float), -1.0, 1.0)
        lo, hi = env.hand.safe_lower[free], env.hand.safe_upper[free]
        moved = np.clip(self._target[free] + a[:n] * c.joint_delta, lo, hi)
        self._target = self._safe.send_targets(env.expand_targets(moved, np))
        self._lift = float(np.clip(self._lift + a[n] * c.lift_speed * env.dt, 0.0, c.max_lift))
        rig.set_root_pose(self._start + np.array([0.0, 0.0, self._lift]), self._quat)
        self._k += 1
        try:
            rig.advance_to(self._k * env.dt)
        except SimulationError:
            return {"obs": None, "rise": float("nan"), "newly": False, "ejected": False, "diverged": True}
        states = self._safe.read_joint_states()
        if states:
            self._q, self._qd = states[-1].position, states[-1].velocity
        self._prev = a
        rise = float(rig.object_pos()[2] - self._rest_z)
        gain = float(np.linalg.norm(rig.object_pos() - self._palm()[0]) - self._palm0)
        _, hold, newly, out = task_step(c, jnp.float32(rise), jnp.float32(gain), jnp.int32(self._hold), succeeded)
        self._hold = int(hold)
        return {"obs": self.observe(), "rise": rise, "newly": bool(newly), "ejected": bool(out), "diverged": False}

    def episode(self, policy, g: int) -> dict:
        """One episode of the deterministic policy from reset-set row ``g``.

        Args:
          policy: ``policy(obs, key) -> (action, extras)`` on a batch of one observation.
          g: the reset-set row.

        Returns:
          ``{"success", "ejected", "max_rise", "diverged", "clamped"}`` (clamped: commands the
          safety layer changed).
        """
        import jax

        obs = self.reset(g)
        key = jax.random.PRNGKey(0)
        succeeded, max_rise = 0.0, -np.inf
        r = {"ejected": False, "diverged": False}
        for _ in range(self.config.episode_steps):
            action, _ = policy(obs[None], key)
            r = self.step(np.asarray(action[0]), succeeded)
            if r["diverged"]:
                break
            max_rise = max(max_rise, r["rise"])
            succeeded = max(succeeded, float(r["newly"]))
            if r["ejected"]:
                break
            obs = r["obs"]
        return {"success": succeeded > 0, "ejected": r["ejected"], "max_rise": float(max_rise),
                "diverged": r["diverged"], "clamped": int(self._safe.n_clamped)}

    def close(self):
        self.rig.close()


def evaluate(ckpt: str | Path, n: int, out: str | Path, *, seed: int = 0, randomization: str | None = None,
             hardware: str | None = None, reality: str = "default", progress=None) -> EvaluateSummary:
    """Lift-and-hold success per grasp type of a trained policy, in sim and on the stand-in.

    Args:
      ckpt: a run directory (its newest checkpoint) or a ``checkpoints/<step>`` folder.
      n: episodes per grasp type (on each side).
      out: the output directory (``trials.jsonl``, ``evaluate.json``, ``evaluate.md``; replaced).
      seed: seed of the sim worlds' draw and of the resets.
      randomization: preset of the sim worlds (default the run's ``env.randomization``).
      hardware: the stand-in's hardware profile (default the shipped sim profile of the run's hand).
      reality: the stand-in's reality profile (name in ``real_finetune/reality/`` or a path).
      progress: optional callable ``progress(done, total, phase)`` (phase ``sim`` or ``stand-in``).

    Returns:
      An :class:`EvaluateSummary`.
    """
    import jax

    from dexfactory.mix.gaps import compute_gaps
    from dexfactory.rl.brax_compat import ensure_device_put_replicated
    from dexfactory.rl.train import build_env
    from dexfactory.taxonomy import grasp_type as feix

    if n < 1:
        raise ConfigError(f"rl evaluate: --n {n}; pass at least 1 episode per grasp type")
    ensure_device_put_replicated()
    run, step, path = resolve_checkpoint(ckpt)
    doc = load_run(run)
    config = RLConfig.model_validate(doc["config"])
    preset = randomization or config.env.randomization
    env = build_env(doc["hand"], doc["types"], config, doc["grasps"], randomization=preset, seed=seed)
    policy = jax.jit(load_policy(path, config, env.observation_size, env.action_size))
    policy_id = f"{run.resolve()}@{step}"
    plan = episode_plan(env.resets.grasp_type, n)
    total = 2 * len(plan)
    if progress is not None:
        progress(0, total, "sim")
    sims = sim_episodes(env, policy, plan, seed)
    if progress is not None:
        progress(len(plan), total, "sim")
    station = StandIn(env, hardware, reality)
    trials = []
    try:
        for e, g in enumerate(plan):
            real = station.episode(policy, g)
            t = int(env.resets.grasp_type[g])
            trials.append({
                "trial_id": f"rl-{e:05d}", "kind": "policy", "hand": env.hand.name, "grasp_type": t,
                "grasp_name": feix(t).name, "object_id": env.resets.object_id,
                "object_category": env.resets.object_category, "object_scale": env.resets.scale,
                "sim_success": sims[e]["success"], "sim_soft": float(sims[e]["success"]),
                "real_success": real["success"], "sim_ejected": sims[e]["ejected"], "real_ejected": real["ejected"],
                "sim_max_rise": sims[e]["max_rise"], "real_max_rise": real["max_rise"], "sim_world": sims[e]["world"],
                "diverged": real["diverged"], "clamped_commands": real["clamped"], "station": station.name,
                "reality": station.reality.name, "policy_id": policy_id, "source": env.resets.grasp_ids[g]})
            if progress is not None:
                progress(len(plan) + e + 1, total, "stand-in")
    finally:
        station.close()
    rows = compute_gaps(trials)
    info = {"format": "dexfactory-rl-evaluate", "policy_id": policy_id, "run": str(run.resolve()),
            "checkpoint_step": step, "n_per_type": n, "seed": seed, "randomization": preset,
            "worlds": env.n_worlds, "hardware": station.profile.name, "reality": station.reality.model_dump(),
            "object_id": env.resets.object_id, "object_scale": env.resets.scale, "rows": [r.to_json() for r in rows]}
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    _atomic(out / TRIALS, "".join(json.dumps(t) + "\n" for t in trials))
    _atomic(out / EVALUATE_JSON, json.dumps(info, indent=1))
    _atomic(out / EVALUATE_MD, markdown(rows, info))
    return EvaluateSummary(out, trials, rows, policy_id)


def _pct(x) -> str:
    return "-" if x is None else f"{100 * x:.0f}%"


def markdown(rows, info: dict) -> str:
    """The per-type table: sim success, stand-in success, gap (percentage points), n.

    The gap is the point difference of the two rates; ``flag`` is the mixing layer's
    (``too_few_trials`` below its minimum, where it claims no gap).

    Args:
      rows: :class:`~dexfactory.mix.gaps.GapRow` list.
      info: the ``evaluate.json`` document (policy, profiles, preset).

    Returns:
      Markdown text.
    """
    from dexfactory.mix.gaps import ALL

    md = ["# Policy lift-and-hold success: sim vs stand-in", "",
          f"Policy `{info['policy_id']}`; {info['n_per_type']} episodes per type on each side, "
          f"object {info['object_id']} at scale {info['object_scale']:g}. Sim: MJX, randomisation "
          f"`{info['randomization']}` ({info['worlds']} worlds). Stand-in: `{info['hardware']}`, reality "
          f"`{info['reality']['name']}`.", "",
          "| hand | type | sim success | stand-in success | gap (pp) | n sim/stand-in | flag |",
          "|---|---|---|---|---|---|---|"]
    for r in rows:
        if r.category != ALL:
            continue
        gap = "-" if r.sim_success is None or r.real_success is None else f"{100 * (r.sim_success - r.real_success):+.0f}"
        md.append(f"| {r.hand} | {r.grasp_type} {r.grasp_name} | {_pct(r.sim_success)} | {_pct(r.real_success)} | "
                  f"{gap} | {r.n_sim}/{r.n_real} | {r.flag} |")
    return "\n".join(md) + "\n"


def _atomic(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".partial")
    tmp.write_text(text)
    os.replace(tmp, path)
