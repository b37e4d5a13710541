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
< r. Every chunk of a round's plan becomes one shard. With ``type_quota`` (the cpu default)
each grasp type gets an even share of n: a round runs a type's chunks while it is under its
share (:func:`~dexfactory.synth.plan.quota_order`), round r > 0 aligns only templates grown for
the types still under theirs (a growth round), and once none is left the rounds' unrun chunks
fill n (:func:`~dexfactory.synth.plan.fill_order`; their shards carry ``stats.fill``, which
growth does not read).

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
from dexfactory.errors import DataError
from dexfactory.scene.assemble import assemble
from dexfactory.synth.config import SynthConfig
from dexfactory.synth.context import JobContext, load_context
from dexfactory.synth.growth import grow
from dexfactory.scene.layout import PER_WORLD_FIELDS, assemble_sets, find_set
from dexfactory.synth.plan import (Plan, chunk_object, chunk_order, dead_types, fill_order, growth_round_templates,
                                   plan_or_resume, plan_path, plan_types, quota_order, repeats, scale_grid, stage_seed,
                                   type_share)
from dexfactory.synth.refine import REJECT_REASONS, candidate_inputs, refine, refine_many
from dexfactory.synth.report import write_report
from dexfactory.synth.rows import CODE_VERSION, grasp_rows
from dexfactory.tactile.mujoco_io import render_scene_grasps, set_counts
from dexfactory.validate.disturbance import disturbance_test_many


# ----------------------------------------------------------------------------------------------
# one chunk: stage 2, validation, tactile -> grasp rows


def _refine_scene(ctx: JobContext, obj, scale: float):
    """The fixed-object refinement scene of (object, scale), assembled once per job (with
    ``batch_candidates``, its member scene of the job's fixed-object scene sets)."""
    key = (obj.id, round(scale, 6))
    if key not in ctx.refine_scenes:
        if ctx.config.batch_candidates:
            s = find_set(_job_sets(ctx, "fixed"), obj, scale)
            ctx.refine_scenes[key] = s.members[s.member(obj, scale)]
        else:
            ctx.refine_scenes[key] = assemble(ctx.hand, obj, scale=scale, object_joint="fixed",
                                              physics=ctx.config.protocol.physics)
    return ctx.refine_scenes[key]


def _job_sets(ctx: JobContext, joint: str) -> list:
    """The job's scene sets (``joint`` "free": validation; "fixed": stage 2) over every
    (object, grid scale), built once."""
    if joint not in ctx.scene_sets:
        members = [(obj, float(s)) for obj in ctx.objects for s in scale_grid(ctx)]
        physics = ctx.config.protocol.effective_physics() if joint == "free" else ctx.config.protocol.physics
        ctx.scene_sets[joint] = assemble_sets(ctx.hand, members, object_joint=joint, physics=physics,
                                              per_world=PER_WORLD_FIELDS - ctx.backend.fixed_model_fields)
    return ctx.scene_sets[joint]


def _tactile(ctx: JobContext, scene, ref, acc: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Tactile maps of the accepted rows at their squeeze pose; empty (N, 0, 0, 0) without tactile."""
    if not ctx.config.tactile:
        return np.zeros((len(acc), 0, 0, 0), np.float32), np.zeros((len(acc), 0, 0, 0), bool)
    if ctx.tactile_counts is None:  # every object padded to the set's largest: one tactile compile
        ctx.tactile_counts = set_counts(ctx.objects)
    return render_scene_grasps(scene, ref.root_pos[acc], ref.root_quat[acc], ref.squeeze_q[acc], ctx.tactile_config,
                               min_counts=ctx.tactile_counts)


@dataclass
class RefinedChunk:
    """One chunk after stage 2, waiting for validation (see :func:`validate_chunks`)."""

    chunk: int
    obj: object
    scale: float
    idx: np.ndarray  # the plan rows run (dead pairs' removed)
    types: np.ndarray  # (len(idx),) Feix ids
    templates: list
    skipped: dict  # per type: candidates of dead (type, object) pairs not run
    ref: object = None  # RefineResult, None for an empty chunk
    acc: np.ndarray = None  # rows of ``idx`` that passed stage 2
    timings: dict = None
    val: object = None  # ValidationResult of ``acc``, once validated

    def grasps(self) -> Grasps:
        """The stage-2 survivors as :class:`Grasps` (what validation takes)."""
        r, a = self.ref, self.acc
        return Grasps(root_pos=r.root_pos[a], root_quat=r.root_quat[a], pregrasp_q=r.pregrasp_q[a], grasp_q=r.grasp_q[a],
                      squeeze_q=r.squeeze_q[a], object_scale=np.full(len(a), self.scale))


def _chunk_work(ctx: JobContext, plan: Plan, chunk_index: int, skip_types: set[int]) -> RefinedChunk:
    idx = plan.chunks[chunk_index]
    obj = chunk_object(ctx, plan, chunk_index)
    all_types = np.array([plan.templates[plan.template_index[i]].feix_id for i in idx], dtype=int)
    dead = np.isin(all_types, sorted(skip_types))
    skipped = {str(t): int(n) for t, n in zip(*np.unique(all_types[dead], return_counts=True))}
    live, types = idx[~dead], all_types[~dead]
    return RefinedChunk(chunk=chunk_index, obj=obj, scale=float(plan.scale[idx[0]]), idx=live, types=types,
                        templates=[plan.templates[plan.template_index[i]] for i in live], skipped=skipped,
                        timings={"refine_s": 0.0, "validate_s": 0.0, "tactile_s": 0.0})


def _inputs(ctx: JobContext, plan: Plan, work: RefinedChunk):
    idx = work.idx
    scene = _refine_scene(ctx, work.obj, work.scale)
    return scene, candidate_inputs(scene, work.templates, plan.root_pos[idx], plan.root_quat[idx], plan.targets[idx],
                                   plan.target_normals[idx], cache=ctx.contact_cache)


def refine_chunk(ctx: JobContext, plan: Plan, chunk_index: int, skip_types: set[int] = frozenset()) -> RefinedChunk:
    """Stage 2 on one chunk (less the candidates of ``skip_types``).

    Args:
      ctx: the job context.
      plan: the round's plan.
      chunk_index: which of ``plan.chunks``.
      skip_types: Feix ids whose candidates on this chunk's object are not run (pruned pairs).

    Returns:
      A :class:`RefinedChunk` (``ref`` None when every candidate was skipped).
    """
    return refine_chunks(ctx, plan, [(chunk_index, skip_types)])[0]


def refine_chunks(ctx: JobContext, plan: Plan, requests: list[tuple[int, set]]) -> list[RefinedChunk]:
    """Stage 2 on several chunks: each alone, or with ``batch_candidates`` the chunks whose
    objects share a fixed-object scene set as one engine batch (:func:`refine.refine_many`).

    Args:
      ctx: the job context.
      plan: the round's plan.
      requests: ``(chunk index, Feix ids to skip)`` per chunk.

    Returns:
      One :class:`RefinedChunk` per request, in order.
    """
    works = [_chunk_work(ctx, plan, c, skip) for c, skip in requests]
    live = [w for w in works if len(w.idx)]  # a chunk of dead pairs only: an empty shard records it
    if not ctx.config.batch_candidates:
        for w in live:
            t = time.perf_counter()
            scene, inputs = _inputs(ctx, plan, w)
            w.ref = refine(scene, ctx.backend, inputs, ctx.config.refine, pool=ctx.host_pool, defer_q1=True)
            w.timings["refine_s"] = time.perf_counter() - t
    else:
        groups: dict[int, tuple] = {}
        for w in live:
            sset = find_set(_job_sets(ctx, "fixed"), w.obj, w.scale)
            groups.setdefault(id(sset), (sset, []))[1].append(w)
        for sset, members in groups.values():
            t = time.perf_counter()
            items = [_inputs(ctx, plan, w) for w in members]
            refs = refine_many(sset, ctx.backend, items, ctx.config.refine, pool=ctx.host_pool)
            seconds = time.perf_counter() - t
            total = sum(len(w.idx) for w in members)
            for w, r in zip(members, refs):
                w.ref = r
                w.timings["refine_s"] = seconds * len(w.idx) / total  # the batch's time, by candidate share
    for w in live:
        w.acc = np.flatnonzero(w.ref.accepted)
    return works


def validate_chunks(ctx: JobContext, plan: Plan, works: list[RefinedChunk]) -> None:
    """Validate the stage-2 survivors of ``works`` (sets each ``val``), all in one call.

    With ``batch_candidates`` (a GPU job), objects of one part layout share an engine batch
    through the job's free-object scene sets; each chunk's draws are seeded by its own index
    either way.
    The call's seconds are shared out over the chunks by their grasp counts.

    Args:
      ctx: the job context.
      plan: the round's plan.
      works: refined chunks.
    """
    cfg = ctx.config
    todo = [w for w in works if w.ref is not None and len(w.acc)]
    t = time.perf_counter()
    if todo:
        vals = disturbance_test_many(
            ctx.hand, [(w.obj, w.grasps()) for w in todo], engine=ctx.backend, replicas=cfg.replicas,
            randomization=ctx.preset, protocol=cfg.protocol, scene_cache=ctx.validate_scenes,
            seeds=[stage_seed(cfg.seed, plan.round, w.chunk, "validate") % (2**31) for w in todo],
            scene_sets=_job_sets(ctx, "free") if cfg.batch_candidates else None)
        for w, v in zip(todo, vals):
            w.val = v
    seconds = time.perf_counter() - t
    total = sum(len(w.acc) for w in todo) or 1
    for w in works:
        if w.ref is not None:
            w.ref.finish()  # Q1 hulls, computed on threads during validation
            w.timings["validate_s"] = seconds * len(w.acc) / total  # no survivors: 0


def finish_chunk(ctx: JobContext, work: RefinedChunk) -> tuple[dict, dict, dict]:
    """Tactile maps and grasp-record rows of one validated chunk.

    Args:
      ctx: the job context.
      work: the chunk, validated (:func:`validate_chunks`).

    Returns:
      ``(columns, params, stats)`` for the chunk's shard (``ShardStore.append``).
    """
    cfg = ctx.config
    obj, scale, types, acc, ref, val = work.obj, work.scale, work.types, work.acc, work.ref, work.val
    if ref is None:
        empty = {"grasp_type": np.zeros(0, int), "object_category": np.zeros(0, str), "success": np.zeros(0, bool)}
        stats = chunk_stats(types, np.zeros(0, int), np.zeros(0, int), None, work.timings)
        return empty, {}, {**stats, "skipped": work.skipped, "steps": 0, "object_id": obj.id, "scale": scale}
    scene = _refine_scene(ctx, obj, scale)
    t = time.perf_counter()
    depth, contact = _tactile(ctx, scene, ref, acc)
    work.timings["tactile_s"] = time.perf_counter() - t
    cols = grasp_rows(hand=ctx.hand.name, obj=obj, scale=scale, grasp_type=types[acc],
                      templates=[work.templates[i] for i in acc], ref=ref.take(acc), val=val, depth=depth,
                      contact=contact, seed=cfg.seed, replicas=cfg.replicas, model=scene.model)
    params = dict(val.params) if val else {}
    stats = chunk_stats(types, ref.reason, acc, val, work.timings)
    if work.skipped:
        stats["skipped"] = work.skipped
    stats["steps"] = int(ref.physics_steps * len(work.idx) + (val.steps if val else 0))
    stats["object_id"] = obj.id
    stats["scale"] = scale
    return cols, params, stats


def run_wave(ctx: JobContext, plan: Plan, requests: list[tuple[int, set]]):
    """Refine and validate gathered chunks together, then render each: what one flush of the
    job computes, wherever it runs (here, or in a worker of :mod:`dexfactory.synth.distributed`).

    Args:
      ctx: the job context.
      plan: the round's plan.
      requests: ``(chunk index, Feix ids to skip)`` per chunk.

    Yields:
      ``(chunk index, columns, params, stats)`` per chunk, in request order, as each is rendered.
    """
    pending = refine_chunks(ctx, plan, requests)
    validate_chunks(ctx, plan, pending)
    for w in pending:
        tw = time.perf_counter()
        cols, params, stats = finish_chunk(ctx, w)
        # A chunk's seconds: its stage 2, its share of the batch's validation, its tactile.
        stats["seconds"] = w.timings["refine_s"] + w.timings["validate_s"] + (time.perf_counter() - tw)
        yield w.chunk, cols, params, stats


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
    work = refine_chunk(ctx, plan, chunk_index, skip_types)
    validate_chunks(ctx, plan, [work])
    return finish_chunk(ctx, work)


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
    return round_templates(ctx, store, round_index)[0]


def round_templates(ctx: JobContext, store: ShardStore, round_index: int) -> tuple[list, int]:
    """:func:`templates_for_round`, and where in it the templates grown from round
    ``round_index - 1`` begin (the length of the list when none were).

    Args:
      ctx: the job context.
      store: the job's shards.
      round_index: the round about to run.

    Returns:
      ``(templates, index of the first one grown from the previous round)``.
    """
    templates = list(ctx.base_templates)
    first_new = 0
    if not ctx.config.growth.enabled:
        return templates, len(templates) if round_index else 0
    for r in range(round_index):
        rows = _round_rows(store, r)
        first_new = len(templates)
        templates = templates + grow(ctx.hand, templates, rows, round_index=r, config=ctx.config.growth)
    return templates, first_new


def _round_rows(store: ShardStore, round_index: int) -> dict[str, np.ndarray]:
    # A round's own chunks: not those the type-quota fill ran from its plan after later rounds.
    parts = [read_shard(store.out_dir / s["file"])[0] for s in store.manifest["shards"]
             if s["round"] == round_index and s["file"] and not s["stats"].get("fill")]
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
            stop_after_chunks: int | None = None, executor: Callable | None = None) -> JobSummary:
    """Run (or resume) the synthesis job into ``out``; writes shards, manifest and the report.

    ``progress(event, **info)`` is called as work proceeds (the CLI drives a rich display with
    it). ``stop_after_chunks`` ends the run early after that many new chunks (tests). Ctrl-C
    stops it after the chunk in flight (:class:`StopAfterChunk`; ``interrupted`` in the summary).
    The job decides which chunks run in waves (``batch_candidates`` candidates gathered, or one
    chunk), each wave from the results stored before it, so where a wave computes cannot change
    what is stored: ``executor(ctx, plan, requests)`` computes one (default :func:`run_wave`
    here; :class:`dexfactory.synth.distributed.RayExecutor` over a cluster).

    Args:
      config: the job config.
      out: the job directory (created, or resumed when its manifest has the same config hash).
      progress: ``progress(event, **info)`` callback, or None.
      stop_after_chunks: stop after this many new chunks, or None.
      executor: computes a wave's chunks, yielding ``(chunk, columns, params, stats)`` in
        request order; None = :func:`run_wave` in this process.

    Returns:
      A :class:`JobSummary`.

    Raises:
      DataError: ``out`` holds a job with another config, or one that ran with another hand.
      ConfigError: the hand has no templates of the requested types.
    """
    t_start = time.perf_counter()
    enable_compile_cache()  # a second or resumed job loads stage 1's and the engines' compiles
    out = Path(out)
    # Inputs first (hand, objects, templates, preset): a bad one raises before --out is touched.
    ctx = load_context(config)
    try:
        store = ShardStore.open(out, config.hashed(), code_version=CODE_VERSION)
    except BaseException:
        ctx.host_pool.close()
        raise
    recorded = store.manifest["state"].get("inputs", {}).get("hand")
    if recorded and recorded.get("sha256") != ctx.inputs["hand"]["sha256"]:
        ctx.host_pool.close()
        raise DataError(f"{out / 'manifest.json'}: this job ran with hand {recorded['name']!r} from {recorded['path']} "
                        f"(sha256 {recorded['sha256'][:12]}...), and the hand given now ({ctx.inputs['hand']['path']}) "
                        "differs; resume with that hand, or pass a new --out directory")
    # What the coverage report's grid spans (report.coverage): the types with templates, the set's categories.
    store.update_state(inputs=ctx.inputs, objects={o.id: o.category for o in ctx.objects},
                       types=sorted({t.feix_id for t in ctx.base_templates}),
                       squeeze_normal_force=ctx.config.refine.squeeze_normal_force)  # the hand's, where the job sets none
    notify = progress or (lambda event, **info: None)
    compute = executor or run_wave
    with StopAfterChunk(notify) as interrupt:
        try:
            done = store.completed_chunks()
            new_chunks = 0
            rounds_run = 0
            stopped = False
            exhausted = False  # a round's plan repeated the previous one: later rounds add nothing
            previous = None
            run_seconds = float(store.manifest["state"].get("run_seconds", 0.0))
            prior_wall = float(store.manifest["state"].get("wall_seconds", 0.0))  # earlier (killed) runs
            plans: list[Plan] = []  # by round
            requests: list[tuple[int, set]] = []  # chunks of one round gathering for one engine batch
            quota = config.type_quota
            share = cap = None  # a type's share of n and its candidates a round (type_quota), from round 0's plan

            def flush(r: int, fill: bool) -> None:
                # Compute the gathered chunks (one wave), then store each in order.
                nonlocal run_seconds, new_chunks
                plan = plans[r]
                for chunk, cols, params, stats in compute(ctx, plan, list(requests)):
                    run_seconds += stats["seconds"]
                    wall = prior_wall + time.perf_counter() - t_start
                    if fill:  # not a round's own result: growth reads none (_round_rows)
                        stats = {**stats, "fill": True}
                    store.append(cols, params, round=r, chunk=chunk, stats=stats,
                                 state={"run_seconds": run_seconds, "wall_seconds": wall})
                    new_chunks += 1
                    notify("chunk", round=r, chunk=chunk, chunks=len(plan.chunks), rows=len(cols["grasp_type"]),
                           success=int(np.sum(cols["success"])), total_success=store.manifest["total_success"],
                           target=config.n, candidates=len(plan.chunks[chunk]), seconds=round(stats["seconds"], 2),
                           **{k: round(stats[k], 2) for k in ("refine_s", "validate_s", "tactile_s")})
                requests.clear()

            def run_chunks(order, fill: bool = False) -> bool:
                # Run the (round, chunk)s of ``order`` not stored yet until n; True = stopped early.
                current = None
                for r, c in order:
                    if (r, c) in done:
                        continue
                    if store.manifest["total_success"] >= config.n:
                        break
                    if requests and r != current:  # a wave holds one round's chunks
                        flush(current, fill)
                    current = r
                    plan = plans[r]
                    requests.append((c, dead_types(store, r, chunk_object(ctx, plan, c).id, config.prune_after)))
                    waiting = sum(len(plan.chunks[c]) for c, _ in requests)
                    enough = config.batch_candidates == 0 or waiting >= config.batch_candidates
                    limit = stop_after_chunks is not None and new_chunks + len(requests) >= stop_after_chunks
                    if enough or limit or interrupt.requested:
                        flush(r, fill)
                    if interrupt.requested or limit:
                        return True
                if requests:  # the last chunks, or the target reached with a batch gathering
                    flush(current, fill)
                return False

            for r in range(config.max_rounds):
                if store.manifest["total_success"] >= config.n or interrupt.requested:
                    stopped = stopped or interrupt.requested
                    break
                templates, first_new = round_templates(ctx, store, r)
                align_only = None
                if quota and r > 0:
                    # A growth round: the templates grown last round for the types still under their share,
                    # within what is left of the job's budget of grown templates to align.
                    left = config.quota_growth_templates - sum(p.align_templates or 0 for p in plans[1:])
                    align_only = growth_round_templates(templates, first_new, store, share, left) if share else []
                    # A round planned before (a resumed job, its fill since then) runs again as it did.
                    if not align_only and not plan_path(store.out_dir, r).exists():
                        break
                notify("round_start", round=r, templates=len(templates) if align_only is None else len(align_only))
                plan = plan_or_resume(ctx, store, r, templates, align_only)
                plans.append(plan)
                rounds_run = r + 1
                if repeats(plan, previous):
                    # Its candidates (or none, again) all ran last round; the next rounds would plan
                    # from the same templates and stored grasps.
                    store.manifest["state"].setdefault("rounds", {})[str(r)] = {
                        "templates": len(templates), "candidates": int(len(plan.object_index)),
                        "align_seconds": plan.align_seconds, "skipped": f"its plan repeats round {r - 1}'s"}
                    notify("round_skipped", round=r, repeats=r - 1)
                    exhausted = True
                    break
                previous = plan
                if quota and r == 0 and len(plan.object_index):
                    share = type_share(config.n, plan_types(plan))
                    cap = int(np.ceil(config.quota_candidates * share))
                notify("planned", round=r, candidates=len(plan.object_index), chunks=len(plan.chunks),
                       align_seconds=plan.align_seconds)
                round_state = store.manifest["state"].setdefault("rounds", {})
                round_state[str(r)] = {"templates": len(templates), "aligned": plan.aligned,
                                       "align_accepted": plan.align_accepted, "candidates": int(len(plan.object_index)),
                                       "align_seconds": plan.align_seconds,
                                       "grown_templates": int(sum(1 for t in templates if t.generation > 0))}
                if plan.align_templates is not None:
                    round_state[str(r)]["aligned_templates"] = plan.align_templates
                order = (quota_order(plan, store, r, config.probe_per_type, share, cap,
                                     ctx.objects if config.spread_categories else None) if share
                         else chunk_order(plan, store, r, config.probe_per_type,
                                          categories=[o.category for o in ctx.objects] if config.spread_categories else None))
                stopped = run_chunks((r, c) for c in order)
                if stopped:
                    break
            if share and not stopped and store.manifest["total_success"] < config.n and not interrupt.requested:
                # No growth round left: the rounds' unrun candidates fill n.
                store.manifest["state"]["fill"] = {"share": share, "max_candidates": cap}
                notify("fill", share=share, total_success=store.manifest["total_success"])
                stopped = run_chunks(fill_order(plans, store, [o.id for o in ctx.objects]), fill=True)
        finally:
            ctx.host_pool.close()
    # Complete: n reached, or nothing left to run (every round run or a repeat skipped; with
    # type_quota, the fill done).
    complete = store.manifest["total_success"] >= config.n or (
        not stopped and (exhausted or share is not None or rounds_run == config.max_rounds))
    store.update_state(complete=complete, wall_seconds=prior_wall + time.perf_counter() - t_start)
    write_report(out)
    notify("done", total_success=store.manifest["total_success"], total_rows=store.manifest["total_rows"])
    return JobSummary(out=out, total_rows=store.manifest["total_rows"], total_success=store.manifest["total_success"],
                      rounds=rounds_run, seconds=time.perf_counter() - t_start, complete=complete,
                      interrupted=interrupt.requested)
