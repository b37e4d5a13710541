"""A round's plan: stage 1, the type-balanced candidate cut, chunks, their order, and the
plan file that lets a resumed job skip stage 1.

Round r's plan is a deterministic function of the config, the round index and the templates
(:func:`plan_round`); it is stored as ``plans/round-NN.npz`` in the job directory
(:func:`save_plan`, atomically) and loaded back on a resume (:func:`plan_or_resume`). Chunks
group candidates by (object, scale[, grasp type]) (:func:`make_chunks`), interleaved over types
(:func:`interleave_types`), and run in the order :func:`chunk_order` chooses from the shards
already stored.
"""

from __future__ import annotations

import hashlib
import os
import time
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from dexfactory.data.shards import ShardStore
from dexfactory.scene.frames import quat_to_mat
from dexfactory.synth.align import align
from dexfactory.synth.context import JobContext
from dexfactory.synth.templates import template_id


def stage_seed(*parts) -> int:
    """A stable 63-bit seed from the job seed and a path of labels (round, stage, ...).

    Args:
      *parts: the job seed, then labels (ints or strings).

    Returns:
      A non-negative int below 2**63, the same on every machine.
    """
    digest = hashlib.sha256("/".join(str(p) for p in parts).encode()).digest()
    return int.from_bytes(digest[:8], "little") >> 1


@dataclass
class Plan:
    """One round's candidates (after stage 1 and the type-balanced cut)."""

    round: int
    templates: list  # Template objects of this round
    object_index: np.ndarray  # (N,)
    template_index: np.ndarray  # (N,)
    scale: np.ndarray  # (N,)
    root_pos: np.ndarray  # (N, 3) hand root in the object frame
    root_quat: np.ndarray  # (N, 4)
    targets: np.ndarray  # (N, K, 3) object points of the template contacts (object frame)
    target_normals: np.ndarray  # (N, K, 3) contact normals there, from the hand into the object (data.record)
    chunks: list[np.ndarray] = field(default_factory=list)  # candidate indices per chunk
    align_seconds: float = 0.0
    aligned: int = 0  # stage-1 candidates optimised
    align_accepted: int = 0
    align_templates: int | None = None  # templates stage 1 aligned (a growth round's); None = all of ``templates``


# ----------------------------------------------------------------------------------------------
# stage 1 + the round plan


def plan_round(ctx: JobContext, round_index: int, templates: list, align_only: list[int] | None = None) -> Plan:
    """Align every (template, object) over the scale range; keep a type-balanced candidate set.

    Args:
      ctx: the job context.
      round_index: the round.
      templates: the round's templates (base and grown).
      align_only: indices of ``templates`` stage 1 aligns (a growth round of a type-quota job:
        the templates grown for the types under their share); None = all.

    Returns:
      The round's :class:`Plan` (candidates, chunks in interleaved order, stage-1 counts);
      its ``template_index`` indexes ``templates``.
    """
    cfg = ctx.config
    t0 = time.perf_counter()
    parts = []
    lo, hi = scale_range(ctx)
    chosen = np.arange(len(templates)) if align_only is None else np.asarray(align_only, dtype=int)
    res = align(ctx.hand, [templates[i] for i in chosen], ctx.objects, n_seeds=cfg.align_seeds,
                seed=stage_seed(cfg.seed, round_index, "align") % (2**31), scale_range=(lo, hi), config=cfg.align,
                protocol=cfg.protocol) if len(chosen) else None
    aligned = len(res) if res is not None else 0
    accepted = int(res.accepted.sum()) if res is not None else 0
    kept = res.subset(res.selected) if res is not None else []
    if len(kept):
        root_pos, root_quat = kept.root_pose_in_object()
        R = quat_to_mat(kept.object_quat)  # object -> hand
        # Snap scales to the grid (one refinement/validation scene per scale): the object is
        # rescaled about its origin with the hand held, moving contacts by |s'/s - 1| * r
        # (< 1.5 mm for a 6 cm object at a 0.05 step); stage 2 closes that gap.
        step = cfg.refine.scale_step
        snapped = np.clip(np.round(kept.object_scale / step) * step, lo, hi)  # values of scale_grid
        ratio = snapped / kept.object_scale
        targets = kept.contact_points_object() * ratio[:, None, None]
        normals = np.einsum("nji,nkj->nki", R, kept.surface_normals)  # hand frame -> object frame
        parts.append(dict(object_index=kept.object_index, template_index=chosen[kept.template_index],
                          scale=np.round(snapped, 6), root_pos=root_pos, root_quat=root_quat,
                          targets=targets, target_normals=normals))
    if parts:
        k = max(p["targets"].shape[1] for p in parts)
        for p in parts:
            pad = k - p["targets"].shape[1]
            if pad:
                p["targets"] = np.pad(p["targets"], ((0, 0), (0, pad), (0, 0)))
                p["target_normals"] = np.pad(p["target_normals"], ((0, 0), (0, pad), (0, 0)))
        cat = {key: np.concatenate([p[key] for p in parts]) for key in parts[0]}
    else:
        cat = dict(object_index=np.zeros(0, int), template_index=np.zeros(0, int), scale=np.zeros(0),
                   root_pos=np.zeros((0, 3)), root_quat=np.zeros((0, 4)), targets=np.zeros((0, 1, 3)),
                   target_normals=np.zeros((0, 1, 3)))
    spread = category_levels(ctx, cat["object_index"]) if cfg.spread_categories else None
    pick = balanced_subset(np.array([templates[t].feix_id for t in cat["template_index"]], dtype=int),
                           cfg.candidates_per_round, np.random.default_rng(stage_seed(cfg.seed, round_index, "pick")),
                           spread)
    cat = {key: v[pick] for key, v in cat.items()}
    plan = Plan(round=round_index, templates=templates, **cat, align_seconds=time.perf_counter() - t0,
                aligned=aligned, align_accepted=accepted, align_templates=None if align_only is None else len(chosen))
    types = np.array([templates[t].feix_id for t in plan.template_index], dtype=int)
    plan.chunks = interleave_types(make_chunks(plan.object_index, plan.scale, cfg.max_chunk,
                                               types if cfg.chunk_by_type else None), types,
                                   category_levels(ctx, plan.object_index) if cfg.spread_categories else None)
    return plan


def category_levels(ctx: JobContext, object_index: np.ndarray) -> list[np.ndarray]:
    """The labels a plan spreads a type's candidates over (``spread_categories``): each
    candidate's object category, then its object.

    Args:
      ctx: the job context (its objects).
      object_index: (N,) object of each candidate.

    Returns:
      ``[categories (N,), object indices (N,)]``.
    """
    return [np.array([ctx.objects[int(o)].category for o in object_index], dtype=object),
            np.asarray(object_index)]


def repeats(plan: Plan, previous: Plan | None) -> bool:
    """Whether ``plan`` holds exactly the candidates of ``previous`` (the round before): the same
    templates (by :func:`~dexfactory.synth.templates.template_id`), objects, scales and hand poses in
    the same order. Two empty plans repeat each other. Such a round would only re-run what ran.

    Args:
      plan: a round's plan.
      previous: the previous round's plan, or None (round 0).

    Returns:
      True if the round adds nothing.
    """
    if previous is None or len(plan.object_index) != len(previous.object_index):
        return False
    ids = lambda p: [template_id(p.templates[t]) for t in p.template_index]  # noqa: E731
    return ids(plan) == ids(previous) and all(np.array_equal(getattr(plan, k), getattr(previous, k))
                                              for k in ("object_index", "scale", "root_pos", "root_quat"))


_PLAN_ARRAYS = ("object_index", "template_index", "scale", "root_pos", "root_quat", "targets", "target_normals")


def plan_path(out_dir: Path, round_index: int) -> Path:
    """Returns: where round ``round_index``'s plan of the job in ``out_dir`` is stored."""
    return Path(out_dir) / "plans" / f"round-{round_index:02d}.npz"


def save_plan(plan: Plan, path: Path, config_hash: str) -> None:
    """Write ``plan`` to ``path`` atomically (a temp file, then a rename).

    Args:
      plan: the plan.
      path: its file (:func:`plan_path`).
      config_hash: the job's config hash, checked when loading.
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    sizes = np.array([len(c) for c in plan.chunks], dtype=np.int64)
    flat = np.concatenate(plan.chunks) if plan.chunks else np.zeros(0, dtype=np.int64)
    tmp = path.with_name(path.name + ".tmp.npz")
    np.savez(tmp, **{k: getattr(plan, k) for k in _PLAN_ARRAYS}, chunk_sizes=sizes, chunk_rows=flat,
             config_hash=np.array(config_hash), n_templates=np.array(len(plan.templates)),
             align_templates=np.array(-1 if plan.align_templates is None else plan.align_templates),
             align=np.array([plan.align_seconds, plan.aligned, plan.align_accepted], dtype=float))
    os.replace(tmp, path)


def load_plan(path: Path, round_index: int, templates: list, config_hash: str) -> Plan | None:
    """The plan stored at ``path`` if it belongs to this job and these templates, else None.

    Args:
      path: the plan file.
      round_index: the round it is for.
      templates: the round's templates (the plan indexes them).
      config_hash: the job's config hash.

    Returns:
      The :class:`Plan`, or None (no file, another job's, other templates, unreadable).
    """
    if not path.exists():
        return None
    try:
        with np.load(path) as z:
            if str(z["config_hash"]) != config_hash or int(z["n_templates"]) != len(templates):
                return None
            arrays = {k: z[k] for k in _PLAN_ARRAYS}
            chunks = np.split(z["chunk_rows"], np.cumsum(z["chunk_sizes"])[:-1]) if len(z["chunk_sizes"]) else []
            align_seconds, aligned, accepted = z["align"]
            only = int(z["align_templates"]) if "align_templates" in z else -1  # older plans: every template
    except (OSError, KeyError, ValueError):  # unreadable (a disk error, an older layout): plan again
        return None
    return Plan(round=round_index, templates=templates, **arrays, chunks=[c.astype(int) for c in chunks],
                align_seconds=float(align_seconds), aligned=int(aligned), align_accepted=int(accepted),
                align_templates=None if only < 0 else only)


def plan_or_resume(ctx: JobContext, store: ShardStore, round_index: int, templates: list,
                   align_only: list[int] | None = None) -> Plan:
    """Round ``round_index``'s plan: the one stored in the job directory, else stage 1 (stored).

    Stage 1 is deterministic, so this changes no result; it saves a resumed job the alignment
    (a minute a round on a GPU with the 100K sizing) and keeps the chunk list bit-identical
    even where GPU float reductions are not.

    Args:
      ctx: the job context.
      store: the job's store (its directory holds ``plans/``).
      round_index: the round.
      templates: the round's templates.
      align_only: indices of ``templates`` stage 1 aligns (:func:`plan_round`); None = all.

    Returns:
      The round's :class:`Plan`.
    """
    path = plan_path(store.out_dir, round_index)
    plan = load_plan(path, round_index, templates, store.config_hash)
    if plan is None:
        plan = plan_round(ctx, round_index, templates, align_only)
        save_plan(plan, path, store.config_hash)
    return plan


def scale_range(ctx: JobContext) -> tuple[float, float]:
    """The stage-1 object-scale range: the config's, else the preset's ``object_scale``, else 1.

    Args:
      ctx: the job context.

    Returns:
      ``(lo, hi)``.
    """
    if ctx.config.refine.scale_range is not None:
        return tuple(float(x) for x in ctx.config.refine.scale_range)
    r = getattr(ctx.preset, "object_scale", None)
    return (float(r.min), float(r.max)) if r is not None else (1.0, 1.0)


def scale_grid(ctx: JobContext) -> np.ndarray:
    """Every object scale a plan can hold: stage 1's scales snapped to ``refine.scale_step``
    within :func:`scale_range` (one scene per scale; a GPU job's scene sets hold them all).

    Args:
      ctx: the job context.

    Returns:
      The sorted scales, rounded as ``Plan.scale`` is.
    """
    lo, hi = scale_range(ctx)
    step = ctx.config.refine.scale_step
    k = np.arange(np.floor(lo / step), np.ceil(hi / step) + 1)
    return np.unique(np.round(np.clip(k * step, lo, hi), 6))


def round_robin(indices: list[int], levels: list) -> list[int]:
    """``indices`` reordered round-robin over the groups of ``levels[0]`` (each group's first, then
    each group's second, ...; groups in the order of their first index), each group ordered the
    same way by the levels after it, and the last level's groups kept in the order given.

    Args:
      indices: candidate indices, in the order ties keep.
      levels: (N,) label arrays indexed by candidate (e.g. category, then object).

    Returns:
      The same indices, reordered.
    """
    if not levels or len(indices) < 2:
        return list(indices)
    groups: dict = {}
    for i in indices:
        groups.setdefault(levels[0][i], []).append(i)
    queues = [round_robin(g, levels[1:]) for g in groups.values()]
    return [q[d] for d in range(max(map(len, queues))) for q in queues if d < len(q)]


def balanced_subset(types: np.ndarray, budget: int, rng: np.random.Generator, spread: list | None = None) -> np.ndarray:
    """Indices of at most ``budget`` candidates, taken round-robin over grasp types (shuffled),
    and within a type round-robin over the groups of ``spread`` (object category, then object),
    so a type's part of the budget covers its categories before any one category's second pick.

    Args:
      types: (N,) Feix id of each candidate.
      budget: the most indices returned.
      rng: shuffles each type's candidates.
      spread: (N,) label arrays, outermost first, or None (a type's candidates in shuffled order).

    Returns:
      Sorted candidate indices.
    """
    by_type = defaultdict(list)
    for i in rng.permutation(len(types)):
        by_type[int(types[i])].append(int(i))
    queues = [round_robin(by_type[t], spread or []) for t in sorted(by_type)]
    out: list[int] = []
    depth = 0
    while len(out) < budget and any(depth < len(q) for q in queues):
        for q in queues:
            if depth < len(q) and len(out) < budget:
                out.append(q[depth])
        depth += 1
    return np.sort(np.array(out, dtype=int))


def make_chunks(object_index: np.ndarray, scale: np.ndarray, max_chunk: int,
                types: np.ndarray | None = None) -> list[np.ndarray]:
    """Candidate indices grouped by (object, scale) — and grasp type if ``types`` is given, so a
    chunk's cost and success belong to one type — split into pieces of at most ``max_chunk``.

    Args:
      object_index: (N,) object of each candidate.
      scale: (N,) its scale.
      max_chunk: the most candidates a chunk holds.
      types: (N,) Feix ids, or None to mix types in a chunk.

    Returns:
      Candidate index arrays, in (object, scale, type) order.
    """
    chunks = []
    types = np.zeros(len(object_index), dtype=int) if types is None else np.asarray(types)
    keys = sorted(set(zip(object_index.tolist(), np.round(scale, 6).tolist(), types.tolist())))
    for o, s, t in keys:
        idx = np.flatnonzero((object_index == o) & (np.round(scale, 6) == s) & (types == t))
        n_pieces = -(-len(idx) // max_chunk)
        chunks.extend(np.array_split(idx, n_pieces))
    return chunks


def interleave_types(chunks: list[np.ndarray], types: np.ndarray, spread: list | None = None) -> list[np.ndarray]:
    """``chunks`` reordered round-robin over grasp types: first every type's first chunk, then
    every type's second, ... The job stops once ``n`` grasps validated, so without this the
    types whose objects come last in the (object, scale) order would never be tried. With
    ``spread`` and chunks of one type each, a type's chunks are themselves taken round-robin over
    its objects' categories (then objects), so its first chunks (the probe) span its categories.

    Args:
      chunks: candidate index arrays.
      types: (N,) Feix id of each candidate.
      spread: (N,) label arrays (:func:`category_levels`), or None (a type's chunks in the
        (object, scale) order).

    Returns:
      The same chunks, reordered.
    """
    rank = []
    if spread is not None and all(len(np.unique(types[c])) == 1 for c in chunks):
        by_type: dict[int, list[int]] = defaultdict(list)
        for i, c in enumerate(chunks):
            by_type[int(types[c[0]])].append(i)
        labels = [[lv[c[0]] for c in chunks] for lv in spread]  # a chunk is one object: its first row's
        rank = [0] * len(chunks)
        for members in by_type.values():
            for r, i in enumerate(round_robin(members, labels)):
                rank[i] = r
    else:
        seen: dict[int, int] = defaultdict(int)
        for c in chunks:
            present = np.unique(types[c]).tolist()
            rank.append(min(seen[t] for t in present))
            for t in present:
                seen[t] += 1
    order = sorted(range(len(chunks)), key=lambda i: (rank[i], i))
    return [chunks[i] for i in order]


# ----------------------------------------------------------------------------------------------
# chunk order and pruning, from the stored shards


def dead_types(store: ShardStore, round_index: int, object_id: str, prune_after: int) -> set[int]:
    """Grasp types whose candidates on object ``object_id`` this round number ``prune_after``
    or more, none validated (from the stored shards; ``prune_after`` 0 = none).

    Chunks run in a fixed order and each is stored before the next starts, so the stored shards
    of a round are exactly those before the current chunk, on a fresh or a resumed run.

    Args:
      store: the job's store.
      round_index: the round.
      object_id: the object.
      prune_after: candidates without a success after which a (type, object) pair is dead.

    Returns:
      The dead Feix ids.
    """
    if not prune_after:
        return set()
    shards = [s for s in store.manifest["shards"]
              if s["round"] == round_index and s["stats"].get("object_id") == object_id]
    return {t for t, (n, ok) in tally(shards, lambda s, t: t).items() if n >= prune_after and ok == 0}


def tally(shards: list[dict], key: Callable) -> dict:
    """[candidates, successes] per ``key(shard, grasp type)`` over the shards' per-type stats.

    Args:
      shards: manifest shard entries.
      key: groups the counts: ``key(shard entry, Feix id)``.

    Returns:
      ``{key: [candidates, successes]}`` (a defaultdict).
    """
    out: dict = defaultdict(lambda: [0, 0])
    for s in shards:
        for t, e in s["stats"]["per_type"].items():
            acc = out[key(s, int(t))]
            acc[0] += e["candidates"]
            acc[1] += e["success"]
    return out


def chunk_object(ctx: JobContext, plan: Plan, chunk_index: int):
    """Returns: the object asset every candidate of chunk ``chunk_index`` of ``plan`` is on."""
    return ctx.objects[int(plan.object_index[plan.chunks[chunk_index][0]])]


def chunk_order(plan: Plan, store: ShardStore, round_index: int, probe_per_type: int, prior: float = 16.0,
                categories: Sequence[str] | None = None):
    """Chunk indices of a round in processing order (a generator: each choice waits for the
    chunks before it to be stored).

    1. Probe: the chunks, in their interleaved order, that give every grasp type its first
       ``probe_per_type`` candidates (coverage); given ``categories``, also each type's first
       chunk on every object category it has candidates on (a chunk holds up to ``max_chunk``
       candidates, so two categories' chunks can fill the probe).
    2. The next ``probe_per_type`` candidates of every type the probe validated none of (a type
       can be rare rather than absent).
    3. The rest one at a time, best estimated success rate first: the rate of the chunk's
       (type, object) so far, shrunk towards its type's rate by ``prior`` candidates (a type that
       holds one object well may fail on the next).

    The job stops at ``n`` validated grasps, so cheap types fill the dataset and a failing one
    costs little. Every choice uses only the stored shards of chunks chosen before it, so a
    resumed job makes the same choices.

    Args:
      plan: the round's plan.
      store: the job's store (read as chunks are stored).
      round_index: the round.
      probe_per_type: candidates per type in each probe step.
      prior: the shrinkage weight (in candidates) of step 3.
      categories: each object's category (``plan.object_index`` indexes it), or None.

    Returns:
      A generator of chunk indices.
    """
    types = [{plan.templates[plan.template_index[i]].feix_id for i in c} for c in plan.chunks]
    objects = [int(plan.object_index[c[0]]) for c in plan.chunks]
    chosen: list[int] = []

    def probe(candidates, wanted, limit, taken, probed_categories=None):
        for c in candidates:
            new_category = probed_categories is not None and any(
                t in wanted and (t, categories[objects[c]]) not in probed_categories for t in types[c])
            if new_category or any(t in wanted and taken[t] < limit for t in types[c]):
                chosen.append(c)
                for i in plan.chunks[c]:
                    taken[plan.templates[plan.template_index[i]].feix_id] += 1
                if probed_categories is not None:
                    probed_categories.update((t, categories[objects[c]]) for t in types[c])
                yield c

    def counts():
        picked = {c: objects[c] for c in chosen}
        shards = [s for s in store.manifest["shards"] if s["round"] == round_index and s["chunk"] in picked]
        return (tally(shards, lambda s, t: t),
                tally(shards, lambda s, t: (t, picked[s["chunk"]])))

    all_types = set().union(*types) if types else set()
    yield from probe(range(len(plan.chunks)), all_types, probe_per_type, defaultdict(int),
                     set() if categories is not None else None)
    by_type, _ = counts()
    failed = {t for t in all_types if by_type[t][1] == 0}
    probed = set(chosen)
    yield from probe([c for c in range(len(plan.chunks)) if c not in probed], failed, probe_per_type,
                     defaultdict(int))

    def estimate(c, by_type, by_pair):
        best = 0.0
        for t in types[c]:
            n_t, ok_t = by_type[t]
            n, ok = by_pair[(t, objects[c])]
            best = max(best, (ok + prior * ok_t / max(n_t, 1)) / (n + prior))
        return best

    rest = [c for c in range(len(plan.chunks)) if c not in set(chosen)]
    while rest:
        by_type, by_pair = counts()
        c = min(rest, key=lambda c: (-estimate(c, by_type, by_pair), c))
        rest.remove(c)
        chosen.append(c)
        yield c



# ----------------------------------------------------------------------------------------------
# type quotas: each grasp type's share of n, growth rounds for the types under it, the fill


def type_share(n: int, types) -> int:
    """Each grasp type's share of a job of ``n`` grasps: ``ceil(n / number of types)``.

    Args:
      n: the job's target.
      types: the grasp types that have candidates (round 0's plan).

    Returns:
      The share (at least 1).
    """
    k = len(set(int(t) for t in types))
    return max(1, -(-int(n) // max(k, 1)))


def plan_types(plan: Plan) -> set[int]:
    """Returns: the Feix ids that have candidates in ``plan``."""
    return {int(plan.templates[t].feix_id) for t in np.unique(plan.template_index)}


def type_counts(store: ShardStore, round_index: int | None = None) -> dict:
    """[candidates, successes] per Feix id over the stored shards (of one round, or all).

    Args:
      store: the job's store.
      round_index: only this round's shards; None = every round's.

    Returns:
      ``{feix id: [candidates, successes]}`` (a defaultdict).
    """
    shards = [s for s in store.manifest["shards"] if round_index is None or s["round"] == round_index]
    return tally(shards, lambda s, t: t)


def category_part(plan: Plan, objects: Sequence, share: int) -> dict[int, int]:
    """Each grasp type's even part of its share per object category: ``ceil(share / k)``, k the
    categories the type has candidates on in ``plan`` (a type on one category: its whole share).

    Args:
      plan: the round's plan.
      objects: the job's objects (``plan.object_index`` indexes them; each has ``category``).
      share: validated grasps per type (:func:`type_share`).

    Returns:
      ``{feix id: validated grasps per category}``.
    """
    cats: dict[int, set] = defaultdict(set)
    for t, o in zip(plan.template_index.tolist(), plan.object_index.tolist()):
        cats[int(plan.templates[t].feix_id)].add(objects[o].category)
    return {t: -(-int(share) // len(c)) for t, c in cats.items()}


def quota_order(plan: Plan, store: ShardStore, round_index: int, probe_per_type: int, share: int,
                max_candidates: int, objects: Sequence | None = None):
    """:func:`chunk_order`'s chunks less those no type under its quota needs: a chunk is skipped
    once its type has ``share`` validated grasps in the job, or ``max_candidates`` candidates
    in this round (a type that validates too few of its candidates to reach its share in the
    round waits for the templates growth makes from its successes). Each choice uses the shards
    stored before it; counts only grow, so a resumed job skips what the first run skipped.

    Given ``objects`` (``spread_categories``), a chunk whose (type, object category) already
    holds the type's :func:`category_part` in the job waits: it runs, under the same quota
    check, once every other chunk of the round has been offered, so the category a type
    validates best on cannot take its whole share while its other categories have untried
    candidates.

    Args:
      plan: the round's plan.
      store: the job's store.
      round_index: the round.
      probe_per_type: as :func:`chunk_order`.
      share: validated grasps per type (:func:`type_share`).
      max_candidates: candidates per type in this round at most.
      objects: the job's objects (with ``id`` and ``category``; ``plan.object_index`` indexes
        them), or None (no category parts).

    Returns:
      A generator of chunk indices.
    """
    def types_of(c):
        return {int(plan.templates[plan.template_index[i]].feix_id) for i in plan.chunks[c]}

    def needed(c):
        job, this_round = type_counts(store), type_counts(store, round_index)
        return any(job[t][1] < share and this_round[t][0] < max_candidates for t in types_of(c))

    part = category_part(plan, objects, share) if objects is not None else None
    category_of = {o.id: o.category for o in objects} if objects is not None else {}
    waiting = []
    for c in chunk_order(plan, store, round_index, probe_per_type,
                         categories=[o.category for o in objects] if objects is not None else None):
        if not needed(c):
            continue
        if part is not None:
            held = tally(store.manifest["shards"], lambda s, t: (t, category_of.get(s["stats"].get("object_id"))))
            category = objects[int(plan.object_index[plan.chunks[c][0]])].category
            if all(held[(t, category)][1] >= part[t] for t in types_of(c)):
                waiting.append(c)
                continue
        yield c
    for c in waiting:
        if needed(c):
            yield c


def growth_round_templates(templates: list, first_new: int, store: ShardStore, share: int, budget: int) -> list[int]:
    """Which templates a growth round aligns: those grown from the previous round
    (``templates[first_new:]``) for the types under their share, all of the type with the fewest
    validated grasps first (ties: the lower Feix id), at most ``budget``.

    Args:
      templates: the round's templates (:func:`~dexfactory.synth.pipeline.round_templates`).
      first_new: where the previous round's grown templates begin.
      store: the job's store.
      share: validated grasps per type (:func:`type_share`).
      budget: the most templates aligned.

    Returns:
      Indices into ``templates``, in that order (empty: no growth round).
    """
    job = type_counts(store)
    new = range(first_new, len(templates))
    types = sorted({int(templates[i].feix_id) for i in new if job[int(templates[i].feix_id)][1] < share},
                   key=lambda t: (job[t][1], t))
    chosen = [i for t in types for i in new if int(templates[i].feix_id) == t]
    return chosen[:max(budget, 0)]


def fill_order(plans: list[Plan], store: ShardStore, object_ids: list[str], prior: float = 16.0):
    """The chunks that fill ``n`` once no growth round is left: every round's chunks not yet
    stored, each choice the best estimated success rate (as :func:`chunk_order` step 3, over the
    whole job), ties to the type with the fewest grasps. The quota phase has already given every
    type its share where its candidates allowed; what is left of n goes where it is cheapest.

    Every choice is a function of the stored shards alone (with the chunks already handed out
    and not yet stored), so a resumed job makes the same ones.

    Args:
      plans: the job's round plans, by round.
      store: the job's store (read as chunks are stored).
      object_ids: the job's object ids (``Plan.object_index`` indexes them).
      prior: the shrinkage weight (in candidates) of the estimate.

    Returns:
      A generator of ``(round, chunk index)``.
    """
    chunk_types = {(p.round, c): {int(p.templates[p.template_index[i]].feix_id) for i in chunk}
                   for p in plans for c, chunk in enumerate(p.chunks)}
    chunk_object = {(p.round, c): object_ids[int(p.object_index[chunk[0]])]
                    for p in plans for c, chunk in enumerate(p.chunks)}
    pending: set = set()
    while True:
        stored = {(s["round"], s["chunk"]) for s in store.manifest["shards"]}
        rest = [k for k in chunk_types if k not in stored and k not in pending]
        if not rest:
            return
        shards = store.manifest["shards"]
        job = tally(shards, lambda s, t: t)
        by_pair = tally(shards, lambda s, t: (t, s["stats"].get("object_id")))

        def score(k):
            best, fewest = 0.0, min(job[t][1] for t in chunk_types[k])
            for t in chunk_types[k]:
                n_t, ok_t = job[t]
                n, ok = by_pair[(t, chunk_object[k])]
                best = max(best, (ok + prior * ok_t / max(n_t, 1)) / (n + prior))
            return (-best, fewest, k)

        k = min(rest, key=score)
        pending.add(k)
        yield k
