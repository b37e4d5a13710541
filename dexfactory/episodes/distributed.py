"""``dexfactory episodes --ray``: the episode job's rollouts as work units on a Ray cluster.

Episode ``i`` is fixed by the job alone (its grasp from :func:`~dexfactory.episodes.job.plan_episodes`,
its draws from ``default_rng([seed, i])``), so an episode file does not depend on the worker
or the order it runs in. The tasks (sorted by object, as the process pool gets them) are cut
into runs of consecutive tasks (``cluster.small_units``: :data:`UNIT_EPISODES` at most), each
run one work unit on a worker of :class:`dexfactory.cluster.WorkerPool` (one per CPU of the
cluster; a worker keeps its scenes and renderers across units). Workers write the episode
files (atomically, straight into ``--out``, so it must be on a filesystem every node sees);
the driver writes ``episodes.json`` as each unit returns.

**Equivalence.** With the same source, config and N, ``episodes --ray`` writes the same
episode files (same names, same arrays) and the same ``episodes.json`` entries (``seconds``
aside) as the run without it. **Faults:** see :mod:`dexfactory.cluster`; a unit re-run after a
worker died rewrites its episodes with the same content; an episode that fails with a
:class:`~dexfactory.errors.DexfactoryError` (diverged physics) is reported and the job goes
on, as without ``--ray``.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path

from dexfactory.cluster import WorkerPool, connect, small_units

#: The most episodes in one work unit: progress and a worker lost cost at most this many.
UNIT_EPISODES = 4


def _worker_class(ray):
    @ray.remote
    class EpisodeWorker:
        """One slot's episode worker: its scenes and frame renderers stay across units."""

        def run(self, tasks: list[dict]) -> list[tuple[dict | None, str | None]]:
            from dexfactory.episodes.job import roll_and_write
            from dexfactory.errors import DexfactoryError

            out = []
            for task in tasks:
                try:
                    out.append((roll_and_write(task), None))
                except DexfactoryError as exc:  # one bad grasp does not fail the unit
                    out.append((None, str(exc)))
            return out

    return EpisodeWorker


class EpisodePool:
    """Episode tasks run on a Ray cluster, one worker per CPU.

    Args:
      address: the cluster (:func:`dexfactory.cluster.connect`).
      retries: tries after the first for a unit that raises something else than a
        ``DexfactoryError`` (a crash).
      notify: ``notify(event, **info)``: ``"cluster"`` once.
    """

    def __init__(self, address: str, *, retries: int = 2, notify: Callable | None = None):
        ray = connect(address)
        self.pool = WorkerPool(ray, _worker_class(ray), cpus_per_worker=1.0, retries=retries, notify=notify)

    @property
    def workers(self) -> list:
        """The pool's actors."""
        return self.pool.workers

    def run(self, tasks: list[dict]) -> Iterator[tuple[dict, dict | None, str | None]]:
        """Roll out ``tasks``; yields ``(task, summary, None)`` or ``(task, None, error)`` as units return.

        Raises:
          dexfactory.cluster.UnitFailed: a unit crashed on every try.
        """
        units = small_units(tasks, len(self.workers), UNIT_EPISODES)
        for u, results in self.pool.run(units, lambda w, unit: w.run.remote(unit),
                                        lambda unit: "episodes " + ", ".join(Path(t["path"]).name for t in unit),
                                        ordered=False):
            for task, (result, error) in zip(units[u], results):
                yield task, result, error

    def close(self) -> None:
        """Stop the workers (the cluster stays up)."""
        self.pool.close()
