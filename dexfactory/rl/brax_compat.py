"""brax 0.14.2 (the newest release) on jax >= 0.10: the one function it calls that jax removed.

brax 0.14.2 replicates its training state with ``jax.device_put_replicated``
(``brax/training/pmap.py``, ``brax/training/agents/ppo/train.py``), which jax 0.10 removed
(``AttributeError: jax.device_put_replicated is deprecated; use jax.device_put``). brax's main
branch already stacks and ``device_put``s with a ``NamedSharding`` instead, unreleased. Until a
release carries it, :func:`ensure_device_put_replicated` gives jax such a replacement, and only
where jax lacks the function.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np


# The mesh axis jax 0.10's pmap names its outputs' sharding with: inputs laid out the same way
# keep brax's second training epoch on the first one's executable (another name recompiles it).
PMAP_AXIS = "_internal_pmap_axis_name"


def _device_put_replicated(value, devices):
    """``value`` stacked once per device along a new leading axis, sharded over ``devices``."""
    devices = list(devices)
    mesh = jax.sharding.Mesh(np.array(devices), (PMAP_AXIS,))
    sharding = jax.sharding.NamedSharding(mesh, jax.sharding.PartitionSpec(PMAP_AXIS))

    def put(x):
        return jax.device_put(jnp.stack([jnp.asarray(x)] * len(devices)), sharding)

    return jax.tree_util.tree_map(put, value)


def ensure_device_put_replicated() -> bool:
    """Give jax a ``device_put_replicated`` where it has none (jax >= 0.10).

    Returns:
      True if it was added, False if jax has its own.
    """
    try:
        jax.device_put_replicated  # noqa: B018 (attribute probe)
        return False
    except AttributeError:
        jax.device_put_replicated = _device_put_replicated
        return True
