"""Closed-loop grasp-and-lift (dexfactory.rl): the MJX environment, a tiny brax PPO run, rollout episodes.

The environment and the run use the CPU config shipped with the stage (``rl/configs/tiny-cpu.yaml``)
on the bundled example grasps written as a job (tests/example_job.py), Allegro on the tennis ball.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("brax")
# The environment and PPO tests compile MJX and brax for minutes on 2 cores: `-m rl` runs them
# (not in the default run, which keeps CI near its time goal); the config test always runs.

import jax  # noqa: E402
import jax.numpy as jnp  # noqa: E402

from example_job import write_example_job  # noqa: E402

TINY = Path(__file__).parents[1] / "dexfactory" / "rl" / "configs" / "tiny-cpu.yaml"


@pytest.fixture(scope="module")
def job(tmp_path_factory):
    return write_example_job(tmp_path_factory.mktemp("rl") / "job")


@pytest.fixture(scope="module")
def tiny():
    from dexfactory.rl.config import RLConfig

    return RLConfig.from_yaml(TINY)


@pytest.fixture(scope="module")
def env(job, tiny):
    from dexfactory.rl.train import build_env

    return build_env("allegro", None, tiny, job)


@pytest.fixture(scope="module")
def trained(job, tiny, tmp_path_factory):
    from dexfactory.rl.train import train

    out = tmp_path_factory.mktemp("rl-run") / "run"
    summary = train(out, hand="allegro", types=None, config=tiny, grasps=job)
    return out, summary


@pytest.mark.mjx
@pytest.mark.rl
def test_env_reset_step_shapes_jit_vmap_and_determinism(env):
    reset, step = jax.jit(jax.vmap(env.reset)), jax.jit(jax.vmap(env.step))
    keys = jax.random.split(jax.random.PRNGKey(0), 4)
    s0 = reset(keys)
    assert s0.obs.shape == (4, env.observation_size) and env.action_size == env.hand.dof + 1
    assert np.isfinite(np.asarray(s0.obs)).all()
    actions = jax.random.uniform(jax.random.PRNGKey(1), (4, env.action_size), minval=-1.0, maxval=1.0)
    a, b = step(s0, actions), step(reset(keys), actions)
    np.testing.assert_array_equal(np.asarray(a.obs), np.asarray(b.obs))  # same keys and actions, same bits
    np.testing.assert_array_equal(np.asarray(a.reward), np.asarray(b.reward))
    assert a.obs.shape == s0.obs.shape and a.reward.shape == (4,) and a.done.shape == (4,)
    assert set(a.metrics) == {"contact_per_step", "prior_per_step", "height_per_step", "limit_per_step", "success",
                              "ejected"}
    # Actions far past [-1, 1] move each target by joint_delta at most, never past the safe range,
    # and what they asked past it is the limit penalty's measure.
    ids = env.scene.actuator_ids
    up = jnp.asarray(env.hand.safe_upper, jnp.float32)
    at_top = s0.replace(pipeline_state=s0.pipeline_state.replace(ctrl=s0.pipeline_state.ctrl.at[:, ids].set(up)))
    push = step(at_top, jnp.full((4, env.action_size), 50.0))
    top = np.broadcast_to(env.hand.safe_upper, (4, env.hand.dof))
    np.testing.assert_allclose(np.asarray(push.pipeline_state.ctrl)[:, ids], top, atol=1e-6)
    asked = env.hand.dof * env.config.joint_delta
    np.testing.assert_allclose(np.asarray(push.metrics["limit_per_step"]), asked, rtol=1e-5)


@pytest.mark.mjx
@pytest.mark.rl
def test_reset_starts_at_a_stored_pregrasp(env):
    s = jax.jit(env.reset_to)(jax.random.PRNGKey(0), jnp.int32(1))
    q = np.asarray(s.pipeline_state.qpos)[env.scene.hand_qpos_adr]
    np.testing.assert_allclose(q, env.resets.grasps.pregrasp_q[1], atol=1e-6)
    np.testing.assert_allclose(np.asarray(s.pipeline_state.ctrl)[env.scene.actuator_ids],
                               env.resets.grasps.pregrasp_q[1], atol=1e-6)


@pytest.mark.mjx
@pytest.mark.rl
def test_tiny_ppo_run_return_rises_and_checkpoints(trained, tiny):
    from dexfactory.rl.train import METRICS_FILE, latest_checkpoint, train

    out, summary = trained
    lines = [json.loads(ln) for ln in (out / METRICS_FILE).read_text().splitlines()]
    assert [ln["step"] for ln in lines] == sorted({ln["step"] for ln in lines})  # increasing, none twice
    assert lines[-1]["step"] == tiny.ppo.num_timesteps == summary.steps
    assert lines[-1]["sum_reward"] > lines[0]["sum_reward"], [ln["sum_reward"] for ln in lines]
    step, _ = latest_checkpoint(out)
    assert step == tiny.ppo.num_timesteps
    again = train(out, hand="allegro", types=None, config=tiny)  # finished: nothing trains, nothing is added
    assert again.resumed_from == step and again.metrics == []


@pytest.mark.mjx
@pytest.mark.rl
def test_rollout_episodes_pass_the_schema_check(trained, tmp_path):
    from dexfactory.data.episodes import check_episode_dirs, read_metadata
    from dexfactory.rl.rollout import rollout

    out, _ = trained
    s = rollout(out, 2, tmp_path / "episodes")
    assert len(s.written) == 2
    problems = check_episode_dirs([tmp_path / "episodes"])
    assert not any(problems.values()), problems
    meta = read_metadata(s.written[0])
    assert meta["source"] == "sim" and meta["policy_id"] == s.policy_id and meta["operator_id"] == "policy"


def test_bad_config_names_the_field(tmp_path):
    from dexfactory.errors import ConfigError
    from dexfactory.rl.config import RLConfig

    bad = tmp_path / "bad.yaml"
    bad.write_text("env:\n  physics: {timestep: 0.004}\n")  # 12.5 physics steps per 50 ms action
    with pytest.raises(ConfigError, match="bad.yaml: field 'env'.*control_hz"):
        RLConfig.from_yaml(bad)
    bad.write_text("env:\n  physics: {frictoin: 0.5}\n")
    with pytest.raises(ConfigError, match="frictoin"):
        RLConfig.from_yaml(bad)
    bad.write_text("ppo:\n  num_envs: 3\n  batch_size: 8\n  num_minibatches: 4\n")
    with pytest.raises(ConfigError, match="ppo.*multiple of num_envs"):
        RLConfig.from_yaml(bad)
