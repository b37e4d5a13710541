"""The engine contract (:class:`Backend`) and the registry that makes engines by name.

An engine executes a :class:`~dexfactory.sim.schedule.Schedule` over a batch of worlds and
returns a :class:`~dexfactory.sim.schedule.Rollout`; everything above ``sim/`` (refine,
validation, the lift test, the real module's stand-in) talks to it only through this contract.
Capabilities the callers adapt to are declared attributes, not guessed with ``getattr``.

To add an engine: write a class with the :class:`Backend` attributes and ``run``, and register
a factory for it (``register_backend("name", factory)``, here for the built-in ones or from
your own module); ``make_backend("name", ...)``, ``--engine name`` and ``tests/test_engines.py``'s
contract test then find it.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Protocol, runtime_checkable

from dexfactory.errors import UnknownNameError

if TYPE_CHECKING:
    from dexfactory.randomize import WorldParams
    from dexfactory.sim.schedule import Rollout, Schedule, State


@runtime_checkable
class Backend(Protocol):
    """What every engine provides.

    Attributes:
      name: the registry name (``"cpu"``, ``"mjx"``), stored in results.
      impl: the implementation underneath (``"mujoco.batch"``, ``"jax"``, ``"warp"``).
      cheap_resize: a new batch size costs no compilation, so callers may shrink a batch as
        worlds finish (the disturbance test's early stop runs only then).
      compact_below: with early stop, stopped worlds leave the batch once the live ones are
        fewer than this fraction of it (1.0: at once; lower keeps batch sizes, and compiles, few).
      checks_per_call: with early stop, push checks per engine call between two chances to drop
        stopped worlds (1: after every check; more: fewer calls, each one device program).
      fixed_model_fields: model fields this engine cannot vary per world, so scene-set members
        that differ in one need models of their own (``dexfactory.scene.layout``).
    """

    name: str
    impl: str | None
    cheap_resize: bool
    compact_below: float
    checks_per_call: int
    fixed_model_fields: frozenset

    def run(self, scene, schedule: "Schedule", state: "State", params: "WorldParams | None" = None,
            record: tuple[str, ...] = ("qpos",)) -> "Rollout":
        """Execute ``schedule`` from ``state`` on every world.

        Args:
          scene: a ``dexfactory.scene.assemble.Scene`` (the model and its indices).
          schedule: the phases to run.
          state: (W worlds) initial state.
          params: per-world physics (``WorldParams`` with W rows); None = the model's own.
          record: model/data fields recorded at each phase's record points.

        Returns:
          A ``Rollout``: records (W, R, ...) per field, the final state, diverged worlds.
        """
        ...


BackendFactory = Callable[..., Backend]
_REGISTRY: dict[str, BackendFactory] = {}


def register_backend(name: str, factory: BackendFactory) -> None:
    """Make an engine available to :func:`make_backend` under ``name``.

    Args:
      name: the engine's name (replaces an engine registered under it before).
      factory: called with ``make_backend``'s keyword arguments; returns a :class:`Backend`.
    """
    _REGISTRY[name] = factory


def backend_names() -> tuple[str, ...]:
    """Names of the registered engines.

    Returns:
      The names, in registration order.
    """
    return tuple(_REGISTRY)


def make_backend(engine: str = "cpu", impl: str | None = None, **kwargs) -> Backend:
    """An engine by name.

    Args:
      engine: a registered name (built in: ``cpu`` (``nthread=``), ``mjx`` (``impl="jax"|"warp"``,
        buffer sizes)).
      impl: the implementation, for engines that have several (passed on when given).
      **kwargs: the engine's own options.

    Returns:
      A :class:`Backend`.

    Raises:
      UnknownNameError: no engine of that name; the message lists the known ones.
    """
    factory = _REGISTRY.get(engine)
    if factory is None:
        raise UnknownNameError(f"unknown engine {engine!r}; use one of {', '.join(_REGISTRY)}")
    if impl is not None:
        kwargs["impl"] = impl
    return factory(**kwargs)


def _cpu(impl: str | None = None, **kwargs) -> Backend:
    from dexfactory.sim.cpu import CpuBackend  # lazy: engines import their libraries on use

    del impl  # one implementation (mujoco.batch); accepted so callers can pass a job's impl
    return CpuBackend(**kwargs)


def _mjx(**kwargs) -> Backend:
    from dexfactory.sim.mjx import MjxBackend

    return MjxBackend(**kwargs)


register_backend("cpu", _cpu)
register_backend("mjx", _mjx)
