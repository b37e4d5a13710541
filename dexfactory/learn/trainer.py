"""Training and fine-tuning runs: jit'd optax steps, Orbax checkpoints, JSON-lines metrics.

A run directory holds ``model.json`` (what was trained on what: written first), Orbax
checkpoints in ``checkpoints/``, ``metrics.jsonl`` (one line per ``log_every`` steps),
``summary.json`` (the final metrics, written last) and, when ``tensorboardX`` is installed,
TensorBoard scalars in ``tensorboard/``.

Determinism: step ``s`` draws its batch and its noise from ``fold_in(key(seed), s)``, so the
run is a pure function of (data, config, seed) and a run killed and started again from its
last checkpoint (the same command) ends with the same parameters and metrics as one that was
never interrupted. The whole dataset sits on the default device (CPU or GPU alike) and each
step gathers its batch there.
"""

from __future__ import annotations

import hashlib
import json
import os
import time
from dataclasses import dataclass
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
import optax

from dexfactory.errors import ConfigError, DataError
from dexfactory.learn.config import LearnConfig, ModelConfig, TrainConfig
from dexfactory.learn.dataset import GraspSet, encode_targets, load_grasp_set, object_points
from dexfactory.learn.model import GraspGenerator, losses

RUN_FORMAT = "dexfactory-grasp-generator"
MODEL_FILE = "model.json"
METRICS_FILE = "metrics.jsonl"
SUMMARY_FILE = "summary.json"
CHECKPOINTS = "checkpoints"
EVAL_ROWS = 1024  # rows of the fixed batch the final losses are measured on


def atomic_write_json(path: Path, obj) -> None:
    """Write JSON to a temporary name, then rename: a reader never sees half a file."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(obj, indent=1))
    os.replace(tmp, path)


def split_objects(gs: GraspSet, cfg: TrainConfig) -> tuple[list[str], list[str]]:
    """(train ids, held-out ids): the config's list, else every ``holdout_every``-th object id."""
    ids = list(gs.object_ids)
    held = list(cfg.holdout_objects) if cfg.holdout_objects is not None else ids[cfg.holdout_every - 1::cfg.holdout_every]
    unknown = sorted(set(held) - set(ids))
    if cfg.holdout_objects is not None and unknown:
        raise ConfigError(f"train.holdout_objects: {', '.join(unknown)} not in the data (objects: {', '.join(ids)})")
    train = [i for i in ids if i not in held]
    if not train:
        raise ConfigError(f"train.holdout_objects holds out every object of the data ({', '.join(ids)}); keep some to train on")
    return train, held


def device_data(gs: GraspSet, hand, objs, model_cfg: ModelConfig, seed: int) -> dict:
    """The arrays a step reads, on the default device: object clouds and per-row inputs/targets."""
    pose, joints = encode_targets(gs, hand)
    type_id = gs.grasp_type if model_cfg.type_conditioning else np.zeros_like(gs.grasp_type)
    data = {"points": jnp.asarray(object_points(objs, model_cfg.points, seed)),
            "row_object": jnp.asarray(gs.row_object), "scale": jnp.asarray(gs.object_scale, jnp.float32),
            "type_id": jnp.asarray(type_id, jnp.int32), "pose": jnp.asarray(pose), "joints": jnp.asarray(joints)}
    if gs.weight is not None and len(gs):  # a hybrid set: batches drawn with its per-row weights
        data["weight"] = jnp.asarray(gs.weight / gs.weight.sum(), jnp.float32)
    return data


def make_optimizer(cfg: TrainConfig) -> optax.GradientTransformation:
    """AdamW on a warmup + cosine schedule, gradients clipped to norm 1."""
    schedule = optax.warmup_cosine_decay_schedule(0.0, cfg.learning_rate, min(cfg.warmup_steps, cfg.steps - 1) or 1,
                                                  cfg.steps, cfg.learning_rate * 0.05)
    return optax.chain(optax.clip_by_global_norm(1.0), optax.adamw(schedule, weight_decay=cfg.weight_decay))


def init_params(model: GraspGenerator, data: dict, seed: int):
    """Parameters from the seed (shapes from one row)."""
    one = {k: v[:1] for k, v in data.items() if k != "points"}
    # jit'd: one compile instead of one per primitive run eagerly
    return jax.jit(model.init)(jax.random.key(seed), data["points"][:1], one["row_object"] * 0, one["scale"], one["type_id"],
                               one["pose"], one["scale"] * 0, one["pose"])


def make_step(model: GraspGenerator, tx, cfg: TrainConfig):
    """The jit'd training step: (params, opt_state, step, data) -> (params, opt_state, losses)."""
    root = jax.random.key(cfg.seed)

    def loss_fn(params, batch, key):
        flow, joint = losses(model, params, batch, key)
        return flow + cfg.joint_loss_weight * joint, (flow, joint)

    @jax.jit
    def step(params, opt_state, s, data):
        kb, kl = jax.random.split(jax.random.fold_in(root, s))
        n = data["type_id"].shape[0]
        if "weight" in data:
            idx = jax.random.choice(kb, n, (cfg.batch_size,), p=data["weight"])
        else:
            idx = jax.random.randint(kb, (cfg.batch_size,), 0, n)
        batch = {k: (v if k == "points" else v[idx]) for k, v in data.items()}
        (loss, (flow, joint)), grads = jax.value_and_grad(loss_fn, has_aux=True)(params, batch, kl)
        updates, opt_state = tx.update(grads, opt_state, params)
        return optax.apply_updates(params, updates), opt_state, jnp.stack([loss, flow, joint])

    return step


def eval_losses(model: GraspGenerator, params, data: dict, seed: int) -> dict:
    """Flow and joint losses on a fixed batch (the first :data:`EVAL_ROWS` of a seeded shuffle)."""
    n = data["type_id"].shape[0]
    idx = np.random.default_rng(seed).permutation(n)[:EVAL_ROWS]
    batch = {k: (v if k == "points" else v[idx]) for k, v in data.items()}
    flow, joint = jax.jit(lambda p, b: losses(model, p, b, jax.random.key(seed)))(params, batch)
    return {"eval_flow_loss": float(flow), "eval_joint_loss": float(joint), "eval_rows": int(len(idx))}


def params_digest(params) -> str:
    """SHA-256 of every parameter's bytes, in tree order: equal digests, equal models."""
    h = hashlib.sha256()
    for leaf in jax.tree_util.tree_leaves(params):
        h.update(np.asarray(leaf).tobytes())
    return h.hexdigest()


def checkpoint_manager(run_dir: Path, cfg: TrainConfig | None = None):
    """Orbax manager of ``run_dir/checkpoints`` (absolute path, as Orbax requires)."""
    import orbax.checkpoint as ocp

    options = ocp.CheckpointManagerOptions(max_to_keep=cfg.keep_checkpoints if cfg else None, create=True,
                                           cleanup_tmp_directories=True)
    return ocp.CheckpointManager((Path(run_dir) / CHECKPOINTS).resolve(), options=options)


def restore_state(mngr, abstract_state, step: int | None = None):
    """The state saved at ``step`` (default the latest), shaped like ``abstract_state``."""
    import orbax.checkpoint as ocp

    step = mngr.latest_step() if step is None else step
    return mngr.restore(step, args=ocp.args.StandardRestore(abstract_state))


@dataclass
class TrainSummary:
    run_dir: Path
    steps: int
    resumed_from: int  # 0 for a fresh run
    metrics: dict  # summary.json's content
    seconds: float


def _open_metrics(run_dir: Path, upto: int):
    """metrics.jsonl with every line after step ``upto`` dropped (they came after the checkpoint
    the run resumes from and are about to be written again), opened for appending."""
    path = run_dir / METRICS_FILE
    if path.exists():
        lines = [ln for ln in path.read_text().splitlines() if ln.strip() and json.loads(ln)["step"] <= upto]
        tmp = path.with_name(path.name + ".tmp")
        tmp.write_text("".join(ln + "\n" for ln in lines))
        os.replace(tmp, path)
    return path.open("a")


def _tensorboard(run_dir: Path):
    try:
        from tensorboardX import SummaryWriter
    except ImportError:
        return None
    return SummaryWriter(str(run_dir / "tensorboard"))


def _run_record(gs: GraspSet, cfg: LearnConfig, data_path: str, train_ids, held_ids, init_from) -> dict:
    rec = {"format": RUN_FORMAT, "version": 1, "hand": gs.hand, "object_set": gs.object_set, "dof": int(gs.grasp_q.shape[1]),
           "types": gs.types, "data": data_path, "rows": len(gs), "train_objects": train_ids, "holdout_objects": held_ids,
           "init_from": init_from, "model": cfg.model.model_dump(), "train": cfg.train.model_dump()}
    if gs.source is not None:  # a hybrid set: rows per source (sim grasps, real-side trials)
        rec["sources"] = gs.sources
    return rec


def read_run(run_dir: str | Path) -> dict:
    """A run's ``model.json``.

    Raises:
      DataError: the directory is not a training run.
    """
    path = Path(run_dir) / MODEL_FILE
    if not path.exists():
        raise DataError(f"{run_dir}: no {MODEL_FILE}; pass a directory written by `dexfactory train` or `finetune`")
    rec = json.loads(path.read_text())
    if rec.get("format") != RUN_FORMAT:
        raise DataError(f"{path}: not a dexfactory grasp-generator run (format {rec.get('format')!r})")
    return rec


def train(data: str | Path | GraspSet, config: LearnConfig, out: str | Path, *, init_from: str | Path | None = None,
          display: str = "auto", console=None) -> TrainSummary:
    """Train (or resume training) the generator on ``data`` into the run directory ``out``.

    Args:
      data: a synthesis job directory, one grasp shard, a hybrid build (``dexfactory mix``
        output: batches drawn with its per-row weights), or a :class:`GraspSet`.
      config: model and training sections.
      out: run directory; if it holds a run of the same data and config, training resumes
        from its last checkpoint, and a finished run returns at once.
      init_from: a run directory whose parameters start this one (fine-tuning); its model
        section and hand are used, and (unless the config names them) its held-out objects
        stay out of training.
      display: ``"rich"`` progress bar, ``"plain"`` log lines, ``"json"`` lines, ``"none"``, or
        ``"auto"`` (``dexfactory.progress.resolve_mode``: JSON if ``DEXFACTORY_LOG_JSON=1``, rich
        on a terminal, plain lines otherwise).

    Returns:
      A :class:`TrainSummary`; ``metrics`` holds the final losses and the parameter digest.

    Raises:
      DataError: ``out`` holds a different run, or the data does not fit ``init_from``.
    """
    from rich.console import Console

    from dexfactory.compile_cache import enable_compile_cache
    from dexfactory.scene.hands import load_hand
    from dexfactory.scene.objects import get_object

    t0 = time.perf_counter()
    enable_compile_cache()  # a resumed or repeated run (same shapes) loads its step instead of compiling it
    console = console or Console(stderr=True, soft_wrap=True)
    out = Path(out)
    gs = data if isinstance(data, GraspSet) else load_grasp_set(data, objects=config.train.objects,
                                                                success_only=config.train.success_only,
                                                                split=config.train.hybrid_split)
    data_path = "<GraspSet>" if isinstance(data, GraspSet) else str(Path(data).resolve())
    base = None
    if init_from is not None:
        base = read_run(init_from)
        if base["hand"] != gs.hand:
            raise DataError(f"{data_path}: grasps of hand {gs.hand!r}, but {init_from} was trained for {base['hand']!r}")
        config = config.model_copy(update={"model": ModelConfig.model_validate(base["model"])})
        if config.train.holdout_objects is None:
            # the pretrained run's held-out objects stay unseen, so both runs are evaluated on the same objects
            held = [i for i in base["holdout_objects"] if i in gs.object_ids]
            config = config.model_copy(update={"train": config.train.model_copy(update={"holdout_objects": held})})
    tcfg = config.train
    if tcfg.checkpoint_every % tcfg.log_every:
        raise ConfigError(f"train.checkpoint_every ({tcfg.checkpoint_every}) must be a multiple of train.log_every "
                          f"({tcfg.log_every}), so a resumed run logs the same windows")
    train_ids, held_ids = split_objects(gs, tcfg)
    record = _run_record(gs, config, data_path, train_ids, held_ids, None if init_from is None else str(Path(init_from).resolve()))
    out.mkdir(parents=True, exist_ok=True)
    if (out / MODEL_FILE).exists():
        old = read_run(out)
        if old != record:
            differ = sorted(k for k in set(old) | set(record) if old.get(k) != record.get(k))
            raise DataError(f"{out / MODEL_FILE}: this directory holds a run of other data or settings (fields that differ: "
                            f"{', '.join(differ)}); rerun with the original ones to resume, or pass a new --out")
    else:
        atomic_write_json(out / MODEL_FILE, record)
    summary_path = out / SUMMARY_FILE
    if summary_path.exists():
        # summary.json is written after the final checkpoint: the run is complete, nothing to build or compile
        done = json.loads(summary_path.read_text())
        if done.get("step") == tcfg.steps:
            return TrainSummary(out, tcfg.steps, tcfg.steps, done, time.perf_counter() - t0)

    hand = load_hand(gs.hand)
    objs = [get_object(i, set=gs.object_set) for i in gs.object_ids]
    train_rows = gs.select(gs.objects_mask(train_ids))
    eval_rows = gs.select(gs.objects_mask(held_ids)) if held_ids else train_rows
    train_data = device_data(train_rows, hand, objs, config.model, tcfg.seed)
    eval_data = device_data(eval_rows, hand, objs, config.model, tcfg.seed)
    model = GraspGenerator(config.model, hand.dof)
    tx = make_optimizer(tcfg)
    if base is not None:
        src = restore_run_params(init_from)
        params = src["params"]
    else:
        params = init_params(model, train_data, tcfg.seed)
    state = {"params": params, "opt_state": tx.init(params), "step": jnp.asarray(0, jnp.int32)}
    mngr = checkpoint_manager(out, tcfg)
    start = 0
    if mngr.latest_step() is not None:
        state = restore_state(mngr, jax.eval_shape(lambda: state))
        start = int(state["step"])
    summary_path.unlink(missing_ok=True)

    step_fn = make_step(model, tx, tcfg)
    metrics_file = _open_metrics(out, start)
    tb = _tensorboard(out)
    params, opt_state = state["params"], state["opt_state"]
    from dexfactory.progress import resolve_mode

    mode = resolve_mode(display, console=console)  # auto: rich on a terminal, plain off it, json on request
    bar = None
    if mode == "rich":
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

        bar = Progress(TextColumn("training"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(), TimeRemainingColumn(),
                       TextColumn("{task.fields[status]}"), console=console)
        bar.start()
        task = bar.add_task("train", total=tcfg.steps, completed=start, status="compiling")
    if mode in ("rich", "plain") and start:
        console.print(f"resuming {out} from step {start}")
    window = []
    try:
        for s in range(start, tcfg.steps):
            params, opt_state, m = step_fn(params, opt_state, jnp.asarray(s, jnp.int32), train_data)
            window.append(m)
            done = s + 1
            if done % tcfg.log_every == 0 or done == tcfg.steps:
                loss, flow, joint = (float(v) for v in jnp.mean(jnp.stack(window), axis=0))
                window = []
                line = {"step": done, "loss": loss, "flow_loss": flow, "joint_loss": joint}
                metrics_file.write(json.dumps(line) + "\n")
                metrics_file.flush()
                if tb is not None:
                    for k in ("loss", "flow_loss", "joint_loss"):
                        tb.add_scalar(f"train/{k}", line[k], done)
                status = f"loss {loss:.4f} (flow {flow:.4f}, joints {joint:.4f})"
                if bar is not None:
                    bar.update(task, completed=done, status=status)
                elif mode == "plain":
                    console.print(f"step {done}/{tcfg.steps}: {status}")
                elif mode == "json":
                    console.print(json.dumps({"stage": "train", "done": done, "total": tcfg.steps, **line,
                                              "elapsed_s": round(time.perf_counter() - t0, 1)}),
                                  highlight=False, markup=False, soft_wrap=True)
            if done % tcfg.checkpoint_every == 0 or done == tcfg.steps:
                mngr.save(done, args=_save_args({"params": params, "opt_state": opt_state, "step": jnp.asarray(done, jnp.int32)}))
        mngr.wait_until_finished()
    finally:
        if bar is not None:
            bar.stop()
        metrics_file.close()
        mngr.close()
        if tb is not None:
            tb.close()
    final = {"step": tcfg.steps, **eval_losses(model, params, eval_data, tcfg.seed),
             "eval_on": "holdout_objects" if held_ids else "train_objects", "params_sha256": params_digest(params)}
    atomic_write_json(summary_path, final)
    return TrainSummary(out, tcfg.steps, start, final, time.perf_counter() - t0)


def _save_args(state):
    import orbax.checkpoint as ocp

    return ocp.args.StandardSave(state)


def restore_run_params(run_dir: str | Path) -> dict:
    """``{"params": ..., "model": GraspGenerator, "record": model.json}`` of a run's last checkpoint.

    Raises:
      DataError: no checkpoint in the run yet.
    """
    from dexfactory.scene.hands import load_hand

    rec = read_run(run_dir)
    mngr = checkpoint_manager(Path(run_dir))
    try:
        if mngr.latest_step() is None:
            raise DataError(f"{run_dir}: no checkpoint yet; train it first (`dexfactory train --out {run_dir}`)")
        mcfg, tcfg = ModelConfig.model_validate(rec["model"]), TrainConfig.model_validate(rec["train"])
        hand = load_hand(rec["hand"])
        model = GraspGenerator(mcfg, hand.dof)
        dummy = {"points": jnp.zeros((1, mcfg.points, 6)), "row_object": jnp.zeros(1, jnp.int32), "scale": jnp.ones(1),
                 "type_id": jnp.zeros(1, jnp.int32), "pose": jnp.zeros((1, 9)), "joints": jnp.zeros((1, 3 * hand.dof))}
        tx = make_optimizer(tcfg)

        def build():
            p = init_params(model, dummy, 0)
            return {"params": p, "opt_state": tx.init(p), "step": jnp.asarray(0, jnp.int32)}

        state = restore_state(mngr, jax.eval_shape(build))
    finally:
        mngr.close()
    return {"params": state["params"], "model": model, "record": rec, "step": int(state["step"])}
