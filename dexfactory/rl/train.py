"""brax PPO on the grasp-and-lift environment: metrics as JSON lines, brax (Orbax) checkpoints, resume.

A run directory holds ``run.json`` (the config, hand, types, grasp source), ``metrics.jsonl``
(one line per PPO update: the mean return, length and task metrics of the last 100 training
episodes brax saw end, with the absolute env step) and ``checkpoints/<step>/`` (brax's PPO checkpoint:
normaliser, policy and value parameters plus the network config, written by Orbax, which
renames a step's directory into place only when complete), and ``curve.png`` (the learning
curve drawn from ``metrics.jsonl`` at the end of each call, :func:`write_curve`).

Resume: the same command on the same ``--out`` reads the newest complete checkpoint, starts
brax from its parameters (brax restores those, not the optimiser's moments) and trains the
remaining steps; the seed of the continued run is derived from (seed, step), so a run resumed
from one checkpoint is deterministic too. The JSON lines after that checkpoint are dropped
first, so ``metrics.jsonl`` never holds a step twice.
"""

from __future__ import annotations

import functools
import json
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dexfactory.errors import ConfigError, DataError
from dexfactory.rl.config import RLConfig
from dexfactory.yamlconfig import read_json_lines

RUN_FILE = "run.json"
METRICS_FILE = "metrics.jsonl"
CURVE_FILE = "curve.png"
CHECKPOINTS = "checkpoints"
RUN_FORMAT = "dexfactory-rl-run"


@dataclass
class TrainSummary:
    out: Path
    steps: int  # env steps in the run in all
    resumed_from: int  # env step of the checkpoint the call started from (0: fresh)
    seconds: float  # this call, compiles included
    metrics: list[dict]  # the lines this call wrote


def latest_checkpoint(out: str | Path) -> tuple[int, Path] | None:
    """The newest complete brax checkpoint of a run directory.

    Args:
      out: the run directory (or its ``checkpoints`` folder).

    Returns:
      ``(step, path)``, or None when there is none (Orbax's temporary directories are skipped).
    """
    root = Path(out)
    root = root if root.name == CHECKPOINTS else root / CHECKPOINTS
    steps = [(int(p.name), p) for p in root.glob("*") if p.is_dir() and p.name.isdigit()
             and (p / "ppo_network_config.json").exists()]
    return max(steps) if steps else None


def build_env(hand_name: str, types, config: RLConfig, grasps: str | Path, *, randomization: str | None = None,
              seed: int | None = None):
    """The environment of a run: its hand, the validated grasps of ``types`` from ``grasps``, its worlds.

    Args:
      hand_name: the hand (its grasps in the job must be of it).
      types: Feix ids/names (``taxonomy.parse_types`` spec) or None for every type.
      config: the run's config (``env``, ``seed``).
      grasps: a synthesis job directory.
      randomization: preset the worlds are drawn from (default ``config.env.randomization``).
      seed: seed of the draw (default ``config.seed``).

    Returns:
      A :class:`~dexfactory.rl.grasp_lift.GraspLiftEnv`.

    Raises:
      DataError / ConfigError: the job is unreadable, of another hand, or has no grasps that fit;
        the preset is unknown.
    """
    from dexfactory.data import open_grasps
    from dexfactory.rl.grasp_lift import GraspLiftEnv, select_reset_set
    from dexfactory.scene.hands import load_hand
    from dexfactory.scene.objects import get_object

    ids = None if types is None else [t.id for t in _types(types)]
    table = open_grasps(grasps, grasp_type=ids, success=True)
    hands = sorted(set(np.asarray(table["hand"]).astype(str))) if len(table) else []
    if hands and hands != [hand_name]:
        raise DataError(f"{grasps}: grasps of {hands}, not of --hand {hand_name}; pass a job of that hand")
    object_set = str((table.manifest or {}).get("config", {}).get("objects", "household"))
    resets = select_reset_set(table, config.env.object)
    hand = load_hand(hand_name)
    worlds = draw_worlds(randomization or config.env.randomization, config, config.seed if seed is None else seed)
    return GraspLiftEnv(hand, get_object(resets.object_id, set=object_set), resets, config.env, worlds)


def draw_worlds(preset: str, config: RLConfig, seed: int):
    """``config.env.worlds`` worlds drawn from a randomisation preset around the environment's nominal physics.

    Args:
      preset: preset name or YAML path.
      config: the run's config (``env.worlds``, ``env.physics``).
      seed: seed of the draw.

    Returns:
      :class:`~dexfactory.randomize.WorldParams`, or None when the preset randomises nothing
      the environment uses (``none``): the scene's nominal physics, no per-world fields.
    """
    from dexfactory.randomize import draw, load_preset

    p = load_preset(preset)
    if all(getattr(p, k) is None for k in ("friction", "object_mass", "actuator_gain", "joint_damping", "table_height")):
        return None
    physics = config.env.physics_options()
    return draw(p, config.env.worlds, seed, friction=physics.friction[0], object_mass=physics.object_mass)


def _types(spec):
    from dexfactory.taxonomy import parse_types

    return parse_types(spec)


def ppo_network_factory(config: RLConfig):
    """brax's PPO network factory with the run's layer sizes and initial noise.

    Args:
      config: the run's config.

    Returns:
      ``make_ppo_networks`` with those arguments bound.
    """
    from brax.training.agents.ppo import networks as ppo_networks

    p = config.ppo
    return functools.partial(ppo_networks.make_ppo_networks, policy_hidden_layer_sizes=tuple(p.policy_hidden),
                             value_hidden_layer_sizes=tuple(p.value_hidden), init_noise_std=p.init_noise_std)


def _ppo_kwargs(config: RLConfig) -> dict:
    p = config.ppo
    factory = ppo_network_factory(config)
    return dict(num_envs=p.num_envs, episode_length=config.env.episode_steps, unroll_length=p.unroll_length,
                batch_size=p.batch_size, num_minibatches=p.num_minibatches,
                num_updates_per_batch=p.num_updates_per_batch, learning_rate=p.learning_rate,
                entropy_cost=p.entropy_cost, discounting=p.discounting, reward_scaling=p.reward_scaling,
                clipping_epsilon=p.clipping_epsilon, max_grad_norm=p.max_grad_norm,
                normalize_observations=p.normalize_observations, network_factory=factory)


def _run_doc(config: RLConfig, hand: str, types, grasps) -> dict:
    return {"format": RUN_FORMAT, "hand": hand, "types": types, "grasps": str(Path(grasps).resolve()),
            "config": config.model_dump(mode="json")}


def load_run(out: str | Path) -> dict:
    """``run.json`` of a run directory.

    Args:
      out: the run directory.

    Returns:
      The document (``hand``, ``types``, ``grasps``, ``config``; a run written before
      ``env.randomization`` existed reads as ``none``, the nominal physics it trained in).

    Raises:
      DataError: missing or not a dexfactory RL run.
    """
    path = Path(out) / RUN_FILE
    try:
        doc = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise DataError(f"{path}: not readable ({exc}); pass a directory written by `dexfactory rl train`") from exc
    if doc.get("format") != RUN_FORMAT:
        raise DataError(f"{path}: not a dexfactory RL run (format {doc.get('format')!r})")
    env = doc.get("config", {}).get("env")
    if isinstance(env, dict) and "randomization" not in env:
        env["randomization"] = "none"  # written before the environment had randomised worlds: it trained nominal
    return doc


def _trim_metrics(path: Path, step: int) -> None:
    if not path.exists():
        return
    lines = [ln for ln in path.read_text().splitlines() if ln.strip() and json.loads(ln)["step"] <= step]
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text("".join(ln + "\n" for ln in lines))
    tmp.replace(path)


def train(out: str | Path, *, hand: str, types, config: RLConfig, grasps: str | Path | None = None,
          progress=None) -> TrainSummary:
    """Train (or resume) a PPO policy for grasp-and-lift.

    Args:
      out: the run directory (created; an existing run of another config is refused).
      hand: the hand name.
      types: the grasp types (``taxonomy.parse_types`` spec) or None for every type.
      config: the run's :class:`RLConfig`.
      grasps: the synthesis job directory (default ``config.grasps``, else the run's own when resuming).
      progress: optional callback ``progress(step, total, line)`` after each metrics line.

    Returns:
      A :class:`TrainSummary`.

    Raises:
      ConfigError: no grasp source, or ``out`` holds a run of a different config.
    """
    from brax.training.agents.ppo import train as ppo

    from dexfactory.rl.brax_compat import ensure_device_put_replicated

    ensure_device_put_replicated()
    from dexfactory.compile_cache import enable_compile_cache

    enable_compile_cache()
    out = Path(out)
    grasps = grasps or config.grasps
    if grasps is None and (out / RUN_FILE).exists():
        grasps = load_run(out)["grasps"]  # resuming: the job the run started from
    if grasps is None:
        raise ConfigError("rl train: no grasp source; pass --grasps JOB_DIR or set 'grasps' in the config")
    doc = _run_doc(config, hand, types, grasps)
    if (out / RUN_FILE).exists():
        old = load_run(out)
        if {k: old[k] for k in ("hand", "types", "config")} != {k: doc[k] for k in ("hand", "types", "config")}:
            raise ConfigError(f"{out}: holds a run of another hand, types or config; use a new --out")
    env = build_env(hand, types, config, grasps)
    out.mkdir(parents=True, exist_ok=True)
    if not (out / RUN_FILE).exists():
        (out / RUN_FILE).write_text(json.dumps(doc, indent=2))
    total = config.ppo.num_timesteps
    last = latest_checkpoint(out)
    start, restore = (last[0], last[1]) if last else (0, None)
    metrics_path = out / METRICS_FILE
    _trim_metrics(metrics_path, start)
    written: list[dict] = []
    t0 = time.perf_counter()
    if start >= total:
        return TrainSummary(out, start, start, time.perf_counter() - t0, written)

    def on_log(step, metrics):
        if "episode/sum_reward" not in metrics:
            return  # brax's end-of-iteration call, or no training episode has ended yet
        line = {"step": int(start + step), "time_s": round(time.perf_counter() - t0, 2),
                **{k.split("/", 1)[1]: float(np.asarray(v)) for k, v in metrics.items()}}
        written.append(line)
        with metrics_path.open("a") as f:
            f.write(json.dumps(line) + "\n")
        if progress is not None:
            progress(line["step"], total, line)

    kw = _ppo_kwargs(config)
    from brax.training.agents.ppo import checkpoint as ppo_checkpoint

    ckpt_config = ppo_checkpoint.network_config(observation_size=env.observation_size, action_size=env.action_size,
                                                normalize_observations=config.ppo.normalize_observations,
                                                network_factory=kw["network_factory"])

    def save(step, _make_policy, params):
        if step > 0:  # brax calls this once before training too; its steps count from this call's start
            ppo_checkpoint.save(str((out / CHECKPOINTS).resolve()), start + int(step), params, ckpt_config)

    interval = total / config.ppo.num_checkpoints
    iterations = max(1, int(round((total - start) / interval)))
    seed = int(np.random.SeedSequence([config.seed, start]).generate_state(1)[0] % (2**31))
    ppo.train(environment=env, num_timesteps=total - start, seed=seed, num_evals=iterations + 1, run_evals=False,
              log_training_metrics=True, training_metrics_steps=config.ppo.steps_per_update, progress_fn=on_log,
              policy_params_fn=save, restore_checkpoint_path=None if restore is None else str(restore.resolve()),
              **kw)
    final = latest_checkpoint(out)
    write_curve(out)
    return TrainSummary(out, final[0] if final else start, start, time.perf_counter() - t0, written)


def read_metrics(out: str | Path) -> list[dict]:
    """The JSON lines of a run's ``metrics.jsonl`` (empty when there is none yet).

    Args:
      out: the run directory.

    Returns:
      One dict per line, in file order.

    Raises:
      DataError: a line is not JSON.
    """
    path = Path(out) / METRICS_FILE
    if not path.exists():
        return []
    return read_json_lines(path, "metrics line", "delete the line or the run")


def write_curve(out: str | Path) -> Path | None:
    """The learning curve of a run as ``curve.png``: mean training return and success rate per env step.

    Args:
      out: the run directory.

    Returns:
      The PNG's path, or None when ``metrics.jsonl`` has no line yet.
    """
    import os

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    lines = read_metrics(out)
    if not lines:
        return None
    step = np.array([ln["step"] for ln in lines], float)
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    ax.plot(step, [ln["sum_reward"] for ln in lines], "o-", color="#4c72b0", ms=3, label="return")
    ax.set_xlabel("env steps")
    ax.set_ylabel("mean episode return", color="#4c72b0")
    right = ax.twinx()
    right.plot(step, [ln.get("success", np.nan) for ln in lines], "s--", color="#dd8452", ms=3, label="success")
    right.set_ylabel("lift-and-hold success", color="#dd8452")
    right.set_ylim(-0.02, 1.02)
    ax.set_title(f"{Path(out).name}: training episodes (brax PPO)")
    fig.tight_layout()
    path = Path(out) / CURVE_FILE
    tmp = path.with_name(path.stem + ".partial.png")
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    os.replace(tmp, path)
    return path
