"""Simulation engines. One schedule format, two engines: ``cpu`` (mujoco.batch) and ``mjx``."""

from __future__ import annotations

from dexfactory.errors import DexfactoryError
from dexfactory.sim.schedule import Phase, Rollout, Schedule, State, world_fields

ENGINES = ("cpu", "mjx")


def make_backend(engine: str = "cpu", impl: str | None = None, **kwargs):
    """An engine by name: ``cpu`` (``nthread=``) or ``mjx`` (``impl="jax"|"warp"``)."""
    if engine == "cpu":
        from dexfactory.sim.cpu import CpuBackend

        return CpuBackend(**kwargs)
    if engine == "mjx":
        from dexfactory.sim.mjx import MjxBackend

        return MjxBackend(impl=impl, **kwargs)
    raise DexfactoryError(f"unknown engine {engine!r}; use one of {', '.join(ENGINES)}")


__all__ = ["ENGINES", "Phase", "Rollout", "Schedule", "State", "make_backend", "world_fields"]
