"""The ``mjx`` engine: the same schedules under ``jax.jit`` + ``vmap`` + ``lax.scan``.

``impl="warp"`` (needs ``warp-lang``) is the fast path on a GPU; ``impl="jax"`` also runs on the
CPU and is differentiable. Per-world physics are batched model fields (vmap ``in_axes`` 0 on
just those fields, as MuJoCo Playground's domain randomisation does), so the model is not
copied per world. Compiled phase functions are cached per (model shapes, phase layout).
"""

from __future__ import annotations

import functools
import importlib.util

import jax
import jax.numpy as jnp
import mujoco
import numpy as np

from dexfactory.errors import DexfactoryError
from dexfactory.randomize import WorldParams
from dexfactory.sim.schedule import Rollout, Schedule, State, check_schedule, phase_xfrc, world_fields

_STATE_FIELDS = ("qpos", "qvel", "act", "ctrl", "mocap_pos", "mocap_quat")


def _mjx():
    # Imported lazily: importing mujoco.mjx without warp-lang prints warnings, and the cpu
    # engine should not pay for JAX start-up.
    from mujoco import mjx

    return mjx


def warp_available() -> bool:
    return importlib.util.find_spec("warp") is not None


def data_axes(d):
    """vmap axes of an mjx.Data: 0 for per-world leaves, None for the ones MJX-Warp shares.

    MJX-Warp keeps some buffers (contact pools sized by ``naconmax``, index tables such as
    ``_impl.cdof_tri_col``) once for all worlds; they must enter and leave ``vmap`` unbatched.
    Which ones is MJX-Warp's own table (``mjx.warp.types._BATCH_DIM``/``_NDIM``, read through
    its ``ffi._get_mapping_from_tree_path``: private, but the only place it is written down).
    """
    if getattr(d, "impl", None) is None or str(getattr(d.impl, "value", d.impl)).lower() != "warp":
        return jax.tree.map(lambda _: 0, d)
    from mujoco.mjx.warp import ffi as mjxw_ffi
    from mujoco.mjx.warp import types as mjxw_types

    def axis(path, _leaf):
        batched = mjxw_ffi._get_mapping_from_tree_path(path, mjxw_types._BATCH_DIM["Data"])
        if batched is None:  # not a Warp field: an ordinary per-world JAX array
            return 0
        ndim = mjxw_ffi._get_mapping_from_tree_path(path, mjxw_types._NDIM["Data"])
        return 0 if batched and ndim is not None and ndim > 0 else None

    return jax.tree_util.tree_map_with_path(axis, d)


class MjxBackend:
    """Executes schedules with MJX. ``impl`` None picks warp when warp-lang is installed and a
    GPU is present, else jax."""

    name = "mjx"

    def __init__(self, impl: str | None = None, naconmax_per_world: int = 24, njmax: int = 160):
        if impl is None:
            impl = "warp" if warp_available() and jax.default_backend() == "gpu" else "jax"
        if impl not in ("jax", "warp"):
            raise DexfactoryError(f"mjx impl must be 'jax' or 'warp', got {impl!r}")
        if impl == "warp" and not warp_available():
            raise DexfactoryError("mjx impl='warp' needs warp-lang: pip install 'dexfactory[warp]' (GPU machines)")
        self.impl = impl
        self.naconmax_per_world = naconmax_per_world
        self.njmax = njmax
        self._models: dict[int, tuple] = {}

    def _device_model(self, model: mujoco.MjModel):
        key = id(model)
        if key not in self._models:
            mjx = _mjx()
            self._models[key] = (model, mjx.put_model(model, impl=self.impl))
        return self._models[key][1]

    def _make_data(self, model: mujoco.MjModel, w: int):
        mjx = _mjx()
        if self.impl == "warp":
            d = mjx.make_data(model, impl="warp", naconmax=self.naconmax_per_world * w, njmax=self.njmax)
        else:
            d = mjx.make_data(model, impl="jax")
        axes = data_axes(d)
        return jax.tree.map(lambda x, a: x if a is None else jnp.broadcast_to(x, (w,) + x.shape), d, axes)

    def run(
        self,
        scene,
        schedule: Schedule,
        state: State,
        params: WorldParams | None = None,
        record: tuple[str, ...] = ("qpos",),
    ) -> Rollout:
        check_schedule(scene, schedule, state)
        m = scene.model
        w = state.n_worlds
        mx = self._device_model(m)
        fields = {k: jnp.asarray(v) for k, v in world_fields(scene, params).items()}
        if fields:
            mx = mx.tree_replace(fields)
        d = self._make_data(m, w)
        d = d.replace(**{f: jnp.asarray(getattr(state, f).reshape((w,) + getattr(d, f).shape[1:])) for f in _STATE_FIELDS})

        records: dict[str, list] = {f: [] for f in record}
        ctrl = jnp.asarray(state.ctrl)
        mocap = jnp.asarray(state.mocap_pos.reshape(w, m.nmocap, 3))
        for phase in schedule.phases:
            target = ctrl if phase.ctrl is None else jnp.asarray(phase.ctrl)
            mtarget = mocap if phase.mocap_pos is None else jnp.asarray(phase.mocap_pos)
            xfrc = jnp.asarray(phase_xfrc(scene, phase, w))
            run_phase = _phase_fn(self.impl, phase.steps, phase.chunk, tuple(record), tuple(sorted(fields)))
            d, recs = run_phase(mx, d, (ctrl, mocap), (target, mtarget), xfrc)
            for f in record:
                records[f].append(np.asarray(recs[f]).swapaxes(0, 1))  # (W, R_phase, ...)
            ctrl, mocap = target, mtarget
        d = d.replace(ctrl=ctrl)
        final = State(**{f: np.asarray(getattr(d, f)).reshape(getattr(state, f).shape) for f in _STATE_FIELDS})
        diverged = ~np.isfinite(final.qpos).all(axis=1) | ~np.isfinite(final.qvel).all(axis=1)
        return Rollout(
            records={f: np.concatenate(v, axis=1) for f, v in records.items()},
            record_phase=schedule.record_phase,
            final=final,
            diverged=diverged,
            steps=schedule.total_steps,
            info={"impl": self.impl},
        )


@functools.lru_cache(maxsize=64)
def _phase_fn(impl: str, steps: int, chunk: int, record: tuple[str, ...], batched_fields: tuple[str, ...]):
    """A jitted phase: scan over records, each a scan over ``chunk`` steps with a ramped ctrl.

    ``batched_fields`` are the model fields that carry one row per world (vmap axis 0).
    """
    mjx = _mjx()
    del impl  # part of the cache key only

    def run(mx, d, start, target, xfrc):
        (ctrl0, mocap0), (ctrl1, mocap1) = start, target
        in_axes = jax.tree.map(lambda _: None, mx)
        if batched_fields:
            in_axes = in_axes.tree_replace({k: 0 for k in batched_fields})
        d_axes = data_axes(d)
        step = jax.vmap(mjx.step, in_axes=(in_axes, d_axes), out_axes=d_axes)

        def one_step(d, k):
            alpha = (k + 1.0) / steps
            d = d.replace(
                ctrl=ctrl0 + (ctrl1 - ctrl0) * alpha,
                mocap_pos=mocap0 + (mocap1 - mocap0) * alpha,
                xfrc_applied=xfrc,
            )
            return step(mx, d), None

        def one_chunk(d, start):
            d, _ = jax.lax.scan(one_step, d, start + jnp.arange(chunk))
            return d, {f: getattr(d, f) for f in record}

        return jax.lax.scan(one_chunk, d, jnp.arange(0, steps, chunk))

    return jax.jit(run)
