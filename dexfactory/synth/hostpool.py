"""Stage 2's per-candidate MuJoCo geometry, spread over worker processes.

Stage 2 measures every candidate with C calls behind a Python loop (``mj_kinematics``,
``mj_geomDistance``, ``mj_jac``): about a millisecond a candidate, and the loop holds the GIL,
so threads do not help. On a GPU host the physics of a 4,096-candidate chunk takes seconds and
this loop would take tens of seconds, so :class:`HostPool` splits a chunk's rows over worker
processes. A :class:`~dexfactory.scene.assemble.Scene` pickles in under a millisecond (about
100 KB), so every task carries its scene; workers keep no state.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
from concurrent.futures import ProcessPoolExecutor
from typing import Callable

import numpy as np

MIN_ROWS = 64  # fewer rows per task cost more in pickling than they save


def _worker_init() -> None:
    # Workers only run numpy/MuJoCo; keep JAX (imported with dexfactory) off the GPU, where
    # initialising it would preallocate most of the card's memory.
    os.environ["JAX_PLATFORMS"] = "cpu"
    # Ctrl-C reaches the whole process group: the job stops in the parent, which closes the
    # pool, instead of every worker dying with its own traceback.
    signal.signal(signal.SIGINT, signal.SIG_IGN)


class HostPool:
    """``map_rows(fn, scene, rows, *shared)``: ``fn`` over row slices of ``rows`` in processes.

    ``workers`` <= 1 runs in this process (the cpu engine's default: its physics already
    uses every core, and a 2-core machine gains nothing from spawning).
    """

    def __init__(self, workers: int):
        self.workers = int(workers)
        self._executor: ProcessPoolExecutor | None = None

    def map_rows(self, fn: Callable, scene, rows: tuple, *shared):
        """``fn(scene, *row_slices, *shared)`` over slices of the (N, ...) arrays ``rows``; the
        slices' outputs (an array or a tuple of arrays) are concatenated in order.

        Args:
          fn: the per-slice function.
          scene: passed to every call.
          rows: (N, ...) arrays, sliced together.
          *shared: passed whole to every call.

        Returns:
          The concatenated output (an array or a tuple of arrays).
        """
        n = len(rows[0])
        tasks = min(self.workers, n // MIN_ROWS)
        if tasks <= 1:
            return fn(scene, *rows, *shared)
        if self._executor is None:
            # spawn, not fork: the parent holds JAX/XLA threads, which fork does not copy safely.
            self._executor = ProcessPoolExecutor(self.workers, mp_context=multiprocessing.get_context("spawn"),
                                                 initializer=_worker_init)
        parts = np.array_split(np.arange(n), tasks)
        futures = [self._executor.submit(fn, scene, *(a[p] for a in rows), *shared) for p in parts]
        outs = [f.result() for f in futures]
        if isinstance(outs[0], tuple):
            return tuple(np.concatenate([o[i] for o in outs]) for i in range(len(outs[0])))
        return np.concatenate(outs)

    def close(self) -> None:
        """Shut the threads down (pending slices cancelled)."""
        if self._executor is not None:
            self._executor.shutdown(cancel_futures=True)
            self._executor = None


def default_workers(engine: str) -> int:
    """All cores for the mjx engine (the host loop is its bottleneck), none for cpu.

    Args:
      engine: ``cpu`` or ``mjx``.

    Returns:
      The worker count (0 = in the calling thread).
    """
    return len(os.sched_getaffinity(0)) if engine == "mjx" else 0
