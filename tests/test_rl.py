"""Closed-loop grasp-and-lift (dexfactory.rl): the MJX environment, a tiny brax PPO run, rollout episodes.

The environment and the run use the CPU config shipped with the stage (``rl/configs/tiny-cpu.yaml``,
the default randomisation preset) on the bundled example grasps written as a job
(tests/example_job.py), Allegro on the tennis ball; LEAP's environment is built from LEAP's examples,
Shadow's from three stored Shadow grasps (tests/shadow_grasps.yaml).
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
    assert (out / "curve.png").stat().st_size > 0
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


@pytest.mark.mjx
@pytest.mark.rl
def test_worlds_carry_the_preset_physics(env):
    from dexfactory.sim import world_fields

    assert env.n_worlds == env.config.worlds and env.worlds is not None
    mass = np.asarray(env.worlds.object_mass)
    assert mass.std() > 0  # drawn, not nominal
    reset = jax.jit(env.reset_to)
    ob, a = env.scene.object_body, env.scene.object_qpos_adr
    seen = set()
    for k in range(6):
        s = reset(jax.random.PRNGKey(k), jnp.int32(0))
        w = int(s.info["world"])
        seen.add(w)
        # the world's model is the engines' fields for that world
        fields = world_fields(env.scene, env.worlds.take(np.array([w])))
        np.testing.assert_allclose(np.asarray(env.model(w).body_mass)[ob], fields["body_mass"][0, ob], rtol=1e-6)
        np.testing.assert_allclose(np.asarray(env.model(w).pair_friction), fields["pair_friction"][0], rtol=1e-6)
        # the table top moved the object (and the wrist) with it
        z = float(np.asarray(s.pipeline_state.qpos)[a + 2])
        np.testing.assert_allclose(z - float(env._rest_z[0]), env.worlds.table_height[w], atol=1e-6)
    assert len(seen) > 1


def test_preset_none_is_the_nominal_scene(job, tiny):
    from dexfactory.rl.train import build_env

    env = build_env("allegro", None, tiny, job, randomization="none")
    assert env.n_worlds == 1 and env.worlds is None and env.model(0) is env._mx


@pytest.mark.mjx
@pytest.mark.rl
def test_resume_after_a_kill_between_checkpoints(trained, tiny, tmp_path):
    """A kill after the first of two checkpoints leaves checkpoint 1 and metric lines past it;
    the same command resumes from checkpoint 1, drops those lines and ends where the
    uninterrupted run ends. Deterministic: two resumes from the same checkpoint give the same
    parameters and metrics, bit for bit (brax restores the parameters, not the optimiser's
    moments, env states or PRNG stream, so the resumed run is not the uninterrupted one)."""
    import shutil

    from brax.training.agents.ppo import checkpoint as ppo_checkpoint

    from dexfactory.rl.train import CHECKPOINTS, latest_checkpoint, read_metrics, train

    out, _ = trained
    saved = sorted((int(p.name), p.name) for p in (out / CHECKPOINTS).iterdir() if p.name.isdigit())
    assert len(saved) == tiny.ppo.num_checkpoints == 2, saved
    (first, _), (last, last_dir) = saved
    finals = []
    for name in ("a", "b"):
        killed = tmp_path / name
        shutil.copytree(out, killed)
        shutil.rmtree(killed / CHECKPOINTS / last_dir)  # the kill came before the second checkpoint
        s = train(killed, hand="allegro", types=None, config=tiny)
        assert s.resumed_from == first and s.steps == last == tiny.ppo.num_timesteps
        lines = read_metrics(killed)
        assert [ln["step"] for ln in lines] == sorted({ln["step"] for ln in lines})  # none twice
        before = [ln for ln in read_metrics(out) if ln["step"] <= first]
        assert lines[: len(before)] == before and lines[-1]["step"] == last and len(lines) > len(before)
        assert (killed / "curve.png").stat().st_size > 0
        finals.append((ppo_checkpoint.load(str(latest_checkpoint(killed)[1])), lines))
    (pa, la), (pb, lb) = finals
    for x, y in zip(jax.tree_util.tree_leaves(pa), jax.tree_util.tree_leaves(pb), strict=True):
        np.testing.assert_array_equal(np.asarray(x), np.asarray(y))
    drop = lambda ls: [{k: v for k, v in ln.items() if k not in ("time_s", "sps", "walltime")} for ln in ls]  # noqa: E731
    assert drop(la) == drop(lb)


@pytest.mark.mjx
@pytest.mark.rl
def test_stand_in_observation_matches_the_env_at_reset(job, tiny):
    """The stand-in builds the policy's observation from its own readings; at reset (nominal
    world, no encoder noise) it is the environment's, entry for entry, its tactile tail too."""
    from dexfactory.rl.evaluate import StandIn
    from dexfactory.rl.train import build_env

    env = build_env("allegro", None, _with_tactile(tiny), job, randomization="none")
    assert env.n_tactile == 3  # thumb, index, middle pads
    station = StandIn(env, reality="ideal")
    try:
        for g in (0, 2):
            ours = station.reset(g)
            theirs = np.asarray(jax.jit(env.reset_to)(jax.random.PRNGKey(0), jnp.int32(g)).obs)
            np.testing.assert_allclose(ours, theirs, atol=2e-4)
            # the policy's actions move the station's targets as they move the environment's
            r = station.step(np.full(env.action_size, 0.5), 0.0)
            assert not r["diverged"] and r["obs"].shape == theirs.shape
    finally:
        station.close()


@pytest.mark.mjx
@pytest.mark.rl
def test_evaluate_writes_per_type_sim_and_stand_in_rows(trained, tmp_path):
    from dexfactory.mix.gaps import ALL, compute_gaps
    from dexfactory.mix.transfer import read_trials
    from dexfactory.rl.evaluate import EVALUATE_JSON, EVALUATE_MD, evaluate

    out, _ = trained
    s = evaluate(out, 2, tmp_path / "eval", reality="default")
    types = sorted({t["grasp_type"] for t in s.trials})
    assert len(s.trials) == 2 * len(types) and len(types) == 3  # the example job's three types
    per_type = [r for r in s.rows if r.category == ALL]
    assert [r.grasp_type for r in per_type] == types and all(r.n_sim == r.n_real == 2 for r in per_type)
    for r in per_type:
        mine = [t for t in s.trials if t["grasp_type"] == r.grasp_type]
        assert r.sim_success == np.mean([t["sim_success"] for t in mine])
        assert r.real_success == np.mean([t["real_success"] for t in mine])
    # the mixing layer reads the directory as a transfer directory and gets the same rows
    again = compute_gaps(read_trials(tmp_path / "eval"))
    assert [r.to_json() for r in again] == [r.to_json() for r in s.rows]
    doc = json.loads((tmp_path / "eval" / EVALUATE_JSON).read_text())
    assert doc["rows"] == [r.to_json() for r in s.rows] and doc["randomization"] == "default"
    md = (tmp_path / "eval" / EVALUATE_MD).read_text()
    assert sum(ln.startswith("| allegro |") for ln in md.splitlines()) == len(types)
    # the stand-in really ran: the ball never fell through the table, and no world diverged
    assert all(t["real_max_rise"] > -0.01 and not t["diverged"] for t in s.trials)


@pytest.mark.mjx
@pytest.mark.rl
def test_leap_env_resets_and_steps(tmp_path, tiny):
    from dexfactory.rl.train import build_env

    leap_job = write_example_job(tmp_path / "leap-job", hand="leap")
    env = build_env("leap", None, tiny, leap_job)
    assert env.hand.name == "leap" and env.action_size == env.hand.dof + 1
    s0 = jax.jit(env.reset_to)(jax.random.PRNGKey(0), jnp.int32(0))
    q = np.asarray(s0.pipeline_state.qpos)[env.scene.hand_qpos_adr]
    np.testing.assert_allclose(q, env.resets.grasps.pregrasp_q[0], atol=1e-6)
    s1 = jax.jit(env.step)(s0, jnp.zeros(env.action_size))
    assert s1.obs.shape == (env.observation_size,) and np.isfinite(np.asarray(s1.obs)).all()
    assert float(s1.done) == 0.0 and abs(float(s1.metrics["height_per_step"])) < 0.01  # resting, not ejected


def test_curve_png_from_metrics_lines(tmp_path):
    import matplotlib.image

    from dexfactory.rl.train import CURVE_FILE, METRICS_FILE, write_curve

    assert write_curve(tmp_path) is None  # no metrics yet: no curve
    lines = [{"step": 160 * k, "sum_reward": -5.0 + k, "success": 0.1 * k} for k in range(1, 6)]
    (tmp_path / METRICS_FILE).write_text("".join(json.dumps(ln) + "\n" for ln in lines))
    path = write_curve(tmp_path)
    assert path == tmp_path / CURVE_FILE
    img = matplotlib.image.imread(path)
    assert img.ndim == 3 and img.shape[0] > 100 and img.std() > 0  # a drawn image, not a blank one


def test_a_run_from_before_randomised_worlds_reads_as_nominal(tmp_path):
    from dexfactory.rl.config import RLConfig
    from dexfactory.rl.train import RUN_FILE, RUN_FORMAT, load_run

    env = RLConfig().env.model_dump(mode="json")
    env.pop("randomization"), env.pop("worlds")
    (tmp_path / RUN_FILE).write_text(json.dumps({"format": RUN_FORMAT, "hand": "allegro", "types": None,
                                                 "grasps": str(tmp_path), "config": {"env": env}}))
    assert RLConfig.model_validate(load_run(tmp_path)["config"]).env.randomization == "none"
    assert RLConfig().env.randomization == "default"  # new runs train randomised


def test_evaluate_without_a_checkpoint_is_one_clear_error(tmp_path):
    import subprocess
    import sys

    r = subprocess.run([sys.executable, "-c", "from dexfactory.cli import main; main()", "rl", "evaluate", "--ckpt",
                        str(tmp_path), "--n", "1", "--out", str(tmp_path / "eval")], capture_output=True, text=True)
    assert r.returncode == 2, r.stdout + r.stderr
    assert "no complete checkpoint" in r.stdout + r.stderr and not (tmp_path / "eval").exists()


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
    bad.write_text("env:\n  tactile: {widht: 8}\n")  # the tactile observation's grid is a TactileConfig
    with pytest.raises(ConfigError, match="env.tactile.widht"):
        RLConfig.from_yaml(bad)
    good = tmp_path / "good.yaml"
    good.write_text("env:\n  tactile: {width: 8, height: 6, surface_offset: 0.001}\n")
    assert RLConfig.from_yaml(good).env.tactile.width == 8 and RLConfig().env.tactile is None  # off by default


SHADOW_GRASPS = Path(__file__).parent / "shadow_grasps.yaml"
PAD_GRID = {"width": 8, "height": 6, "surface_offset": 0.001}  # the env-sized grid of the tactile observation


def _with_tactile(config):
    from dexfactory.rl.config import RLConfig

    doc = config.model_dump()
    doc["env"]["tactile"] = PAD_GRID
    return RLConfig.model_validate(doc)


@pytest.mark.mjx
@pytest.mark.rl
def test_tactile_observation_reads_touching_tips_and_not_free_ones(job, tiny):
    """The observation's tactile tail is the tactile module's pad force: > 0 for a pad pressed
    into the ball (the grasp's squeeze pose), 0 for a pad far from it (the pregrasp, open hand),
    the same numbers as the CPU renderer's (render_from_mujoco) on the same MuJoCo state."""
    from types import SimpleNamespace

    import mujoco

    from dexfactory.rl.train import build_env
    from dexfactory.tactile.config import TactileConfig
    from dexfactory.tactile.mujoco_io import model_pads, pad_frames, render_from_mujoco, sensor_specs

    env = build_env("allegro", None, _with_tactile(tiny), job, randomization="none")
    n_pads = len(sensor_specs(env.hand))
    assert env.n_tactile == n_pads and env.observation_size == 4 * env.hand.dof + 11 + n_pads
    s = jax.jit(env.reset_to)(jax.random.PRNGKey(0), jnp.int32(0))
    tail = np.asarray(s.obs)[-n_pads:]
    np.testing.assert_allclose(tail, np.asarray(env.tactile(s.pipeline_state)), rtol=1e-5, atol=1e-6)

    m = env.scene.model
    d = mujoco.MjData(m)
    d.qpos[:] = np.asarray(env._qpos0[0])
    radius = env.obj.parts[0].size[0] * env.resets.scale  # the tennis ball: one sphere
    reach = env.config.tactile.surface_offset + 0.003  # past the gel surface and its 3 mm layer nothing is seen
    pads = model_pads(m, sensor_specs(env.hand))
    read = jax.jit(lambda xpos, xquat: env.tactile(SimpleNamespace(xpos=xpos, xquat=xquat)))
    pressed, free = [], []
    for q in (env.resets.grasps.pregrasp_q[0], env.resets.grasps.squeeze_q[0]):
        d.qpos[env.scene.hand_qpos_adr] = q
        mujoco.mj_forward(m, d)
        force = np.asarray(read(d.xpos, d.xquat))
        cpu = render_from_mujoco(m, d, env.hand, env.obj, env.resets.scale, TactileConfig(**PAD_GRID))
        np.testing.assert_allclose(force, cpu.force, rtol=1e-4, atol=1e-6)
        pos, _ = pad_frames(pads, d.xpos, d.xquat)
        gap = np.linalg.norm(pos - d.xpos[env.scene.object_body], axis=1) - radius  # pad centre above the ball
        pressed += list(force[gap < -2e-4])
        free += list(force[gap > reach + 0.002])
    assert pressed and min(pressed) > 0.0, pressed
    assert free and max(free) == 0.0, free


@pytest.mark.mjx
@pytest.mark.rl
def test_shadow_env_acts_on_free_joints_and_resets_from_a_stored_pregrasp(tmp_path, tiny):
    """Shadow: actions on its 18 free joints (+ wrist height), the coupled J1 targets follow J2,
    the held wrist stays at 0, the physics state keeps all 24 joints; reset/step jit and vmap."""
    from dexfactory.rl.train import build_env

    job = write_example_job(tmp_path / "shadow-job", hand="shadow", grasp_file=SHADOW_GRASPS)
    env = build_env("shadow", None, _with_tactile(tiny), job)
    hand = env.hand
    assert hand.dof == 24 and env.n_actuated == len(hand.free_joints) == 18 and env.action_size == 19
    assert env.observation_size == 2 * 24 + 2 * 18 + 11 + 5
    reset, step = jax.jit(jax.vmap(env.reset_to)), jax.jit(jax.vmap(env.step))
    s0 = reset(jax.random.split(jax.random.PRNGKey(0), 2), jnp.array([0, 2], jnp.int32))
    q = np.asarray(s0.pipeline_state.qpos)[:, env.scene.hand_qpos_adr]
    np.testing.assert_allclose(q, env.resets.grasps.pregrasp_q[[0, 2]], atol=1e-6)
    ids = env.scene.actuator_ids
    np.testing.assert_allclose(np.asarray(s0.pipeline_state.ctrl)[:, ids], env.resets.grasps.pregrasp_q[[0, 2]],
                               atol=1e-6)
    s1 = step(s0, jnp.tile(jnp.linspace(-1.0, 1.0, env.action_size), (2, 1)))
    assert np.isfinite(np.asarray(s1.obs)).all() and s1.obs.shape == (2, env.observation_size)
    ctrl = np.asarray(s1.pipeline_state.ctrl)[:, ids]
    name = {n: k for k, n in enumerate(hand.joint_names)}
    for f in ("FF", "MF", "RF", "LF"):
        np.testing.assert_allclose(ctrl[:, name[f"{f}J1"]], ctrl[:, name[f"{f}J2"]], atol=1e-7)
    np.testing.assert_array_equal(ctrl[:, [name["WRJ2"], name["WRJ1"]]], 0.0)
    free = list(hand.free_joints)
    moved = ctrl[:, free] - env.resets.grasps.pregrasp_q[[0, 2]][:, free]
    expect = np.linspace(-1.0, 1.0, env.action_size)[:18] * env.config.joint_delta
    inside = (ctrl[:, free] > hand.safe_lower[free] + 1e-6) & (ctrl[:, free] < hand.safe_upper[free] - 1e-6)
    np.testing.assert_allclose(moved[inside], np.broadcast_to(expect, moved.shape)[inside], atol=1e-5)
    assert inside.sum() > 18  # most targets moved freely, by their own action entry


@pytest.mark.mjx
@pytest.mark.rl
def test_cli_trains_a_tiny_shadow_policy(tmp_path):
    """`dexfactory rl train --hand shadow` on a Shadow job: metric lines, a checkpoint whose
    network acts on Shadow's 18 free joints + the wrist."""
    import subprocess
    import sys

    import yaml

    job = write_example_job(tmp_path / "shadow-job", hand="shadow", grasp_file=SHADOW_GRASPS)
    cfg = yaml.safe_load(TINY.read_text())
    cfg["ppo"].update(num_timesteps=640, num_checkpoints=1)  # 4 PPO updates, one brax iteration
    (tmp_path / "tiny.yaml").write_text(yaml.safe_dump(cfg))
    out = tmp_path / "run"
    r = subprocess.run([sys.executable, "-c", "from dexfactory.cli import main; main()", "rl", "train", "--hand",
                        "shadow", "--grasps", str(job), "--config", str(tmp_path / "tiny.yaml"), "--out", str(out),
                        "--quiet"], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    from dexfactory.rl.train import latest_checkpoint, load_run, read_metrics

    assert load_run(out)["hand"] == "shadow"
    lines = read_metrics(out)
    assert len(lines) >= 2 and lines[-1]["step"] == 640 and all(np.isfinite(ln["sum_reward"]) for ln in lines)
    step, path = latest_checkpoint(out)
    net = json.loads((path / "ppo_network_config.json").read_text())
    assert step == 640 and net["action_size"] == 18 + 1 and net["observation_size"] == 2 * 24 + 2 * 18 + 11
