"""The synthesis job over a Ray cluster: the same job, its waves computed by workers.

The job (:func:`dexfactory.synth.pipeline.run_job`) decides what to run in waves: stage 1
plans a round, then chunks are gathered in their order until ``batch_candidates`` candidates
wait, each with the (type, object) pairs pruned by the results stored before the wave; the wave
is computed, its chunks stored in order, and only then is the next wave decided. Nothing a
wave computes depends on where it runs, so :class:`RayExecutor` splits each wave into units
(runs of consecutive chunks) and runs them on a pool of workers, one per slot of the cluster
(a CPU, or a GPU for an mjx job). The driver runs stage 1, decides the waves, and is the only
writer of shards and manifest: workers send their chunks' columns back through Ray's object
store (a few hundred kB per chunk), so a shared filesystem is needed only for the inputs.

**Equivalence.** For a given config, ``synth --ray`` stores the same shards, in the same
order, with the same rows as ``synth`` with that config in one process (per-chunk timing
statistics aside). On the cpu engine the rows are equal bit for bit; on mjx, up to the engine's
batch composition (a world's physics does not read other worlds, but the padded batch sizes
differ). A config with ``batch_candidates: 0`` has one-chunk waves, so nothing would run in
parallel: ``--ray`` then sets ``batch_candidates`` (which enters the config hash), and the
single-process equivalent is the job with that value.

**Faults** (:mod:`dexfactory.cluster`, the one pool behind every ``--ray``): a worker that
dies (killed, out of memory, node lost) is restarted by Ray and its unit run again; the driver
stores a chunk once, when its unit returns, so nothing is lost or stored twice. A unit that
raises is retried ``retries`` times, then the job stops with the unit's error
(:class:`UnitFailed`); what was stored stays, and rerunning the command resumes, as it does
after the driver itself is killed.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from dexfactory.cluster import UnitFailed, WorkerPool, cluster_resources, connect, split_runs
from dexfactory.synth.config import SynthConfig

__all__ = ["DEFAULT_RAY_WAVE", "RayExecutor", "UnitFailed", "ray_config", "split_wave"]

# A wave for --ray when the config has none: enough chunks of the cpu sizing to keep a few
# workers busy, few enough that pruning still sees results often.
DEFAULT_RAY_WAVE = 1024


def ray_config(config: SynthConfig) -> SynthConfig:
    """The config a Ray run uses: waves of ``batch_candidates`` (set when 0), input paths absolute.

    Args:
      config: the job config as given.

    Returns:
      The config the driver and every worker run (its hash names the job directory).
    """
    update = {}
    if config.batch_candidates == 0:
        update["batch_candidates"] = DEFAULT_RAY_WAVE
    for field in ("hand", "objects", "randomization"):  # workers may start in another directory
        value = getattr(config, field)
        if isinstance(value, str) and value and Path(value).exists():
            update[field] = str(Path(value).resolve())
    return config.model_copy(update=update)


def split_wave(requests: list, sizes: list[int], units: int) -> list[list]:
    """Consecutive runs of a wave's ``requests`` with about equal candidate counts.

    Args:
      requests: the wave's ``(chunk, skip types)`` in job order.
      sizes: candidates per request.
      units: how many runs at most.

    Returns:
      Non-empty runs, in order, covering ``requests`` (:func:`dexfactory.cluster.split_runs`).
    """
    return split_runs(requests, sizes, units)


def _worker_class(ray):
    @ray.remote
    class UnitWorker:
        """One slot's job context (hand, objects, engine, compiled programs), kept across units."""

        def __init__(self, config_json: dict):
            from dexfactory.synth.context import load_context

            # One worker per core: stage 2's geometry runs in the worker's own process.
            cfg = SynthConfig.model_validate(config_json).model_copy(update={"host_workers": 0})
            self.ctx = load_context(cfg)

        def run(self, plan, requests):
            from dexfactory.synth.pipeline import run_wave

            return list(run_wave(self.ctx, plan, requests))

    return UnitWorker


class RayExecutor:
    """Computes the job's waves on a Ray cluster (``run_job(..., executor=RayExecutor(...))``).

    Args:
      config: the job config (:func:`ray_config` of it: the one ``run_job`` gets).
      address: ``"auto"`` (a running cluster), ``"HOST:PORT"`` / ``"ray://HOST:PORT"``, or
        ``"local"`` / ``"local:N"`` (start one in this process, N CPUs, default all).
      gpus_per_worker: GPUs per worker; None = 1 for an mjx job on a cluster with GPUs, else 0.
      cpus_per_worker: CPUs per worker.
      retries: tries after the first for a unit that raises.
      notify: ``notify(event, **info)``: ``"cluster"`` once, with the resources and workers.
    """

    def __init__(self, config: SynthConfig, address: str = "auto", *, gpus_per_worker: float | None = None,
                 cpus_per_worker: float = 1.0, retries: int = 2, notify: Callable | None = None):
        ray = connect(address)
        if gpus_per_worker is None:
            gpus_per_worker = 1.0 if config.engine == "mjx" and cluster_resources(ray)["gpus"] >= 1 else 0.0
        self.pool = WorkerPool(ray, _worker_class(ray), (config.model_dump(mode="json"),),
                               cpus_per_worker=cpus_per_worker, gpus_per_worker=gpus_per_worker, retries=retries,
                               notify=notify)
        self._plans: dict[int, tuple] = {}

    @property
    def workers(self) -> list:
        """The pool's actors (assignable: a benchmark keeps only some of them)."""
        return self.pool.workers

    @workers.setter
    def workers(self, actors: list) -> None:
        self.pool.workers = actors

    def _plan_ref(self, plan):
        key = id(plan)
        if key not in self._plans:  # one copy of the round's plan in the object store
            self._plans = {key: (plan, self.pool.put(plan))}  # the plan object pins its id
        return self._plans[key][1]

    def __call__(self, ctx, plan, requests):
        """Compute one wave; yields ``(chunk, columns, params, stats)`` in request order."""
        sizes = [len(plan.chunks[c]) for c, _ in requests]
        # A few units per worker, so a slow unit does not leave the others idle.
        units = split_wave(requests, sizes, 1 if len(self.workers) == 1 else 2 * len(self.workers))
        plan_ref = self._plan_ref(plan)
        for _, results in self.pool.run(units, lambda w, unit: w.run.remote(plan_ref, unit),
                                        lambda unit: f"chunks {[c for c, _ in unit]} (round {plan.round})"):
            yield from results  # stored in job order, as soon as the next unit is back

    def close(self) -> None:
        """Stop the workers (the cluster stays up)."""
        self.pool.close()
