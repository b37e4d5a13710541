"""``dexfactory transfer --ray``: the station trials as work units on a Ray cluster.

A trial is fixed by its grasp and the station's profiles: the rig is reset for every
direction and its sensor noise is seeded by the trial's id (``Station.trial``), so a row does
not depend on the worker or on the trials that ran before it. The driver samples the grasps
and checks them against the station (as without ``--ray``), cuts the trials still to run into
runs of consecutive grasps (``cluster.small_units``: :data:`UNIT_TRIALS` at most), and runs
each run as one work unit on a :class:`dexfactory.cluster.WorkerPool` worker holding its own
:class:`~dexfactory.mix.transfer.Station` (one per CPU of the cluster). Workers write the
trials' episodes straight into ``--out/episodes`` (so it must be on a filesystem every node
sees; the driver writes the sidecar first); the driver appends each unit's rows to
``trials.jsonl`` as the unit returns.

**Equivalence.** With the same inputs and seed, ``transfer --ray`` writes the same trial rows
(any order; the ``episode`` path absolute) and the same episodes as the run without it.
**Faults:** see :mod:`dexfactory.cluster`; a rerun resumes from ``trials.jsonl``.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path

from dexfactory.cluster import WorkerPool, connect, small_units

#: The most trials in one work unit: progress and a worker lost cost at most this many.
UNIT_TRIALS = 4


def _worker_class(ray):
    @ray.remote
    class TrialWorker:
        """One slot's station (its rigs stay across units)."""

        def __init__(self, hardware, reality, qa):
            from dexfactory.mix.transfer import Station

            self.station = Station(hardware, reality, qa)

        def run(self, grasps, episodes_dir):
            return [self.station.trial(g, episodes_dir) for g in grasps]

    return TrialWorker


class TransferPool:
    """Station trials run on a Ray cluster, one station per CPU.

    Args:
      address: the cluster (:func:`dexfactory.cluster.connect`).
      hardware, reality, qa: the station's profiles (loaded ``HardwareProfile``,
        ``RealityProfile``, ``QAThresholds``: the driver's, so every worker runs the same station).
      retries: tries after the first for a unit that raises.
      notify: ``notify(event, **info)``: ``"cluster"`` once.
    """

    def __init__(self, address: str, hardware, reality, qa, *, retries: int = 2, notify: Callable | None = None):
        ray = connect(address)
        self.pool = WorkerPool(ray, _worker_class(ray), (hardware, reality, qa), cpus_per_worker=1.0,
                               retries=retries, notify=notify)

    @property
    def workers(self) -> list:
        """The pool's actors."""
        return self.pool.workers

    def run(self, grasps: list, episodes_dir: Path | None) -> Iterator[tuple]:
        """Replay ``grasps``; yields ``(grasp, trial row)`` as units return.

        Args:
          grasps: the ``TrialGrasp``\\ s to replay.
          episodes_dir: where the workers write each trial's episode (an absolute path every
            node sees), or None for no episodes.

        Raises:
          dexfactory.cluster.UnitFailed: a unit raised on every try.
        """
        units = small_units(grasps, len(self.workers), UNIT_TRIALS)
        for u, rows in self.pool.run(units, lambda w, unit: w.run.remote(unit, episodes_dir),
                                     lambda unit: "trials " + ", ".join(g.trial_id for g in unit), ordered=False):
            yield from zip(units[u], rows)

    def close(self) -> None:
        """Stop the workers (the cluster stays up)."""
        self.pool.close()
