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

**Faults.** A worker that dies (killed, out of memory, node lost) is restarted by Ray and its
unit run again; the driver stores a chunk once, when its unit returns, so nothing is lost or
stored twice. A unit that raises is retried ``retries`` times, then the job stops with the
unit's error (:class:`UnitFailed`); what was stored stays, and rerunning the command resumes,
as it does after the driver itself is killed.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from dexfactory.errors import ConfigError, DexfactoryError
from dexfactory.synth.config import SynthConfig

# A wave for --ray when the config has none: enough chunks of the cpu sizing to keep a few
# workers busy, few enough that pruning still sees results often.
DEFAULT_RAY_WAVE = 1024


class UnitFailed(DexfactoryError):
    """A work unit failed on every try; the job stopped with its chunks unstored."""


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
    """Consecutive runs of ``requests`` with about equal candidate counts.

    Args:
      requests: the wave's ``(chunk, skip types)`` in job order.
      sizes: candidates per request.
      units: how many runs at most.

    Returns:
      Non-empty runs, in order, covering ``requests``.
    """
    units = max(1, min(units, len(requests)))
    total = sum(sizes) or len(requests)
    out, run, acc = [], [], 0
    for req, size in zip(requests, sizes):
        size = size or 1
        share = total * (len(out) + 1) / units  # where the current run should end
        # Close the run before this request when taking it would overshoot more than stopping short.
        if run and len(out) < units - 1 and acc + size - share > share - acc:
            out.append(run)
            run = []
        run.append(req)
        acc += size
    if run:
        out.append(run)
    return out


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
        try:
            import ray
        except ImportError as exc:
            raise ConfigError("--ray needs Ray: pip install 'dexfactory[ray]'") from exc
        self._ray = ray
        if not ray.is_initialized():
            kwargs = dict(include_dashboard=False, logging_level="WARNING", configure_logging=True)
            if address.startswith("local"):
                _, _, n = address.partition(":")
                ray.init(num_cpus=int(n) if n else None, **kwargs)
            else:
                try:
                    ray.init(address=address, **kwargs)
                except ray.exceptions.AuthenticationError as exc:  # a ConnectionError: named before it
                    raise ConfigError(f"--ray {address!r}: the cluster uses token authentication and this process "
                                      "has no matching token; set RAY_AUTH_TOKEN (or RAY_AUTH_TOKEN_PATH) to the "
                                      "cluster's token") from exc
                except (ConnectionError, RuntimeError, ValueError) as exc:
                    raise ConfigError(f"--ray {address!r}: no Ray cluster there ({exc}); start one with "
                                      "`ray start --head`, or use --ray local") from exc
        resources = ray.cluster_resources()
        gpus = float(resources.get("GPU", 0.0))
        if gpus_per_worker is None:
            gpus_per_worker = 1.0 if config.engine == "mjx" and gpus >= 1 else 0.0
        if gpus_per_worker > 0:
            slots = int(gpus // gpus_per_worker)
        else:
            slots = int(float(resources.get("CPU", 0.0)) // cpus_per_worker)
        if slots < 1:
            raise ConfigError(f"--ray: the cluster has {resources.get('CPU', 0)} CPUs and {gpus} GPUs, not enough "
                              f"for one worker of {cpus_per_worker} CPU / {gpus_per_worker} GPU")
        cls = _worker_class(ray).options(num_cpus=cpus_per_worker, num_gpus=gpus_per_worker,
                                         max_restarts=-1, max_task_retries=3)
        config_json = config.model_dump(mode="json")
        self.workers = [cls.remote(config_json) for _ in range(slots)]
        self.retries = retries
        self._plans: dict[int, tuple] = {}
        (notify or (lambda event, **info: None))(
            "cluster", workers=slots, cpus=float(resources.get("CPU", 0.0)), gpus=gpus,
            nodes=len([n for n in ray.nodes() if n.get("Alive")]))

    def _plan_ref(self, plan):
        key = id(plan)
        if key not in self._plans:  # one copy of the round's plan in the object store
            self._plans = {key: (plan, self._ray.put(plan))}  # the plan object pins its id
        return self._plans[key][1]

    def __call__(self, ctx, plan, requests):
        """Compute one wave; yields ``(chunk, columns, params, stats)`` in request order."""
        ray = self._ray
        sizes = [len(plan.chunks[c]) for c, _ in requests]
        # A few units per worker, so a slow unit does not leave the others idle.
        units = split_wave(requests, sizes, 1 if len(self.workers) == 1 else 2 * len(self.workers))
        plan_ref = self._plan_ref(plan)
        done: dict[int, list] = {}
        tries = [0] * len(units)
        queue = list(range(len(units)))
        idle = list(self.workers)
        flight: dict = {}  # ref -> (unit, worker)
        next_out = 0
        while next_out < len(units):
            while queue and idle:
                u, w = queue.pop(0), idle.pop(0)
                flight[w.run.remote(plan_ref, units[u])] = (u, w)
            ready, _ = ray.wait(list(flight), num_returns=1)
            u, w = flight.pop(ready[0])
            idle.append(w)
            try:
                done[u] = ray.get(ready[0])
            except (ray.exceptions.RayTaskError, ray.exceptions.RayActorError) as exc:
                tries[u] += 1
                if tries[u] > self.retries:
                    chunks = [c for c, _ in units[u]]
                    cause = getattr(exc, "cause", None) or exc
                    raise UnitFailed(f"work unit of chunks {chunks} (round {plan.round}) failed {tries[u]} times; "
                                     f"last error: {type(cause).__name__}: {cause}. Chunks stored so far stay; "
                                     "fix the cause and rerun the command to resume") from None
                queue.insert(0, u)
            while next_out in done:  # stored in job order, as soon as the next unit is back
                yield from done.pop(next_out)
                next_out += 1

    def close(self) -> None:
        """Stop the workers (the cluster stays up)."""
        for w in self.workers:
            self._ray.kill(w)
        self.workers = []
