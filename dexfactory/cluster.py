"""Jobs over a Ray cluster: connecting, a pool of workers, work units with retries.

The one implementation behind ``--ray`` of ``synth``, ``episodes`` and ``transfer``. A job
splits its work into deterministic units (each unit's result depends only on the job's config
and seed, never on where or after what it runs), :class:`WorkerPool` runs them on one Ray
actor per cluster slot (a CPU, or a GPU), and the driver, the only writer of the job's
outputs, stores each unit's result when it comes back.

**Faults.** A worker process that dies (killed, out of memory, node lost) is restarted by Ray
and the unit in flight is run again (``max_restarts=-1``, ``max_task_retries=3``); a result is
stored once, when its unit returns, so nothing is lost or stored twice. A unit that raises is
retried ``retries`` times, then the job stops with :class:`UnitFailed` naming the unit and its
last error; what was stored stays, and rerunning the command resumes.

A command needs Ray only with ``--ray`` (the ``ray`` extra); this module imports it lazily.
"""

from __future__ import annotations

import socket
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from dexfactory.errors import ConfigError, DexfactoryError

#: ``--ray`` help, the same for every command.
RAY_HELP = ("run over a Ray cluster: auto | HOST:PORT | local[:N] (same rows as without; "
            "pip install 'dexfactory[ray]')")


class UnitFailed(DexfactoryError):
    """A work unit failed on every try; the job stopped with that unit's results unstored."""


def connect(address: str):
    """The ``ray`` module, connected to the cluster at ``address`` (a connection made before is kept).

    Args:
      address: ``"auto"`` (a running cluster), ``"HOST:PORT"`` / ``"ray://HOST:PORT"``, or
        ``"local"`` / ``"local:N"`` (start one in this process, N CPUs, default all).

    Returns:
      The ``ray`` module, initialised.

    Raises:
      ConfigError: Ray is not installed; no cluster at ``address``; the cluster uses token
        authentication and this process has no matching token (``RAY_AUTH_TOKEN``).
    """
    try:
        import ray
    except ImportError as exc:
        raise ConfigError("--ray needs Ray: pip install 'dexfactory[ray]'") from exc
    if ray.is_initialized():
        return ray
    kwargs = dict(include_dashboard=False, logging_level="WARNING", configure_logging=True)
    if address.startswith("local"):
        _, _, n = address.partition(":")
        try:
            cpus = int(n) if n else None
        except ValueError:
            raise ConfigError(f"--ray {address!r}: use local or local:N with N a number of CPUs") from None
        ray.init(num_cpus=cpus, **kwargs)
        return ray
    _listening(address)
    auth_error = getattr(ray.exceptions, "AuthenticationError", ())  # Ray >= 2.5x; a ConnectionError
    try:
        ray.init(address=address, **kwargs)
    except auth_error as exc:  # named before ConnectionError, which it is
        raise ConfigError(f"--ray {address!r}: the cluster uses token authentication and this process has no "
                          "matching token; set RAY_AUTH_TOKEN (or RAY_AUTH_TOKEN_PATH) to the cluster's token") from exc
    except (ConnectionError, RuntimeError, ValueError) as exc:
        raise ConfigError(f"--ray {address!r}: no Ray cluster there ({exc}); start one with `ray start --head`, "
                          "or use --ray local") from exc
    return ray


def _listening(address: str) -> None:
    """A ``HOST:PORT`` where nothing listens is "no cluster there" (Ray would first complain of a missing token)."""
    host, sep, port = address.removeprefix("ray://").rpartition(":")
    if not sep or not port.isdigit() or address.startswith("ray://"):
        return  # auto, or a client address: Ray's own error
    try:
        socket.create_connection((host, int(port)), timeout=5).close()
    except OSError as exc:
        raise ConfigError(f"--ray {address!r}: no Ray cluster there ({exc}); start one with `ray start --head`, "
                          "or use --ray local") from None


def cluster_resources(ray) -> dict:
    """What the connected cluster holds.

    Args:
      ray: the connected ``ray`` module (:func:`connect`).

    Returns:
      ``{"cpus": float, "gpus": float, "nodes": int}`` (nodes alive).
    """
    res = ray.cluster_resources()
    return {"cpus": float(res.get("CPU", 0.0)), "gpus": float(res.get("GPU", 0.0)),
            "nodes": len([n for n in ray.nodes() if n.get("Alive")])}


def describe_cluster(info: dict) -> str:
    """One line for a command's log: ``ray: W workers on N node(s) (C CPUs, G GPUs)``.

    Args:
      info: the ``"cluster"`` notification of :class:`WorkerPool` (workers, nodes, cpus, gpus).

    Returns:
      The line.
    """
    return (f"ray: {info['workers']} workers on {info['nodes']} node(s) ({info['cpus']:g} CPUs, "
            f"{info['gpus']:g} GPUs)")


def split_runs(items: Sequence, sizes: Sequence[float], units: int) -> list[list]:
    """Consecutive runs of ``items`` with about equal total size.

    Args:
      items: the work in job order.
      sizes: the size of each item (0 counts as 1).
      units: how many runs at most.

    Returns:
      Non-empty runs, in order, covering ``items``.
    """
    units = max(1, min(units, len(items)))
    total = sum(sizes) or len(items)
    out, run, acc = [], [], 0
    for item, size in zip(items, sizes):
        size = size or 1
        share = total * (len(out) + 1) / units  # where the current run should end
        # Close the run before this item when taking it would overshoot more than stopping short.
        if run and len(out) < units - 1 and acc + size - share > share - acc:
            out.append(run)
            run = []
        run.append(item)
        acc += size
    if run:
        out.append(run)
    return out


def small_units(items: Sequence, workers: int, most: int) -> list[list]:
    """Work units of equal-cost ``items``: consecutive runs of at most ``most``, at least two per worker.

    Small units keep progress current and bound what a lost worker costs; two per worker keep
    every worker busy while the slowest finishes.

    Args:
      items: the work in job order.
      workers: the pool's size.
      most: the most items in a unit.

    Returns:
      Non-empty runs covering ``items`` in order (:func:`split_runs`).
    """
    return split_runs(items, [1] * len(items), max(2 * workers, -(-len(items) // most)))


class WorkerPool:
    """One Ray actor per cluster slot, running a job's work units with retries.

    Args:
      ray: the connected ``ray`` module (:func:`connect`).
      actor_class: a ``@ray.remote`` class; each worker is ``actor_class.remote(*init_args)``
        and keeps its state (loaded scenes, compiled programs) across units.
      init_args: the actors' constructor arguments.
      cpus_per_worker: CPUs each worker declares.
      gpus_per_worker: GPUs each worker declares (> 0: one worker per that many GPUs).
      retries: tries after the first for a unit that raises.
      notify: ``notify(event, **info)``: ``"cluster"`` once, with ``workers, nodes, cpus, gpus``.

    Raises:
      ConfigError: the cluster has not enough CPUs / GPUs for one worker.
    """

    def __init__(self, ray, actor_class, init_args: tuple = (), *, cpus_per_worker: float = 1.0,
                 gpus_per_worker: float = 0.0, retries: int = 2, notify: Callable | None = None):
        self._ray = ray
        info = cluster_resources(ray)
        if gpus_per_worker > 0:
            slots = int(info["gpus"] // gpus_per_worker)
        else:
            slots = int(info["cpus"] // cpus_per_worker)
        if slots < 1:
            raise ConfigError(f"--ray: the cluster has {info['cpus']:g} CPUs and {info['gpus']:g} GPUs, not enough "
                              f"for one worker of {cpus_per_worker:g} CPU / {gpus_per_worker:g} GPU")
        cls = actor_class.options(num_cpus=cpus_per_worker, num_gpus=gpus_per_worker, max_restarts=-1,
                                  max_task_retries=3)
        self.workers = [cls.remote(*init_args) for _ in range(slots)]
        self.retries = retries
        (notify or (lambda event, **kw: None))("cluster", workers=slots, **info)

    def put(self, value):
        """One copy of ``value`` in the object store, for every unit to read (a reference)."""
        return self._ray.put(value)

    def run(self, units: Sequence, submit: Callable[[Any, Any], Any], describe: Callable[[Any], str], *,
            ordered: bool = True) -> Iterator[tuple[int, Any]]:
        """Run every unit on the pool; yields ``(unit index, result)``.

        Args:
          units: the work units.
          submit: ``submit(worker, unit)`` -> the Ray object reference of the unit's result
            (e.g. ``worker.run.remote(unit)``).
          describe: what a unit is, for the error (``"chunks [3, 4] (round 0)"``).
          ordered: yield in unit order (each as soon as every earlier one is back), else as
            each unit returns.

        Raises:
          UnitFailed: a unit raised on ``retries + 1`` tries.
        """
        ray = self._ray
        done: dict[int, Any] = {}
        tries = [0] * len(units)
        queue = list(range(len(units)))
        idle = list(self.workers)
        flight: dict = {}  # ref -> (unit, worker)
        next_out = 0
        returned = 0
        while returned < len(units):
            while queue and idle:
                u, w = queue.pop(0), idle.pop(0)
                flight[submit(w, units[u])] = (u, w)
            ready, _ = ray.wait(list(flight), num_returns=1)
            u, w = flight.pop(ready[0])
            idle.append(w)
            try:
                result = ray.get(ready[0])
            except (ray.exceptions.RayTaskError, ray.exceptions.RayActorError) as exc:
                tries[u] += 1
                if tries[u] > self.retries:
                    cause = getattr(exc, "cause", None) or exc
                    raise UnitFailed(f"work unit of {describe(units[u])} failed {tries[u]} times; last error: "
                                     f"{type(cause).__name__}: {cause}. What was stored so far stays; fix the cause "
                                     "and rerun the command to resume") from None
                queue.insert(0, u)
                continue
            returned += 1
            if not ordered:
                yield u, result
                continue
            done[u] = result
            while next_out in done:  # in unit order, as soon as the next unit is back
                yield next_out, done.pop(next_out)
                next_out += 1

    def close(self) -> None:
        """Stop the workers (the cluster stays up)."""
        for w in self.workers:
            self._ray.kill(w)
        self.workers = []
