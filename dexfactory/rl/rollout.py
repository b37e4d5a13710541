"""A trained policy's rollouts as episode HDF5 files (``dexfactory.data.episodes``, source ``sim``).

Each episode starts from one grasp of the run's reset set (in order, then around again), runs
the deterministic policy for ``env.episode_steps`` control steps (or until the object is
ejected) and is written with its joint positions, joint torques (actuator forces) and the
joint targets the policy commanded, 20 Hz. No cameras or tactile maps: the groups are there,
empty, as the schema asks. Metadata name the policy (run directory and checkpoint step).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dexfactory.errors import DataError
from dexfactory.rl.config import RLConfig
from dexfactory.rl.train import latest_checkpoint, load_run

POLICY_OPERATOR = "policy"


@dataclass
class RolloutSummary:
    out: Path
    written: list[Path]
    successes: int
    policy_id: str


def resolve_checkpoint(ckpt: str | Path) -> tuple[Path, int, Path]:
    """The run directory, step and checkpoint folder of ``--ckpt``.

    Args:
      ckpt: a run directory (its newest checkpoint) or one ``checkpoints/<step>`` folder.

    Returns:
      ``(run_dir, step, checkpoint_dir)``.

    Raises:
      DataError: neither, or the run has no complete checkpoint yet.
    """
    ckpt = Path(ckpt)
    if ckpt.name.isdigit() and ckpt.parent.name == "checkpoints":
        if not (ckpt / "ppo_network_config.json").exists():
            raise DataError(f"{ckpt}: not a complete brax PPO checkpoint (no ppo_network_config.json)")
        return ckpt.parent.parent, int(ckpt.name), ckpt
    last = latest_checkpoint(ckpt)
    if last is None:
        raise DataError(f"{ckpt}: no complete checkpoint; pass a run directory of `dexfactory rl train` "
                        "that has trained past its first checkpoint, or a checkpoints/<step> folder")
    return ckpt, last[0], last[1]


def load_policy(path: Path, config: RLConfig, observation_size: int, action_size: int):
    """The deterministic policy of a checkpoint, its network rebuilt from the run's config.

    Not brax's ``ppo.checkpoint.load_policy``: brax 0.14.2 writes ``mean_kernel_init_fn: null``
    into every network config with default initialisers and its loader then fails on it
    (``KeyError: None`` in ``brax.training.checkpoint.load_config``).

    Args:
      path: a ``checkpoints/<step>`` folder.
      config: the run's config (its ``ppo`` network settings).
      observation_size: the environment's.
      action_size: the environment's.

    Returns:
      ``policy(obs, key) -> (action, extras)``.
    """
    from brax.training.acme import running_statistics
    from brax.training.agents.ppo import checkpoint as ppo_checkpoint
    from brax.training.agents.ppo import networks as ppo_networks

    from dexfactory.rl.train import ppo_network_factory

    params = ppo_checkpoint.load(str(Path(path).resolve()))
    normalize = running_statistics.normalize if config.ppo.normalize_observations else (lambda x, _y: x)
    network = ppo_network_factory(config)(observation_size, action_size, preprocess_observations_fn=normalize)
    return ppo_networks.make_inference_fn(network)((params[0], params[1]), deterministic=True)


def rollout(ckpt: str | Path, n: int, out: str | Path, *, seed: int = 0) -> RolloutSummary:
    """Roll out ``n`` episodes of a trained policy and write them under ``out``.

    Args:
      ckpt: a run directory or a ``checkpoints/<step>`` folder.
      n: episodes to write.
      out: the episode directory (existing episode files there are never overwritten).
      seed: PRNG seed of the resets.

    Returns:
      A :class:`RolloutSummary`.
    """
    import jax
    import jax.numpy as jnp

    from dexfactory.data.episodes import EpisodeData, NormBounds, list_episodes, write_episode
    from dexfactory.rl.brax_compat import ensure_device_put_replicated
    from dexfactory.rl.train import build_env
    from dexfactory.taxonomy import grasp_type as feix

    ensure_device_put_replicated()
    run, step, path = resolve_checkpoint(ckpt)
    doc = load_run(run)
    config = RLConfig.model_validate(doc["config"])
    env = build_env(doc["hand"], doc["types"], config, doc["grasps"])
    policy = jax.jit(load_policy(path, config, env.observation_size, env.action_size))
    reset, step_fn = jax.jit(env.reset_to), jax.jit(env.step)
    out = Path(out)
    taken = {p.name for p in list_episodes(out)} if out.exists() else set()
    bounds = NormBounds.from_hand(env.hand)
    sc = env.scene
    policy_id = f"{run.resolve()}@{step}"
    written, successes = [], 0
    key = jax.random.PRNGKey(seed)
    k = 0
    for e in range(n):
        while f"rl-{k:05d}.h5" in taken:
            k += 1
        name = f"rl-{k:05d}.h5"
        k += 1
        g = e % env.n_grasps
        key, k_reset, k_act = jax.random.split(key, 3)
        state = reset(k_reset, jnp.int32(g))
        q, tau, act = [], [], []
        done, success = False, False
        for t in range(config.env.episode_steps):
            k_act, sub = jax.random.split(k_act)
            action, _ = policy(state.obs, sub)
            state = step_fn(state, action)
            d = state.pipeline_state
            q.append(np.asarray(d.qpos)[sc.hand_qpos_adr])
            tau.append(np.asarray(d.actuator_force)[sc.actuator_ids])
            act.append(np.asarray(d.ctrl)[sc.actuator_ids])
            success |= bool(state.metrics["success"] > 0)
            if bool(state.done):
                done = True
                break
        T = len(q)
        meta = {"grasp_type": int(env.resets.grasp_type[g]), "grasp_name": feix(int(env.resets.grasp_type[g])).name,
                "object_id": env.resets.object_id, "object_category": env.resets.object_category,
                "object_scale": env.resets.scale, "success": bool(success), "ejected": bool(done),
                "operator_id": POLICY_OPERATOR, "source": "sim", "practice": False, "policy_id": policy_id,
                "policy": {"run": str(run.resolve()), "checkpoint_step": step, "deterministic": True},
                "episode_seed": [seed, e], "reset_grasp": env.resets.grasp_ids[g], "control_hz": config.env.control_hz}
        data = EpisodeData(timestamps=np.arange(1, T + 1) * env.dt, joint_positions=np.asarray(q),
                           joint_torques=np.asarray(tau), actions=np.asarray(act), metadata=meta)
        written.append(write_episode(out / name, data, bounds))
        successes += int(success)
    return RolloutSummary(out, written, successes, policy_id)
