"""The synthesis job: rounds of align -> refine -> validate -> tactile -> store -> grow.

Orchestration only; each stage's work lives in its own module:

- :mod:`dexfactory.synth.context` loads what every round uses (:class:`JobContext`);
- :mod:`dexfactory.synth.plan` runs stage 1 and plans a round (candidates, chunks, their
  order, the plan file a resume reuses);
- :mod:`dexfactory.synth.refine` builds stage 2's inputs and refines (:func:`candidate_inputs`);
- :mod:`dexfactory.validate` validates, :mod:`dexfactory.tactile` renders
  (:func:`~dexfactory.tactile.mujoco_io.render_scene_grasps`);
- :mod:`dexfactory.synth.rows` turns the results into grasp-record rows
  (:mod:`dexfactory.data.record`), :class:`~dexfactory.data.shards.ShardStore` stores them;
- :mod:`dexfactory.synth.growth` grows the next round's templates from the stored rows.

Round r uses the base templates plus the templates grown from the validated grasps of rounds
< r. Every chunk of a round's plan becomes one shard.

Resumability: everything a round does is a deterministic function of the config, the round
index and the shards already stored (templates grown from stored grasps are rebuilt from the
shards), so a restarted job recomputes round r's plan, skips the chunks the manifest lists and
continues. A chunk that was running when the job died is simply redone.
"""

from __future__ import annotations

import signal
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from dexfactory.compile_cache import enable_compile_cache
from dexfactory.data.record import Grasps
from dexfactory.data.shards import ShardStore, read_shard
from dexfactory.scene.assemble import assemble
from dexfactory.synth.config import SynthConfig
from dexfactory.synth.context import JobContext, load_context
from dexfactory.synth.growth import grow
from dexfactory.synth.plan import Plan, chunk_object, chunk_order, dead_types, plan_or_resume, stage_seed
from dexfactory.synth.refine import REJECT_REASONS, candidate_inputs, refine
from dexfactory.synth.report import write_report
from dexfactory.synth.rows import CODE_VERSION, grasp_rows
from dexfactory.tactile.mujoco_io import render_scene_grasps, set_counts
from dexfactory.validate.disturbance import disturbance_test


# ----------------------------------------------------------------------------------------------
# one chunk: stage 2, validation, tactile -> grasp rows


def _refine_scene(ctx: JobContext, obj, scale: float):
    """The fixed-object refinement scene of (object, scale), assembled once per job."""
    key = (obj.id, round(scale, 6))
    if key not in ctx.refine_scenes:
        ctx.refine_scenes[key] = assemble(ctx.hand, obj, scale=scale, object_joint="fixed",
                                          physics=ctx.config.protocol.physics)
    return ctx.refine_scenes[key]


def _tactile(ctx: JobContext, scene, ref, acc: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Tactile maps of the accepted rows at their squeeze pose; empty (N, 0, 0, 0) without tactile."""
    if not ctx.config.tactile:
        return np.zeros((len(acc), 0, 0, 0), np.float32), np.zeros((len(acc), 0, 0, 0), bool)
    if ctx.tactile_counts is None:  # every object padded to the set's largest: one tactile compile
        ctx.tactile_counts = set_counts(ctx.objects)
    return render_scene_grasps(scene, ref.root_pos[acc], ref.root_quat[acc], ref.squeeze_q[acc], ctx.tactile_config,
                               min_counts=ctx.tactile_counts)


def process_chunk(ctx: JobContext, plan: Plan, chunk_index: int, skip_types: set[int] = frozenset()
                  ) -> tuple[dict, dict, dict]:
    """Refine, validate and render one chunk (less the candidates of ``skip_types``).

    Args:
      ctx: the job context.
      plan: the round's plan.
      chunk_index: which of ``plan.chunks``.
      skip_types: Feix ids whose candidates on this chunk's object are not run (pruned pairs).

    Returns:
      ``(columns, params, stats)`` for the chunk's shard (``ShardStore.append``).
    """
    cfg = ctx.config
    idx = plan.chunks[chunk_index]
    obj = chunk_object(ctx, plan, chunk_index)
    all_types = np.array([plan.templates[plan.template_index[i]].feix_id for i in idx], dtype=int)
    dead = np.isin(all_types, sorted(skip_types))
    skipped = {str(t): int(n) for t, n in zip(*np.unique(all_types[dead], return_counts=True))}
    scale = float(plan.scale[idx[0]])
    idx, types = idx[~dead], all_types[~dead]
    if not len(idx):  # every candidate belongs to a dead pair: an empty shard records the chunk
        empty = {"grasp_type": np.zeros(0, int), "object_category": np.zeros(0, str), "success": np.zeros(0, bool)}
        stats = chunk_stats(types, np.zeros(0, int), np.zeros(0, int), None,
                            {"refine_s": 0.0, "validate_s": 0.0, "tactile_s": 0.0})
        return empty, {}, {**stats, "skipped": skipped, "steps": 0, "object_id": obj.id, "scale": scale}
    scene = _refine_scene(ctx, obj, scale)
    templates = [plan.templates[plan.template_index[i]] for i in idx]
    timings = {}
    t = time.perf_counter()
    inputs = candidate_inputs(scene, templates, plan.root_pos[idx], plan.root_quat[idx], plan.targets[idx],
                              plan.target_normals[idx], cache=ctx.contact_cache)
    ref = refine(scene, ctx.backend, inputs, cfg.refine, pool=ctx.host_pool, defer_q1=True)
    timings["refine_s"] = time.perf_counter() - t
    acc = np.flatnonzero(ref.accepted)

    t = time.perf_counter()
    if len(acc):
        grasps = Grasps(root_pos=ref.root_pos[acc], root_quat=ref.root_quat[acc],
                        pregrasp_q=ref.pregrasp_q[acc], grasp_q=ref.grasp_q[acc], squeeze_q=ref.squeeze_q[acc],
                        object_scale=np.full(len(acc), scale))
        val = disturbance_test(ctx.hand, obj, grasps, engine=ctx.backend, replicas=cfg.replicas,
                               randomization=ctx.preset,
                               seed=stage_seed(cfg.seed, plan.round, chunk_index, "validate") % (2**31),
                               scene_cache=ctx.validate_scenes, protocol=cfg.protocol)
        val_steps = val.steps
    else:
        val, val_steps = None, 0
    ref.finish()  # Q1 hulls, computed on threads during validation
    timings["validate_s"] = time.perf_counter() - t

    t = time.perf_counter()
    depth, contact = _tactile(ctx, scene, ref, acc)
    timings["tactile_s"] = time.perf_counter() - t

    cols = grasp_rows(hand=ctx.hand.name, obj=obj, scale=scale, grasp_type=types[acc],
                      templates=[templates[i] for i in acc], ref=ref.take(acc), val=val, depth=depth,
                      contact=contact, seed=cfg.seed, replicas=cfg.replicas, model=scene.model)
    params = dict(val.params) if val else {}
    stats = chunk_stats(types, ref.reason, acc, val, timings)
    if skipped:
        stats["skipped"] = skipped  # per type: candidates of dead (type, object) pairs not run
    stats["steps"] = int(ref.physics_steps * len(idx) + val_steps)
    stats["object_id"] = obj.id
    stats["scale"] = scale
    return cols, params, stats


# ----------------------------------------------------------------------------------------------
# stats of a chunk


def chunk_stats(types, reason, acc, val, timings) -> dict:
    """Per-type counts of one chunk: candidates, stage-2 survivors, validated successes.

    Args:
      types: (N,) Feix id of each candidate run.
      reason: (N,) stage 2's verdict codes (``refine.REJECT_REASONS``).
      acc: indices of the accepted candidates.
      val: their validation, or None.
      timings: stage seconds, copied into the stats.

    Returns:
      ``{"per_type": {id: counts}, "reasons": {reason: count}, **timings}``.
    """
    per_type: dict[str, dict] = {}
    for t in np.unique(types):
        rows = types == t
        acc_rows = types[acc] == t
        entry = {
            "candidates": int(rows.sum()),
            "refined": int(acc_rows.sum()),
            "success": int(val.success[acc_rows].sum()) if val is not None else 0,
            "soft_success_sum": float(val.soft_success[acc_rows].sum()) if val is not None else 0.0,
        }
        per_type[str(int(t))] = entry
    reasons = {REJECT_REASONS[r]: int((reason == r).sum()) for r in np.unique(reason)}
    return {"per_type": per_type, "reasons": reasons, **{k: float(v) for k, v in timings.items()}}


# ----------------------------------------------------------------------------------------------
# template growth from stored grasps


def templates_for_round(ctx: JobContext, store: ShardStore, round_index: int) -> list:
    """Base templates plus those grown from the validated grasps of rounds < ``round_index``.

    Args:
      ctx: the job context.
      store: the job's shards (the rounds before ``round_index`` are read back).
      round_index: the round about to run.

    Returns:
      The templates of that round, base ones first.
    """
    templates = list(ctx.base_templates)
    if not ctx.config.growth.enabled:
        return templates
    for r in range(round_index):
        rows = _round_rows(store, r)
        templates = templates + grow(ctx.hand, templates, rows, round_index=r, config=ctx.config.growth,
                                     seed=stage_seed(ctx.config.seed, r, "grow"))
    return templates


def _round_rows(store: ShardStore, round_index: int) -> dict[str, np.ndarray]:
    parts = [read_shard(store.out_dir / s["file"])[0] for s in store.manifest["shards"]
             if s["round"] == round_index and s["file"]]
    if not parts:
        return {}
    keys = set(parts[0]).intersection(*parts[1:]) if len(parts) > 1 else set(parts[0])
    return {k: np.concatenate([p[k] for p in parts]) for k in keys}


# ----------------------------------------------------------------------------------------------
# the job


@dataclass
class JobSummary:
    out: Path
    total_rows: int
    total_success: int
    rounds: int
    seconds: float
    complete: bool
    interrupted: bool = False


class StopAfterChunk:
    """Ctrl-C (SIGINT) asks the job to stop once the chunk in flight is stored; a second one
    interrupts at once.

    An interrupt raised wherever the main thread happens to be can land inside a native
    callback (MJX-Warp runs Warp from Python inside XLA's FFI calls): on an H100 that aborted the
    process (``free(): invalid size``) instead of raising. Between chunks nothing native runs,
    and the stored shards are what a restart resumes from. Only the main thread can own
    signals; elsewhere this does nothing.
    """

    def __init__(self, notify: Callable):
        self.notify = notify
        self.requested = False
        self._installed = threading.current_thread() is threading.main_thread()
        self._previous = None

    def __enter__(self) -> "StopAfterChunk":
        if self._installed:
            self._previous = signal.signal(signal.SIGINT, self._handle)
        return self

    def _handle(self, signum, frame) -> None:
        if self.requested:
            # ``signal.signal`` reports None for a handler not set from Python.
            signal.signal(signal.SIGINT, self._previous or signal.default_int_handler)
            raise KeyboardInterrupt
        self.requested = True
        self.notify("interrupt")

    def __exit__(self, *exc) -> None:
        if self._installed:
            signal.signal(signal.SIGINT, self._previous or signal.default_int_handler)


def run_job(config: SynthConfig, out: str | Path, *, progress: Callable | None = None,
            stop_after_chunks: int | None = None) -> JobSummary:
    """Run (or resume) the synthesis job into ``out``; writes shards, manifest and the report.

    ``progress(event, **info)`` is called as work proceeds (the CLI drives a rich display with
    it). ``stop_after_chunks`` ends the run early after that many new chunks (tests). Ctrl-C
    stops it after the chunk in flight (:class:`StopAfterChunk`; ``interrupted`` in the summary).

    Args:
      config: the job config.
      out: the job directory (created, or resumed when its manifest has the same config hash).
      progress: ``progress(event, **info)`` callback, or None.
      stop_after_chunks: stop after this many new chunks, or None.

    Returns:
      A :class:`JobSummary`.

    Raises:
      DataError: ``out`` holds a job with another config.
      ConfigError: the hand has no templates of the requested types.
    """
    t_start = time.perf_counter()
    enable_compile_cache()  # a second or resumed job loads stage 1's and the engines' compiles
    out = Path(out)
    store = ShardStore.open(out, config.hashed(), code_version=CODE_VERSION)
    notify = progress or (lambda event, **info: None)
    ctx = load_context(config)
    with StopAfterChunk(notify) as interrupt:
        try:
            done = store.completed_chunks()
            new_chunks = 0
            rounds_run = 0
            stopped = False
            run_seconds = float(store.manifest["state"].get("run_seconds", 0.0))
            prior_wall = float(store.manifest["state"].get("wall_seconds", 0.0))  # earlier (killed) runs
            for r in range(config.max_rounds):
                if store.manifest["total_success"] >= config.n or interrupt.requested:
                    stopped = stopped or interrupt.requested
                    break
                templates = templates_for_round(ctx, store, r)
                notify("round_start", round=r, templates=len(templates))
                plan = plan_or_resume(ctx, store, r, templates)
                rounds_run = r + 1
                notify("planned", round=r, candidates=len(plan.object_index), chunks=len(plan.chunks),
                       align_seconds=plan.align_seconds)
                round_state = store.manifest["state"].setdefault("rounds", {})
                round_state[str(r)] = {"templates": len(templates), "aligned": plan.aligned,
                                       "align_accepted": plan.align_accepted, "candidates": int(len(plan.object_index)),
                                       "align_seconds": plan.align_seconds,
                                       "grown_templates": int(sum(1 for t in templates if t.generation > 0))}
                for c in chunk_order(plan, store, r, config.probe_per_type):
                    if (r, c) in done:
                        continue
                    if store.manifest["total_success"] >= config.n:
                        break
                    t = time.perf_counter()
                    dead = dead_types(store, r, chunk_object(ctx, plan, c).id, config.prune_after)
                    cols, params, stats = process_chunk(ctx, plan, c, dead)
                    stats["seconds"] = time.perf_counter() - t
                    run_seconds += stats["seconds"]
                    wall = prior_wall + time.perf_counter() - t_start
                    store.append(cols, params, round=r, chunk=c, stats=stats,
                                 state={"run_seconds": run_seconds, "wall_seconds": wall})
                    new_chunks += 1
                    notify("chunk", round=r, chunk=c, chunks=len(plan.chunks), rows=len(cols["grasp_type"]),
                           success=int(np.sum(cols["success"])), total_success=store.manifest["total_success"],
                           target=config.n, candidates=len(plan.chunks[c]), seconds=round(stats["seconds"], 2),
                           **{k: round(stats[k], 2) for k in ("refine_s", "validate_s", "tactile_s")})
                    if interrupt.requested or (stop_after_chunks is not None and new_chunks >= stop_after_chunks):
                        stopped = True
                        break
                if stopped:
                    break
        finally:
            ctx.host_pool.close()
    complete = store.manifest["total_success"] >= config.n or (not stopped and rounds_run == config.max_rounds)
    store.update_state(complete=complete, wall_seconds=prior_wall + time.perf_counter() - t_start)
    write_report(out)
    notify("done", total_success=store.manifest["total_success"], total_rows=store.manifest["total_rows"])
    return JobSummary(out=out, total_rows=store.manifest["total_rows"], total_success=store.manifest["total_success"],
                      rounds=rounds_run, seconds=time.perf_counter() - t_start, complete=complete,
                      interrupted=interrupt.requested)
