"""Simulation engines. One schedule format, one contract (:class:`Backend`), engines by name
from a registry: ``cpu`` (mujoco.batch) and ``mjx`` (JAX; impl jax | warp)."""

from __future__ import annotations

from dexfactory.sim.backend import Backend, backend_names, make_backend, register_backend
from dexfactory.sim.schedule import Loop, LoopRule, Phase, Rollout, Schedule, State, world_fields

__all__ = ["Backend", "Loop", "LoopRule", "Phase", "Rollout", "Schedule", "State", "backend_names", "make_backend", "register_backend",
           "world_fields"]
