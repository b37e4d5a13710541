"""``dexfactory episodes``: N sim demonstration episodes from a synthesis job's validated grasps.

Episode ``i`` is ``ep-iiiii.h5``: the i-th grasp of a fixed round-robin order over grasp types
(each type's validated grasps shuffled by the seed; grasps repeat with fresh draws once all
are used), rolled out with randomisation draw ``default_rng([seed, i])``. The order does not
depend on N, so a resumed or extended job makes the same episodes. Episodes run in a process
pool (one episode per task: plain MuJoCo, one core each), sorted by object so that a worker
builds each scene, frame renderer and tactile compile once; each is written atomically by the
episode writer, and ``episodes.json`` (rewritten atomically after each one) records the
job's source, config, every finished episode and each run's rate (``runs``: start, workers,
episodes written, seconds). A rerun skips the episodes already on disk.
"""

from __future__ import annotations

import copy
import json
import os
import time
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from datetime import datetime, timezone
from multiprocessing import get_context
from pathlib import Path

import numpy as np

from dexfactory.data.episodes import PARTIAL_SUFFIX, NormBounds, list_episodes, write_sidecar
from dexfactory.data.integrity import CHECKSUM, verify_shard_checksum
from dexfactory.data.shards import MANIFEST, load_manifest, open_grasps
from dexfactory.episodes.config import EpisodeConfig
from dexfactory.errors import DataError, DexfactoryError

JOB_FILE = "episodes.json"
JOB_FORMAT = "dexfactory-episodes-job"
GRASP_FIELDS = ("root_pos", "root_quat", "pregrasp_q", "grasp_q", "squeeze_q", "object_scale")
PROVENANCE_FIELDS = ("template_id", "seed", "generation", "code_version", "soft_success", "q1")


@dataclass
class GraspSource:
    """The validated grasps of a job, with the shard and row each came from."""

    run: Path
    object_set: str
    hand: str
    rows: dict[str, np.ndarray]  # column -> (N, ...) over validated grasps
    ids: list[str]  # "<shard file>:<row>"

    def __len__(self) -> int:
        return len(self.ids)


def load_grasp_source(run: str | Path) -> GraspSource:
    """Read a synthesis job's validated grasps (``open_grasps`` per shard, so every row keeps its id).

    Args:
      run: a job directory (``manifest.json`` + shards).

    Returns:
      The validated grasps and where they came from.
    """
    run = Path(run)
    if not (run / MANIFEST).exists():
        raise DataError(f"{run}: no {MANIFEST}; pass a synthesis job directory (dexfactory synth --out DIR)")
    manifest = load_manifest(run)
    object_set = str(manifest.get("config", {}).get("objects", "household"))
    parts, ids = [], []
    for shard in manifest["shards"]:
        if not shard["file"]:
            continue
        verify_shard_checksum(run / shard["file"], shard.get(CHECKSUM))  # read shard by shard: check each
        table = open_grasps(run / shard["file"])
        ok = np.flatnonzero(table["success"].astype(bool))
        parts.append({k: table[k][ok] for k in table.columns})
        ids += [f"{shard['file']}:{r}" for r in ok]
    if not ids:
        raise DataError(f"{run}: no validated grasps (success = True) to roll out; run or extend the synthesis job")
    rows = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    hands = sorted(set(map(str, rows["hand"])))
    if len(hands) != 1:
        raise DataError(f"{run}: grasps of several hands {hands}; one episode directory holds one hand")
    return GraspSource(run, object_set, hands[0], rows, ids)


def plan_episodes(grasp_type: np.ndarray, n: int, seed: int = 0) -> np.ndarray:
    """Grasp row of each of ``n`` episodes: round-robin over grasp types, seeded shuffle per type.

    Args:
      grasp_type: (N,) Feix id of each validated grasp.
      n: episodes to plan.
      seed: shuffle seed.

    Returns:
      (n,) row indices; a prefix of the plan for any larger ``n``.
    """
    rng = np.random.default_rng(seed)
    by_type = [rng.permutation(np.flatnonzero(grasp_type == t)) for t in np.unique(grasp_type)]
    order = rng.permutation(len(by_type))
    out: list[int] = []
    depth = 0
    while len(out) < n:
        for t in order:
            rows = by_type[t]
            out.append(int(rows[depth % len(rows)]))
            if len(out) == n:
                break
        depth += 1
    return np.asarray(out, dtype=int)


def _plain(v):
    """A row value as JSON-able Python (tasks cross process boundaries and land in metadata)."""
    return v.tolist() if isinstance(v, np.ndarray) else v.item() if isinstance(v, np.generic) else v


def episode_name(i: int) -> str:
    return f"ep-{i:05d}.h5"


def tactile_counts(object_set: str, object_ids) -> dict[str, int]:
    """The largest tactile part counts over ``object_ids``: one tactile-renderer shape for the job.

    Args:
      object_set: the objects' set.
      object_ids: the objects the job rolls out.

    Returns:
      ``object_arrays`` ``min_counts`` (padding rows are masked: frames are unchanged).
    """
    from dexfactory.scene.objects import get_object
    from dexfactory.tactile import object_arrays
    from dexfactory.tactile.geometry import group_counts

    out: dict[str, int] = {}
    for object_id in sorted(set(map(str, object_ids))):
        for k, v in group_counts(object_arrays(get_object(object_id, set=object_set))).items():
            out[k] = max(out.get(k, 0), v)
    return out


# ------------------------------------------------------------------ worker (one process per core)
_WORKER_CACHE: dict = {}
#: Scenes (each with a GL context) a worker keeps; tasks come sorted by object, so few are needed.
_WORKER_SCENES = 4


def _scene(hand_name: str, object_set: str, object_id: str, scale: float, config: EpisodeConfig):
    """The tabletop scene of (object, scale) and its frame renderer (None without cameras), built once per worker."""
    from dexfactory.episodes.rollout import FrameRenderer
    from dexfactory.scene.hands import load_hand
    from dexfactory.scene.objects import get_object
    from dexfactory.validate.lift import tabletop_physics, tabletop_scene

    key = (hand_name, object_set, object_id, round(scale, 6), config.timestep, config.width, config.height,
           bool(config.cameras))
    if key not in _WORKER_CACHE:
        while len(_WORKER_CACHE) >= _WORKER_SCENES:  # oldest first (dicts keep insertion order)
            _, old_renderer = _WORKER_CACHE.pop(next(iter(_WORKER_CACHE)))
            if old_renderer is not None:
                old_renderer.close()
        hand = load_hand(hand_name)
        scene = tabletop_scene(hand, get_object(object_id, set=object_set), scale, tabletop_physics(timestep=config.timestep))
        renderer = None
        if config.cameras:
            model = copy.deepcopy(scene.model)  # the offscreen buffer size is the context's, not the scene's
            model.vis.global_.offwidth = max(model.vis.global_.offwidth, config.width)
            model.vis.global_.offheight = max(model.vis.global_.offheight, config.height)
            renderer = FrameRenderer(model, config.width, config.height)
        _WORKER_CACHE[key] = (scene, renderer)
    return _WORKER_CACHE[key]


def roll_and_write(task: dict) -> dict:
    """Roll out and write one episode (runs in a worker process). Returns its summary."""
    from dexfactory.data.episodes import write_episode
    from dexfactory.episodes.rollout import roll_episode
    from dexfactory.randomize import draw, load_preset
    from dexfactory.validate.disturbance import Grasps

    t0 = time.perf_counter()
    config = EpisodeConfig.model_validate(task["config"])
    g = task["grasp"]
    scene, renderer = _scene(task["hand"], task["object_set"], g["object_id"], float(g["object_scale"]), config)
    grasp = Grasps(*(np.asarray(g[k], float)[None] for k in GRASP_FIELDS[:5]), object_scale=float(g["object_scale"]))
    grasp.root_quat /= np.linalg.norm(grasp.root_quat, axis=1, keepdims=True)
    rng = np.random.default_rng([config.seed, task["index"]])
    params = draw(load_preset(config.randomization), 1, rng, friction=scene.physics.friction[0],
                  object_mass=scene.obj.mass)
    meta = {"grasp_type": int(g["grasp_type"]), "grasp_name": task["grasp_name"], "episode_index": task["index"],
            "episode_seed": [config.seed, task["index"]], "randomization_preset": config.randomization,
            "grasp": {"run": task["run"], "id": task["grasp_id"], "validated": True,
                      **{k: g[k] for k in PROVENANCE_FIELDS if k in g}}}
    data = roll_episode(scene, grasp, params, config, rng, meta, renderer=renderer,
                        tactile_counts=task.get("tactile_counts"))
    path = Path(task["path"])
    bounds = NormBounds.from_hand(scene.hand)
    try:
        write_episode(path, data, bounds)
    finally:
        path.with_name(path.name + PARTIAL_SUFFIX).unlink(missing_ok=True)  # a failed write leaves nothing
    return {"file": path.name, "grasp": task["grasp_id"], "grasp_type": int(g["grasp_type"]),
            "object_id": g["object_id"], "success": bool(data.metadata["success"]),
            "seconds": round(time.perf_counter() - t0, 2)}


# ------------------------------------------------------------------ the job
@dataclass
class EpisodesSummary:
    out: Path
    n: int
    written: int  # this run
    skipped: int  # already complete on disk
    failed: list[str] = field(default_factory=list)
    successes: int = 0  # over all listed episodes
    seconds: float = 0.0

    @property
    def episodes_per_minute(self) -> float:
        return 60.0 * self.written / self.seconds if self.seconds > 0 else 0.0


def _read_job(out: Path) -> dict | None:
    path = out / JOB_FILE
    if not path.exists():
        return None
    try:
        doc = json.loads(path.read_text())
    except ValueError as exc:
        raise DataError(f"{path}: not JSON ({exc}); delete it to start the episode job again") from exc
    if doc.get("format") != JOB_FORMAT:
        raise DataError(f"{path}: not a dexfactory episode job file")
    return doc


def _write_job(out: Path, doc: dict) -> None:
    tmp = out / (JOB_FILE + PARTIAL_SUFFIX)
    tmp.write_text(json.dumps(doc, indent=1))
    os.replace(tmp, out / JOB_FILE)


def run_episodes(run: str | Path, out: str | Path, n: int, config: EpisodeConfig | None = None, *,
                 workers: int | None = None, progress: Callable[[str, dict], None] | None = None,
                 ray: str | None = None) -> EpisodesSummary:
    """Write ``n`` sim episodes of ``run``'s validated grasps to ``out`` (resumable).

    Args:
      run: a synthesis job directory.
      out: the episode directory (episodes, ``normalization.json``, ``episodes.json``); with
        ``ray``, on a filesystem every worker node sees (workers write the episode files).
      n: episodes wanted in ``out`` in all (those already there are skipped).
      config: rollout config (defaults: 20 Hz, 640x480 overview + wrist with depth, preset "default").
      workers: processes (default: every core; 1 runs in this process); ignored with ``ray``.
      progress: ``progress(event, info)`` with events "start", "episode", "failed", and with
        ``ray`` "cluster" (workers, nodes, cpus, gpus) first.
      ray: a Ray cluster address (``auto``, ``HOST:PORT``, ``local[:N]``): the episodes run as
        work units on one worker per CPU of the cluster (:mod:`dexfactory.episodes.distributed`);
        the files are those of the run without it.

    Returns:
      What this run wrote and skipped, and the success count over the directory.
    """
    from dexfactory.scene.hands import load_hand
    from dexfactory.taxonomy import grasp_type as feix

    t0 = time.perf_counter()
    config = config or EpisodeConfig()
    out = Path(out)
    src = load_grasp_source(run)
    # Every input before --out is touched: the hand, and the preset the workers draw from.
    from dexfactory.randomize import load_preset

    hand = load_hand(src.hand)
    load_preset(config.randomization)
    if ray:  # and the cluster (no Ray, no cluster there, no matching token: one error, --out untouched)
        from dexfactory.cluster import connect

        connect(ray)
    out.mkdir(parents=True, exist_ok=True)
    job = _read_job(out)
    run_text = str(Path(run).resolve())
    if job is not None and (job["config_hash"] != config.digest() or job["source"] != run_text):
        raise DataError(f"{out / JOB_FILE}: this directory holds episodes of {job['source']} with config "
                        f"{job['config_hash']}; this run is {run_text} with config {config.digest()}. "
                        "Use another --out, or the same source and config to resume")
    job = job or {"format": JOB_FORMAT, "source": run_text, "config_hash": config.digest(),
                  "config": config.model_dump(mode="json"), "hand": src.hand, "episodes": {}}
    write_sidecar(out, NormBounds.from_hand(hand))  # before the workers: they only compare
    for stale in out.glob("*.h5" + PARTIAL_SUFFIX):  # a killed run's unfinished episodes start over
        stale.unlink()
    done = {p.name for p in list_episodes(out)}
    plan = plan_episodes(src.rows["grasp_type"], n, config.seed)
    counts = tactile_counts(src.object_set, src.rows["object_id"][plan]) if len(plan) else {}
    target = out.resolve() if ray else out  # Ray workers may run in another directory
    tasks = []
    for i, row in enumerate(plan):
        name = episode_name(i)
        if name in done:
            continue
        g = {k: _plain(v[row]) for k, v in src.rows.items() if k not in ("tactile_depth", "tactile_contact")}
        tasks.append({"index": i, "path": str(target / name), "grasp": g, "grasp_id": src.ids[row], "run": run_text,
                      "hand": src.hand, "object_set": src.object_set, "config": config.model_dump(mode="json"),
                      "grasp_name": feix(int(g["grasp_type"])).name, "tactile_counts": counts})
    # grouped by object: a worker reuses its scene and renderer (an episode does not depend on the order)
    tasks.sort(key=lambda t: (t["grasp"]["object_id"], round(float(t["grasp"]["object_scale"]), 6), t["index"]))
    summary = EpisodesSummary(out, n, 0, n - len(tasks))
    pool = None
    if ray and tasks:
        from dexfactory.episodes.distributed import EpisodePool

        pool = EpisodePool(ray, notify=(lambda event, **info: progress(event, info)) if progress else None)
        workers = len(pool.workers)
    if progress:
        progress("start", {"total": n, "skipped": summary.skipped, "todo": len(tasks)})

    workers = workers or os.cpu_count() or 1
    # this run's rate, kept current so that a killed run still records it
    run_log = {"started_utc": datetime.now(timezone.utc).isoformat(timespec="seconds"), "workers": workers,
               "todo": len(tasks), "written": 0, "seconds": 0.0}
    if ray:
        run_log["ray"] = ray
    job.setdefault("runs", []).append(run_log)

    def finished(result: dict) -> None:
        job["episodes"][result["file"]] = result
        run_log["written"] += 1
        run_log["seconds"] = round(time.perf_counter() - t0, 1)
        _write_job(out, job)
        summary.written += 1
        if progress:
            progress("episode", result)

    def failed(task: dict, error: str) -> None:
        summary.failed.append(f"{Path(task['path']).name} ({task['grasp_id']}): {error}")
        if progress:
            progress("failed", {"file": Path(task["path"]).name, "error": error})

    _write_job(out, job)
    if pool is not None:
        results = pool.run(tasks)
    elif workers == 1 or len(tasks) <= 1:
        results = _in_process(tasks)
    else:
        results = _in_pool(tasks, workers)
    try:
        for task, result, error in results:
            if error is None:
                finished(result)
            else:
                failed(task, error)
    finally:
        if pool is not None:
            pool.close()
    listed = {p.name for p in list_episodes(out)}
    summary.successes = sum(1 for k, v in job["episodes"].items() if k in listed and v["success"])
    summary.seconds = time.perf_counter() - t0
    return summary


def _in_process(tasks: list[dict]):
    """Roll out ``tasks`` here; yields ``(task, summary, None)`` or ``(task, None, error)``."""
    for task in tasks:
        try:
            yield task, roll_and_write(task), None
        except DexfactoryError as exc:  # one bad grasp (diverged physics) does not stop the job
            yield task, None, str(exc)


def _in_pool(tasks: list[dict], workers: int):
    """Roll out ``tasks`` in a process pool; yields as :func:`_in_process`, as each finishes."""
    # spawn: the parent may hold JAX / GL state that must not be forked
    with ProcessPoolExecutor(max_workers=min(workers, len(tasks)), mp_context=get_context("spawn")) as pool:
        pending = {pool.submit(roll_and_write, t): t for t in tasks}
        try:
            while pending:
                ready, _ = wait(pending, return_when=FIRST_COMPLETED)
                for fut in ready:
                    task = pending.pop(fut)
                    exc = fut.exception()
                    if exc is None:
                        yield task, fut.result(), None
                    elif isinstance(exc, DexfactoryError):
                        yield task, None, str(exc)
                    else:
                        raise exc
        except KeyboardInterrupt:  # Ctrl-C: queued episodes are cancelled; those already handed to a worker end atomically
            pool.shutdown(wait=True, cancel_futures=True)
            for fut, task in pending.items():
                if fut.done() and not fut.cancelled() and fut.exception() is None:
                    yield task, fut.result(), None
            raise
        except GeneratorExit:  # the caller stopped reading (its own Ctrl-C): queued episodes are cancelled
            pool.shutdown(wait=True, cancel_futures=True)
            raise
