"""The synthesis job: rounds of align -> refine -> validate -> tactile -> store -> grow.

Round r uses the base templates plus the templates grown from the validated grasps of rounds
< r. Stage 1 aligns every (template, object) over the object-scale range (scales snapped to
``refine.scale_step``); a type-balanced subset of at most ``candidates_per_round`` survivors
goes on. Candidates are grouped by (object, scale) — one fixed-object refinement scene and one
validation scene each — and processed in chunks of one grasp type (a whole group when
``chunk_by_type`` is off, the mjx default) and at most ``max_chunk`` candidates, in the order
of :func:`chunk_order`; every chunk becomes one shard.

Resumability: everything a round does is a deterministic function of the config, the round
index and the shards already stored (templates grown from stored grasps are rebuilt from the
shards), so a restarted job recomputes round r's plan, skips the chunks the manifest lists and
continues. A chunk that was running when the job died is simply redone.
"""

from __future__ import annotations

import hashlib
import os
import signal
import threading
import time
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import mujoco
import numpy as np

from dexfactory import __version__
from dexfactory.compile_cache import enable_compile_cache
from dexfactory.data.shards import ShardStore, read_shard
from dexfactory.synth.config import SynthConfig
from dexfactory.synth.refine import REJECT_REASONS, RefineInputs, place_hand, refine

CODE_VERSION = __version__


def _seed(*parts) -> int:
    """A stable 63-bit seed from the job seed and a path of labels (round, stage, ...)."""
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
    target_normals: np.ndarray  # (N, K, 3) outward object normals there
    chunks: list[np.ndarray] = field(default_factory=list)  # candidate indices per chunk
    align_seconds: float = 0.0
    aligned: int = 0  # stage-1 candidates optimised
    align_accepted: int = 0


@dataclass
class JobContext:
    """What every round needs: the loaded hand, objects, types, engine and caches."""

    config: SynthConfig
    hand: object
    objects: list
    types: list  # GraspType
    base_templates: list
    backend: object
    preset: object
    tactile_config: object = None
    refine_scenes: dict = field(default_factory=dict)
    validate_scenes: dict = field(default_factory=dict)
    local_contacts: dict = field(default_factory=dict)
    host_pool: object = None  # HostPool for stage 2's per-candidate geometry


def load_context(config: SynthConfig) -> JobContext:
    """Load hand, objects, templates (of the requested types), engine and preset."""
    from dexfactory.randomize import load_preset
    from dexfactory.scene.hands import load_hand
    from dexfactory.scene.objects import load_object_set
    from dexfactory.sim import make_backend
    from dexfactory.synth.templates import load_templates
    from dexfactory.taxonomy import parse_types

    hand = load_hand(config.hand)
    objects = load_object_set(config.objects)
    types = parse_types(config.types)
    templates = load_templates(hand, config.types, generations=0)
    if not templates:
        from dexfactory.errors import ConfigError

        raise ConfigError(f"--types {config.types!r}: hand {hand.name!r} has no templates of these types; "
                          f"see scenes/templates/{hand.name}/")
    backend = make_backend(config.engine, impl=config.impl) if config.engine == "mjx" else make_backend("cpu")
    tactile_config = None
    if config.tactile:
        from dexfactory.tactile.config import TactileConfig

        tactile_config = TactileConfig()
    from dexfactory.synth.hostpool import HostPool, default_workers

    workers = config.host_workers if config.host_workers is not None else default_workers(config.engine)
    return JobContext(config=config, hand=hand, objects=objects, types=types, base_templates=templates,
                      backend=backend, preset=load_preset(config.randomization), tactile_config=tactile_config,
                      host_pool=HostPool(workers))


# ----------------------------------------------------------------------------------------------
# stage 1 + the round plan


def plan_round(ctx: JobContext, round_index: int, templates: list) -> Plan:
    """Align every (template, object) over the scale range; keep a type-balanced candidate set."""
    from dexfactory.synth.align import align, quat_to_mat

    cfg = ctx.config
    t0 = time.perf_counter()
    parts = []
    lo, hi = scale_range(ctx)
    res = align(ctx.hand, templates, ctx.objects, n_seeds=cfg.align_seeds,
                seed=_seed(cfg.seed, round_index, "align") % (2**31), scale_range=(lo, hi), config=cfg.align,
                protocol=cfg.protocol)
    aligned = len(res)
    accepted = int(res.accepted.sum())
    kept = res.subset(res.selected)
    if len(kept):
        root_pos, root_quat = kept.root_pose_in_object()
        R = quat_to_mat(kept.object_quat)  # object -> hand
        # Snap scales to the grid (one refinement/validation scene per scale): the object is
        # rescaled about its origin with the hand held, moving contacts by |s'/s - 1| * r
        # (< 1.5 mm for a 6 cm object at a 0.05 step); stage 2 closes that gap.
        step = cfg.refine.scale_step
        snapped = np.clip(np.round(kept.object_scale / step) * step, lo, hi)
        ratio = snapped / kept.object_scale
        targets = kept.contact_points_object() * ratio[:, None, None]
        normals = -np.einsum("nji,nkj->nki", R, kept.surface_normals)  # inward (hand) -> outward (object)
        parts.append(dict(object_index=kept.object_index, template_index=kept.template_index,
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
    pick = balanced_subset(np.array([templates[t].feix_id for t in cat["template_index"]], dtype=int),
                           cfg.candidates_per_round, np.random.default_rng(_seed(cfg.seed, round_index, "pick")))
    cat = {key: v[pick] for key, v in cat.items()}
    plan = Plan(round=round_index, templates=templates, **cat, align_seconds=time.perf_counter() - t0,
                aligned=aligned, align_accepted=accepted)
    types = np.array([templates[t].feix_id for t in plan.template_index], dtype=int)
    plan.chunks = interleave_types(make_chunks(plan.object_index, plan.scale, cfg.max_chunk,
                                               types if cfg.chunk_by_type else None), types)
    return plan


_PLAN_ARRAYS = ("object_index", "template_index", "scale", "root_pos", "root_quat", "targets", "target_normals")


def plan_path(out_dir: Path, round_index: int) -> Path:
    return Path(out_dir) / "plans" / f"round-{round_index:02d}.npz"


def save_plan(plan: Plan, path: Path, config_hash: str) -> None:
    """Write ``plan`` to ``path`` atomically (a temp file, then a rename)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    sizes = np.array([len(c) for c in plan.chunks], dtype=np.int64)
    flat = np.concatenate(plan.chunks) if plan.chunks else np.zeros(0, dtype=np.int64)
    tmp = path.with_name(path.name + ".tmp.npz")
    np.savez(tmp, **{k: getattr(plan, k) for k in _PLAN_ARRAYS}, chunk_sizes=sizes, chunk_rows=flat,
             config_hash=np.array(config_hash), n_templates=np.array(len(plan.templates)),
             align=np.array([plan.align_seconds, plan.aligned, plan.align_accepted], dtype=float))
    os.replace(tmp, path)


def load_plan(path: Path, round_index: int, templates: list, config_hash: str) -> Plan | None:
    """The plan stored at ``path`` if it belongs to this job and these templates, else None."""
    if not path.exists():
        return None
    try:
        with np.load(path) as z:
            if str(z["config_hash"]) != config_hash or int(z["n_templates"]) != len(templates):
                return None
            arrays = {k: z[k] for k in _PLAN_ARRAYS}
            chunks = np.split(z["chunk_rows"], np.cumsum(z["chunk_sizes"])[:-1]) if len(z["chunk_sizes"]) else []
            align_seconds, aligned, accepted = z["align"]
    except (OSError, KeyError, ValueError):  # unreadable (a disk error, an older layout): plan again
        return None
    return Plan(round=round_index, templates=templates, **arrays, chunks=[c.astype(int) for c in chunks],
                align_seconds=float(align_seconds), aligned=int(aligned), align_accepted=int(accepted))


def plan_or_resume(ctx: JobContext, store: ShardStore, round_index: int, templates: list) -> Plan:
    """Round ``round_index``'s plan: the one stored in the job directory, else stage 1 (stored).

    Stage 1 is deterministic, so this changes no result; it saves a resumed job the alignment
    (a minute a round on a GPU with the 100K sizing) and keeps the chunk list bit-identical
    even where GPU float reductions are not."""
    path = plan_path(store.out_dir, round_index)
    plan = load_plan(path, round_index, templates, store.config_hash)
    if plan is None:
        plan = plan_round(ctx, round_index, templates)
        save_plan(plan, path, store.config_hash)
    return plan


def scale_range(ctx: JobContext) -> tuple[float, float]:
    """The stage-1 object-scale range: the config's, else the preset's ``object_scale``, else 1."""
    if ctx.config.refine.scale_range is not None:
        return tuple(float(x) for x in ctx.config.refine.scale_range)
    r = getattr(ctx.preset, "object_scale", None)
    return (float(r.min), float(r.max)) if r is not None else (1.0, 1.0)


def balanced_subset(types: np.ndarray, budget: int, rng: np.random.Generator) -> np.ndarray:
    """Indices of at most ``budget`` candidates, taken round-robin over grasp types (shuffled)."""
    by_type = defaultdict(list)
    for i in rng.permutation(len(types)):
        by_type[int(types[i])].append(int(i))
    queues = [by_type[t] for t in sorted(by_type)]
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
    chunk's cost and success belong to one type — split into pieces of at most ``max_chunk``."""
    chunks = []
    types = np.zeros(len(object_index), dtype=int) if types is None else np.asarray(types)
    keys = sorted(set(zip(object_index.tolist(), np.round(scale, 6).tolist(), types.tolist())))
    for o, s, t in keys:
        idx = np.flatnonzero((object_index == o) & (np.round(scale, 6) == s) & (types == t))
        n_pieces = -(-len(idx) // max_chunk)
        chunks.extend(np.array_split(idx, n_pieces))
    return chunks


def interleave_types(chunks: list[np.ndarray], types: np.ndarray) -> list[np.ndarray]:
    """``chunks`` reordered round-robin over grasp types: first every type's first chunk, then
    every type's second, ... The job stops once ``n`` grasps validated, so without this the
    types whose objects come last in the (object, scale) order would never be tried."""
    seen: dict[int, int] = defaultdict(int)
    rank = []
    for c in chunks:
        present = np.unique(types[c]).tolist()
        rank.append(min(seen[t] for t in present))
        for t in present:
            seen[t] += 1
    order = sorted(range(len(chunks)), key=lambda i: (rank[i], i))
    return [chunks[i] for i in order]


# ----------------------------------------------------------------------------------------------
# stage 2, validation, tactile -> grasp rows


def _refine_scene(ctx: JobContext, obj, scale: float):
    from dexfactory.scene.assemble import assemble

    key = (obj.id, round(scale, 6))
    if key not in ctx.refine_scenes:
        ctx.refine_scenes[key] = assemble(ctx.hand, obj, scale=scale, object_joint="fixed",
                                          physics=ctx.config.protocol.physics)
    return ctx.refine_scenes[key]


def _template_local_contacts(ctx: JobContext, scene, template) -> tuple[np.ndarray, np.ndarray]:
    """Template contacts as (body id, point in that body's frame) at the template's q."""
    key = (id(template), scene.model.nbody)
    if key not in ctx.local_contacts:
        m = scene.model
        d = mujoco.MjData(m)
        place_hand(scene, d, np.zeros(3), np.array([1.0, 0.0, 0.0, 0.0]), np.asarray(template.q))
        bodies, local = [], []
        for c in template.contacts:
            b = scene.body_id(c.body)
            R = d.xmat[b].reshape(3, 3)
            bodies.append(b)
            local.append(R.T @ (np.asarray(c.point, dtype=float) - d.xpos[b]))
        ctx.local_contacts[key] = (np.array(bodies, dtype=int), np.array(local, dtype=float).reshape(-1, 3))
    return ctx.local_contacts[key]


def refine_inputs(ctx: JobContext, scene, plan: Plan, idx: np.ndarray):
    """Stage-2 inputs of candidates ``idx`` (all on ``scene``'s object and scale)."""
    from dexfactory.synth.refine import group_bits, scene_info

    info = scene_info(scene)
    k = plan.targets.shape[1]
    n = len(idx)
    body = np.full((n, k), -1, dtype=int)
    local = np.zeros((n, k, 3))
    q = np.zeros((n, ctx.hand.dof))
    req = np.zeros(n, dtype=np.int64)
    for row, i in enumerate(idx):
        tpl = plan.templates[plan.template_index[i]]
        b, p = _template_local_contacts(ctx, scene, tpl)
        body[row, : len(b)] = b
        local[row, : len(b)] = p
        q[row] = tpl.q
        req[row] = group_bits(info, tpl.required_groups)
    return RefineInputs(root_pos=plan.root_pos[idx], root_quat=plan.root_quat[idx], q=q, contact_body=body,
                        contact_local=local, required_bits=req, targets=plan.targets[idx],
                        target_normals=plan.target_normals[idx])


def tactile_frames(ctx: JobContext, scene, root_pos, root_quat, q) -> tuple[np.ndarray, np.ndarray]:
    """Tactile depth (N, S, H, W) and contact maps at joint pose ``q`` (the squeeze: pads pressed in)."""
    from dexfactory.sim.schedule import padded_batches
    from dexfactory.tactile.geometry import object_arrays
    from dexfactory.tactile.mujoco_io import pad_poses, sensor_specs
    from dexfactory.tactile.render import render_batch

    cfg = ctx.tactile_config
    sensors = sensor_specs(ctx.hand)
    n = len(q)
    if n == 0:
        return (np.zeros((0, len(sensors), cfg.height, cfg.width), np.float32),
                np.zeros((0, len(sensors), cfg.height, cfg.width), bool))
    m = scene.model
    d = mujoco.MjData(m)
    pos = np.zeros((n, len(sensors), 3))
    quat = np.zeros((n, len(sensors), 4))
    for i in range(n):
        place_hand(scene, d, root_pos[i], root_quat[i], q[i])
        pos[i], quat[i] = pad_poses(m, d, sensors)
    # Padded batches of 64, 256 or slices of 1,024 rows: each new size costs a compile (seconds
    # on a GPU), and chunk sizes vary.
    obj = object_arrays(scene.obj, scene.scale, min_counts=_tactile_counts(ctx))
    pad_size = np.stack([s.size for s in sensors])
    thickness = np.array([s.thickness for s in sensors])
    depth, contact = [], []
    for idx, keep in padded_batches(n, 64, 1024):
        rows = len(idx)
        frame = render_batch(pos[idx], quat[idx], np.zeros((rows, 3)), np.tile([1.0, 0, 0, 0], (rows, 1)), obj, cfg,
                             pad_size=pad_size, thickness=thickness)
        depth.append(np.asarray(frame.depth)[:keep])
        contact.append(np.asarray(frame.contact)[:keep])
    return np.concatenate(depth), np.concatenate(contact)


def _tactile_counts(ctx: JobContext) -> dict:
    """Part counts padded to the largest object of the set: one tactile compile for all objects."""
    if "_tactile_counts" not in ctx.local_contacts:
        from dexfactory.tactile.geometry import _group_counts, object_arrays

        counts: dict[str, int] = {}
        for obj in ctx.objects:
            for key, v in _group_counts(object_arrays(obj, 1.0)).items():
                counts[key] = max(counts.get(key, 0), v)
        ctx.local_contacts["_tactile_counts"] = counts
    return ctx.local_contacts["_tactile_counts"]


def dead_types(store: ShardStore, round_index: int, object_id: str, prune_after: int) -> set[int]:
    """Grasp types whose candidates on object ``object_id`` this round number ``prune_after``
    or more, none validated (from the stored shards; ``prune_after`` 0 = none).

    Chunks run in a fixed order and each is stored before the next starts, so the stored shards
    of a round are exactly those before the current chunk, on a fresh or a resumed run."""
    if not prune_after:
        return set()
    shards = [s for s in store.manifest["shards"]
              if s["round"] == round_index and s["stats"].get("object_id") == object_id]
    return {t for t, (n, ok) in tally(shards, lambda s, t: t).items() if n >= prune_after and ok == 0}


def tally(shards: list[dict], key: Callable) -> dict:
    """[candidates, successes] per ``key(shard, grasp type)`` over the shards' per-type stats."""
    out: dict = defaultdict(lambda: [0, 0])
    for s in shards:
        for t, e in s["stats"]["per_type"].items():
            acc = out[key(s, int(t))]
            acc[0] += e["candidates"]
            acc[1] += e["success"]
    return out


def chunk_object(ctx: JobContext, plan: Plan, chunk_index: int):
    """The object every candidate of chunk ``chunk_index`` is on."""
    return ctx.objects[int(plan.object_index[plan.chunks[chunk_index][0]])]


def process_chunk(ctx: JobContext, plan: Plan, chunk_index: int, skip_types: set[int] = frozenset()
                  ) -> tuple[dict, dict, dict]:
    """Refine, validate and render one chunk (less the candidates of ``skip_types``); returns
    (columns, params, stats) for its shard."""
    from dexfactory.validate.disturbance import Grasps, disturbance_test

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
    timings = {}
    t = time.perf_counter()
    inputs = refine_inputs(ctx, scene, plan, idx)
    ref = refine(scene, ctx.backend, inputs, cfg.refine, pool=ctx.host_pool, defer_q1=True)
    timings["refine_s"] = time.perf_counter() - t
    acc = np.flatnonzero(ref.accepted)

    t = time.perf_counter()
    if len(acc):
        grasps = Grasps(root_pos=ref.root_pos[acc], root_quat=ref.root_quat[acc],
                        pregrasp_q=ref.pregrasp_q[acc], grasp_q=ref.grasp_q[acc], squeeze_q=ref.squeeze_q[acc],
                        object_scale=np.full(len(acc), scale))
        val = disturbance_test(ctx.hand, obj, grasps, engine=ctx.backend, replicas=cfg.replicas,
                               randomization=ctx.preset, seed=_seed(cfg.seed, plan.round, chunk_index, "validate") % (2**31),
                               scene_cache=ctx.validate_scenes, protocol=cfg.protocol)
        val_steps = val.steps
    else:
        val, val_steps = None, 0
    ref.finish()  # Q1 hulls, computed on threads during validation
    timings["validate_s"] = time.perf_counter() - t

    t = time.perf_counter()
    if cfg.tactile:
        depth, contact = tactile_frames(ctx, scene, ref.root_pos[acc], ref.root_quat[acc], ref.squeeze_q[acc])
    else:
        depth = np.zeros((len(acc), 0, 0, 0), np.float32)
        contact = np.zeros((len(acc), 0, 0, 0), bool)
    timings["tactile_s"] = time.perf_counter() - t

    n = len(acc)
    from dexfactory.synth.templates import template_id

    tids = [template_id(plan.templates[plan.template_index[idx[i]]]) for i in acc]
    gens = [plan.templates[plan.template_index[idx[i]]].generation for i in acc]
    body_names = np.array([mujoco.mj_id2name(scene.model, mujoco.mjtObj.mjOBJ_BODY, int(b)) or "" if b >= 0 else ""
                           for b in ref.contact_body[acc].ravel()], dtype=object).reshape(n, -1) if n else np.zeros((0, ref.contact_body.shape[1]), dtype=str)
    cols = {
        "hand": np.array([ctx.hand.name] * n),
        "object_id": np.array([obj.id] * n),
        "object_category": np.array([obj.category] * n),
        "object_scale": np.full(n, scale),
        "grasp_type": types[acc],
        "root_pos": ref.root_pos[acc],
        "root_quat": ref.root_quat[acc],
        "pregrasp_q": ref.pregrasp_q[acc],
        "grasp_q": ref.grasp_q[acc],
        "squeeze_q": ref.squeeze_q[acc],
        "success": val.success if val else np.zeros(0, bool),
        "soft_success": val.soft_success if val else np.zeros(0),
        "disp": np.where(np.isfinite(val.disp), val.disp, 1e3) if val else np.zeros((0, 6)),
        "rot_deg": np.where(np.isfinite(val.rot_deg), val.rot_deg, 1e3) if val else np.zeros((0, 6)),
        "q1": ref.q1[acc],
        "n_contacts": ref.n_contacts[acc],
        "finger_contacts": ref.finger_contacts[acc],
        "max_penetration": ref.max_penetration[acc],
        "qp_residual": ref.qp_residual[acc],
        "tactile_depth": depth,
        "tactile_contact": contact,
        "seed": np.full(n, cfg.seed, dtype=np.int64),
        "template_id": np.array(tids, dtype=str) if n else np.zeros(0, dtype=str),
        "generation": np.array(gens, dtype=np.int32),
        "code_version": np.array([CODE_VERSION] * n),
        # extensions: measured contacts (hand root frame) for template growth, pregrasp clearance
        "contact_body": body_names.astype(str),
        "contact_pos": ref.contact_pos[acc],
        "contact_normal": ref.contact_normal[acc],
        "pregrasp_clearance": ref.pregrasp_clearance[acc],
        "replica_success": val.replica_success if val else np.zeros((0, cfg.replicas), bool),
    }
    params = dict(val.params) if val else {}
    stats = chunk_stats(types, ref.reason, acc, val, timings)
    if skipped:
        stats["skipped"] = skipped  # per type: candidates of dead (type, object) pairs not run
    stats["steps"] = int(ref.physics_steps * len(idx) + val_steps)
    stats["object_id"] = obj.id
    stats["scale"] = scale
    return cols, params, stats


def chunk_stats(types, reason, acc, val, timings) -> dict:
    """Per-type counts of one chunk: candidates, stage-2 survivors, validated successes."""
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


def chunk_order(plan: Plan, store: ShardStore, round_index: int, probe_per_type: int, prior: float = 16.0):
    """Chunk indices of a round in processing order (a generator: each choice waits for the
    chunks before it to be stored).

    1. Probe: the chunks, in their interleaved order, that give every grasp type its first
       ``probe_per_type`` candidates (coverage).
    2. The next ``probe_per_type`` candidates of every type the probe validated none of (a type
       can be rare rather than absent).
    3. The rest one at a time, best estimated success rate first: the rate of the chunk's
       (type, object) so far, shrunk towards its type's rate by ``prior`` candidates (a type that
       holds one object well may fail on the next).

    The job stops at ``n`` validated grasps, so cheap types fill the dataset and a failing one
    costs little. Every choice uses only the stored shards of chunks chosen before it, so a
    resumed job makes the same choices.
    """
    types = [{plan.templates[plan.template_index[i]].feix_id for i in c} for c in plan.chunks]
    objects = [int(plan.object_index[c[0]]) for c in plan.chunks]
    chosen: list[int] = []

    def probe(candidates, wanted, limit, taken):
        for c in candidates:
            if any(t in wanted and taken[t] < limit for t in types[c]):
                chosen.append(c)
                for i in plan.chunks[c]:
                    taken[plan.templates[plan.template_index[i]].feix_id] += 1
                yield c

    def counts():
        picked = {c: objects[c] for c in chosen}
        shards = [s for s in store.manifest["shards"] if s["round"] == round_index and s["chunk"] in picked]
        return (tally(shards, lambda s, t: t),
                tally(shards, lambda s, t: (t, picked[s["chunk"]])))

    all_types = set().union(*types) if types else set()
    yield from probe(range(len(plan.chunks)), all_types, probe_per_type, defaultdict(int))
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
# template growth from stored grasps


def templates_for_round(ctx: JobContext, store: ShardStore, round_index: int) -> list:
    """Base templates plus those grown from the validated grasps of rounds < ``round_index``."""
    from dexfactory.synth.growth import grow

    templates = list(ctx.base_templates)
    if not ctx.config.growth.enabled:
        return templates
    for r in range(round_index):
        rows = _round_rows(store, r)
        templates = templates + grow(ctx.hand, templates, rows, round_index=r, config=ctx.config.growth,
                                     seed=_seed(ctx.config.seed, r, "grow"))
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
    """
    from dexfactory.synth.report import write_report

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
