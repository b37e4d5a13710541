"""The ``cpu`` engine: a schedule over many worlds with ``mujoco.batch.Batch`` (MuJoCo >= 4).

Batch runs many copies of one model on a thread pool; per-world physics (friction, mass, gains,
damping) are per-simulation model fields set with ``Batch.expand``. The default engine where no
accelerator is present, and the one the tests use.
"""

from __future__ import annotations

import os

import mujoco
import mujoco.batch
import numpy as np

from dexfactory.randomize import WorldParams
from dexfactory.sim.schedule import Loop, Rollout, Schedule, State, check_schedule, phase_xfrc, world_fields

_STATE_FIELDS = ("qpos", "qvel", "act", "ctrl", "mocap_pos", "mocap_quat")
_SETCONST_INPUTS = set(mujoco.MjModel._setconst_inputs)


class CpuBackend:
    """Executes schedules on ``mujoco.batch.Batch`` with ``nthread`` threads (0 = all cores)."""

    name = "cpu"
    impl = "mujoco.batch"
    cheap_resize = True  # any batch size runs without compiling
    compact_below = 1.0  # drop stopped worlds at once: every running world costs CPU time
    checks_per_call = 1  # a call costs nothing here, a world kept past its stop a lot
    fixed_model_fields = frozenset()  # Batch.expand gives any model field one value per world

    def __init__(self, nthread: int = 0):
        self.nthread = nthread or (os.cpu_count() or 1)

    def run(
        self,
        scene,
        schedule: Schedule,
        state: State,
        params: WorldParams | None = None,
        record: tuple[str, ...] = ("qpos",),
    ) -> Rollout:
        """Run ``schedule`` from ``state`` on ``mujoco.batch``, ``nthread`` threads.

        Args:
          scene, schedule, state, params, record: as :meth:`dexfactory.sim.Backend.run`.

        Returns:
          A ``Rollout`` (records, final state, diverged worlds).
        """
        check_schedule(scene, schedule, state)
        m = scene.model
        w = state.n_worlds
        batch = mujoco.batch.Batch(m, w, nthread=min(self.nthread, w))
        fields = world_fields(scene, params)
        for name, values in fields.items():
            batch.expand(name)[:] = values
        if set(fields) & _SETCONST_INPUTS:
            batch.set_const()  # derived constants (subtree masses, invweights) follow the new masses
        bound = {f: batch.bind(f) for f in _STATE_FIELDS + ("xfrc_applied",)}
        for f in _STATE_FIELDS:
            if getattr(state, f).size:
                bound[f][:] = getattr(state, f).reshape(bound[f].shape)
        loop_reads = {f for p in schedule.phases if isinstance(p, Loop) for f in p.rule.reads}
        needs_kinematics = any(f not in ("qpos", "qvel", "act", "ctrl") for f in set(record) | loop_reads)
        stage = int(mujoco.mjtStage.mjSTAGE_POS) if needs_kinematics else int(mujoco.mjtStage.mjSTAGE_NONE)
        outputs = {f: batch.bind(f) for f in set(record) | loop_reads if f not in bound}
        if loop_reads - {"qpos", "qvel", "act", "ctrl"}:
            batch.forward(stage=stage)  # a loop's first block reads the starting state's kinematics

        records: dict[str, list[np.ndarray]] = {f: [] for f in record}
        ctrl = state.ctrl.copy()
        mocap = state.mocap_pos.reshape(w, m.nmocap, 3).copy()
        carry: dict = {}
        for phase in schedule.phases:
            if isinstance(phase, Loop):
                ctrl, mocap, carry = self._loop(phase, bound, outputs, ctrl, mocap, stage, batch, w, m)
                for f in record:
                    records[f].append(np.array(bound[f] if f in bound else outputs[f], copy=True))
                continue
            bound["xfrc_applied"][:] = phase_xfrc(scene, phase, w)
            start, target = ctrl, (ctrl if phase.ctrl is None else np.asarray(phase.ctrl, dtype=float))
            mstart = mocap
            mtarget = mocap if phase.mocap_pos is None else np.asarray(phase.mocap_pos, dtype=float)
            ramps = phase.ctrl is not None or phase.mocap_pos is not None
            for chunk_start in range(0, phase.steps, phase.chunk):
                if not ramps:
                    batch.step(nstep=phase.chunk, stage=stage)
                else:
                    # Ramp: one target update per step, exactly as the mjx engine does, so they agree.
                    for k in range(chunk_start, chunk_start + phase.chunk):
                        alpha = (k + 1) / phase.steps
                        bound["ctrl"][:] = start + (target - start) * alpha
                        bound["mocap_pos"][:] = (mstart + (mtarget - mstart) * alpha).reshape(bound["mocap_pos"].shape)
                        batch.step(nstep=1, stage=stage)
                for f in record:
                    src = bound[f] if f in bound else outputs[f]
                    records[f].append(np.array(src, copy=True))
            ctrl, mocap = target.copy(), mtarget.copy()
            bound["ctrl"][:] = ctrl

        final = State(**{f: np.array(bound[f], copy=True).reshape(getattr(state, f).shape) for f in _STATE_FIELDS})
        diverged = ~np.isfinite(final.qpos).all(axis=1) | ~np.isfinite(final.qvel).all(axis=1)
        diverged |= np.array([bool(batch.error(i)) for i in range(w)])
        return Rollout(
            records={f: np.stack(v, axis=1) for f, v in records.items()},
            record_phase=schedule.record_phase,
            final=final,
            diverged=diverged,
            steps=schedule.total_steps,
            carry=carry,
        )

    @staticmethod
    def _loop(loop: Loop, bound, outputs, ctrl, mocap, stage, batch, w, m):
        """Run a :class:`Loop` on the batch: its rule in numpy between blocks of steps."""
        carry = {k: np.array(v, copy=True) for k, v in loop.carry.items()}
        for k in range(loop.iterations):
            data = {f: np.array(bound[f] if f in bound else outputs[f], copy=True) for f in loop.rule.reads}
            writes, carry = loop.rule(np, k, data, loop.inputs, carry)
            if "ctrl" in writes:
                ctrl = np.asarray(writes["ctrl"], dtype=float).reshape(w, m.nu)
                bound["ctrl"][:] = ctrl
            if "mocap_pos" in writes:
                mocap = np.asarray(writes["mocap_pos"], dtype=float).reshape(w, m.nmocap, 3)
                bound["mocap_pos"][:] = mocap.reshape(bound["mocap_pos"].shape)
            if "qpos" in writes:
                bound["qpos"][:] = writes["qpos"]
            bound["xfrc_applied"][:] = writes["xfrc"] if "xfrc" in writes else 0.0
            batch.step(nstep=loop.steps, stage=stage)
        return ctrl.copy(), mocap.copy(), carry
