"""The ``mjx`` engine: the same schedules under ``jax.jit`` + ``vmap`` + ``lax.scan``.

``impl="warp"`` (needs ``warp-lang``) is the fast path on a GPU; ``impl="jax"`` also runs on the
CPU and is differentiable. Per-world physics are batched model fields (vmap ``in_axes`` 0 on
just those fields, as MuJoCo Playground's domain randomisation does), so the model is not
copied per world. Compiled phase functions are cached per (model shapes, phase layout).
"""

from __future__ import annotations

import dataclasses
import functools
import importlib.util
from collections import OrderedDict
from dataclasses import replace

import jax
import jax.numpy as jnp
import mujoco
import numpy as np

from dexfactory.batching import bucket, to_device
from dexfactory.compile_cache import enable_compile_cache
from dexfactory.errors import DexfactoryError
from dexfactory.randomize import WorldParams
from dexfactory.sim.schedule import Loop, Phase, Rollout, Schedule, State, check_schedule, phase_xfrc, world_fields

_STATE_FIELDS = ("qpos", "qvel", "act", "ctrl", "mocap_pos", "mocap_quat")


def _mjx():
    # Imported lazily: importing mujoco.mjx without warp-lang prints warnings, and the cpu
    # engine should not pay for JAX start-up.
    from mujoco import mjx

    return mjx


# Model arrays that change with an object's scale, but not their shapes. MJX keeps every
# numpy field of its Model in the pytree's treedef, so each (object, scale) scene would be a
# new compile of every phase (tens of seconds a scene, whatever the batch). As pytree
# leaves they are arguments instead: all scales of an object share one compile. MJX-Warp only
# hands these arrays to its kernels (checked: same rollouts as the static model, to the bit);
# MJX-JAX reads mesh data at trace time, so it keeps them static. (mujoco-mjx 4.1 added the
# mesh BVH's node order, ``bvh_nodeid``, which a scale reorders: a kernel argument too.)
SCALE_ARRAYS = ("mesh_vert", "mesh_normal", "mesh_face", "mesh_graph", "mesh_pos")
SCALE_ARRAYS_WARP = ("dof_length", "mesh_polymap", "mesh_polynormal", "mesh_polyvert", "mesh_polyvertadr",
                     "mesh_polyvertnum", "bvh_nodeid")


# Contacts a world's constraint rows are sized for (MJX-Warp; see MjxBackend._pool_sizes).
CONTACT_ROWS = 24
# MJX-Warp overflow bits (mujoco_warp OverflowType) that mean a buffer was too small:
# NEFC, NJMAX_NNZ, BROADPHASE, NARROWPHASE, CCD.
SIZE_OVERFLOWS = (1 << 0) | (1 << 1) | (1 << 2) | (1 << 3) | (1 << 4)
# Geom types whose pairs may go through MJX-Warp's convex collision (GJK/EPA), which takes one
# slot of its CCD buffers per pair and world each step (box-box too: its multi-contact path).
_CCD_TYPES = {int(mujoco.mjtGeom.mjGEOM_MESH), int(mujoco.mjtGeom.mjGEOM_CYLINDER),
              int(mujoco.mjtGeom.mjGEOM_ELLIPSOID)}


@functools.lru_cache(maxsize=1)
def _leaf_model_types():
    """Subclasses of MJX's Model and ModelWarp whose scale arrays are ``jax.Array`` fields.

    MJX's dataclasses make a field a pytree leaf exactly when its annotation is ``jax.Array``;
    re-annotating in a subclass is the documented rule put to use, not a patch of MJX.
    """
    from mujoco.mjx._src import types as mjx_types
    from mujoco.mjx.warp import types as mjxw_types

    present = {f.name for f in dataclasses.fields(mjxw_types.ModelWarp)}  # bvh_nodeid: 4.1 on
    impl_cls = type("ModelWarpScaleLeaves", (mjxw_types.ModelWarp,),
                    {"__annotations__": {k: jax.Array for k in SCALE_ARRAYS_WARP if k in present}})
    model_cls = type("ModelScaleLeaves", (mjx_types.Model,), {
        "__annotations__": {**{k: jax.Array for k in SCALE_ARRAYS}, "_impl": impl_cls},
        # Model.impl looks its type up exactly; the subclass is still MJX-Warp.
        "impl": property(lambda self: mjx_types.Impl.WARP),
    })
    return model_cls, impl_cls


def scale_arrays_as_leaves(mx):
    """``mx`` (an MJX-Warp Model) with ``SCALE_ARRAYS`` as pytree leaves (see there).

    Args:
      mx: an MJX-Warp ``Model``.

    Returns:
      The same model as the leaf-annotated subclass.
    """
    model_cls, impl_cls = _leaf_model_types()

    def fields(obj, lifted):
        return {f.name: (to_device(getattr(obj, f.name)) if f.name in lifted else getattr(obj, f.name))
                for f in dataclasses.fields(obj)}

    impl = impl_cls(**fields(mx._impl, SCALE_ARRAYS_WARP))
    return model_cls(**{**fields(mx, SCALE_ARRAYS), "_impl": impl})


def warp_available() -> bool:
    """Whether MJX-Warp can run here.

    Returns:
      True when ``warp`` (warp-lang) imports.
    """
    return importlib.util.find_spec("warp") is not None


def data_axes(d):
    """vmap axes of an mjx.Data: 0 for per-world leaves, None for the ones MJX-Warp shares.

    MJX-Warp keeps some buffers (contact pools sized by ``naconmax``, index tables such as
    ``_impl.cdof_tri_col``) once for all worlds; they must enter and leave ``vmap`` unbatched.
    Which ones is MJX-Warp's own table (``mjx.warp.types._BATCH_DIM``/``_NDIM``, read through
    its ``ffi._get_mapping_from_tree_path``: private, but the only place it is written down).

    Args:
      d: an ``mjx.Data`` (batched).

    Returns:
      A pytree like ``d`` of vmap axes (0 or None).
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
    GPU is present, else jax. ``sizing`` ("gpu" | "cpu", default the device's) picks the batch
    floor and checks per call a GPU or a CPU gets, e.g. to count a GPU run's calls on a CPU."""

    name = "mjx"
    # Mesh ids are static in MJX's Model, and MJX-Warp's kernels reject them vmapped: each mesh
    # (object, scale) keeps a model of its own; sizes, poses and masses vary per world.
    fixed_model_fields = frozenset({"geom_dataid"})

    def __init__(self, impl: str | None = None, naconmax_per_world: int | None = None, njmax: int | None = None,
                 min_bucket: int | None = None, checks_per_call: int | None = None, sizing: str | None = None):
        if impl is None:
            impl = "warp" if warp_available() and jax.default_backend() == "gpu" else "jax"
        if impl not in ("jax", "warp"):
            raise DexfactoryError(f"mjx impl must be 'jax' or 'warp', got {impl!r}")
        if impl == "warp" and not warp_available():
            raise DexfactoryError("mjx impl='warp' needs warp-lang: pip install 'dexfactory[warp]' (GPU machines)")
        self.impl = impl
        self.compile_cache = enable_compile_cache()
        # A new batch size costs MJX-Warp seconds of XLA compile, MJX-JAX minutes on a CPU.
        self.cheap_resize = impl == "warp"
        # Early stop keeps stopped worlds in the batch until the live ones are under half of
        # it: every new batch size is a compile per scene (cached on disk for later jobs), but
        # at tens of thousands of worlds a GPU's cost grows with the batch. Held grasps settle
        # and stop in the first second of a push, so most push batches shrink once or twice.
        self.compact_below = 0.5
        # Push checks per call (each call one device program): on a GPU a host round trip and
        # a batch re-upload per check cost more than keeping stopped worlds a few checks longer.
        if sizing not in (None, "gpu", "cpu"):
            raise DexfactoryError(f"mjx sizing must be 'gpu' or 'cpu' (default: the device's), got {sizing!r}")
        on_gpu = (sizing or ("gpu" if jax.default_backend() == "gpu" else "cpu")) == "gpu"
        self.checks_per_call = checks_per_call if checks_per_call is not None else (5 if on_gpu else 1)
        self.naconmax_per_world = naconmax_per_world
        self.njmax = njmax
        # Smallest padded batch: on a GPU a few dozen worlds cost what one does; on a CPU
        # padding is paid in full.
        self.min_bucket = min_bucket if min_bucket is not None else (64 if on_gpu else 1)
        self._models: dict[int, tuple] = {}
        self._blank_data: OrderedDict = OrderedDict()  # (model id, W, roomy) -> batched Data, a few recent
        self._graph_key = None  # the (model id, W, roomy) whose CUDA graphs Warp holds

    def _device_model(self, model: mujoco.MjModel):
        key = id(model)
        if key not in self._models:
            mjx = _mjx()
            mx = mjx.put_model(model, impl=self.impl)
            if self.impl == "warp":
                mx = scale_arrays_as_leaves(mx)
                # Buffer overflows are handled (run again roomy, see ``run``): no print per world and step.
                opt_impl = mx.opt._impl.replace(warn_overflow=int(mx.opt._impl.warn_overflow) & ~SIZE_OVERFLOWS)
                mx = mx.replace(opt=mx.opt.replace(_impl=opt_impl))
            self._models[key] = (model, mx)
        return self._models[key][1]

    def _pool_sizes(self, model: mujoco.MjModel, roomy: bool = False) -> tuple[int, int]:
        """MJX-Warp's contact pool per world and constraint rows per world.

        Contact pool (shared by all worlds): one contact per explicit pair, 24 to 64 a world.
        Constraint rows: the weld's 6 and one per limited joint (MJX-Warp carries them every
        step), plus ``condim`` rows for each of ``CONTACT_ROWS`` contacts, twice the most any
        world of the household validation set held (12, a coin pressed flat). Many solver
        kernels launch over every row of every world, so rows no world uses cost time. A
        world that overflows either is run again ``roomy`` (twice the pool, rows for twice the
        pool's contacts), which is what it used to be sized as, so no result depends on the
        tight sizing.
        """
        per_world = self.naconmax_per_world or int(np.clip(model.npair, 24, 64))
        condim = int(model.pair_dim.max()) if model.npair else 3
        fixed_rows = 6 * model.neq + int(model.jnt_limited.sum())
        rows = self.njmax or CONTACT_ROWS * condim + fixed_rows
        if roomy:
            return 2 * per_world, max(2 * rows, 2 * per_world * condim + fixed_rows)
        return per_world, rows

    @staticmethod
    def _ccd_slots(model: mujoco.MjModel) -> int:
        """CCD slots a world can take in one step: MJX-Warp counts them per pair of geom types,
        one per colliding pair, so the most pairs of one type that may need GJK/EPA bounds it."""
        counts: dict[tuple[int, int], int] = {}
        for i in range(model.npair):
            t = tuple(sorted((int(model.geom_type[model.pair_geom1[i]]), int(model.geom_type[model.pair_geom2[i]]))))
            if _CCD_TYPES & set(t) or t == (int(mujoco.mjtGeom.mjGEOM_BOX),) * 2:
                counts[t] = counts.get(t, 0) + 1
        return max(counts.values(), default=1)

    def _release_graphs(self, key) -> None:
        """Drop the CUDA graphs Warp captured for an earlier scene or batch size.

        MJX-Warp's FFI calls run as graphs that Warp captures and keeps (up to 32 per call
        site, keyed by buffer addresses), each holding its own scratch memory; the CCD's EPA
        buffers alone take gigabytes at tens of thousands of worlds. Graphs left from earlier
        chunks can fill a GPU mid-job (docs/architecture.md, tuning notes); re-capturing costs
        far less than a compile.
        """
        if self.impl != "warp" or key == self._graph_key:
            return
        if self._graph_key is not None:
            import warp as wp

            wp.clear_jax_callable_graph_cache()
        self._graph_key = key

    def _make_data(self, model: mujoco.MjModel, w: int, roomy: bool = False):
        """A batched blank Data for ``w`` worlds, reused across calls: making one allocates
        MJX-Warp's contact and constraint pools (JAX arrays are immutable, so sharing is safe)."""
        key = (id(model), w, roomy)
        if key in self._blank_data:
            self._blank_data.move_to_end(key)
            return self._blank_data[key]
        d = self._new_data(model, w, roomy)
        self._blank_data[key] = d
        while len(self._blank_data) > 8:
            self._blank_data.popitem(last=False)
        return d

    def _new_data(self, model: mujoco.MjModel, w: int, roomy: bool = False):
        mjx = _mjx()
        if self.impl == "warp":
            per_world, njmax = self._pool_sizes(model, roomy)
            # MJX-Warp sizes the CCD buffers by the whole contact pool unless told; the bound
            # per world is smaller (a bottle: 51 box-mesh pairs of 63), and a world that
            # overflows it is run again roomy (twice the slots) like any other overflow.
            ccd = min(per_world, self._ccd_slots(model) * (2 if roomy else 1))
            kw = dict(impl="warp", naconmax=per_world * w, naccdmax=ccd * w, njmax=njmax)
        else:
            kw = dict(impl="jax")

        def blank():
            d = mjx.make_data(model, **kw)
            axes = jax.tree.leaves(data_axes(d), is_leaf=lambda a: a is None)
            leaves, tree = jax.tree.flatten(d)
            return jax.tree.unflatten(tree, [jnp.broadcast_to(x, (w,) + x.shape) if a is not None else x
                                             for x, a in zip(leaves, axes)])

        # One program per (model, W): MJX's make_data run eagerly compiles a few one-op programs.
        return jax.jit(blank)()

    def run(
        self,
        scene,
        schedule: Schedule,
        state: State,
        params: WorldParams | None = None,
        record: tuple[str, ...] = ("qpos",),
    ) -> Rollout:
        """Run ``schedule`` from ``state``; the batch is padded to a bucket size (see ``bucket``).

        Worlds that overflowed MJX-Warp's tight contact or constraint buffers are run again
        with roomy ones (see ``_pool_sizes``); a world that overflows those too is reported
        diverged: its physics dropped contacts.

        Args:
          scene, schedule, state, params, record: as :meth:`dexfactory.sim.Backend.run`.

        Returns:
          A ``Rollout`` (records, final state, diverged worlds).
        """
        check_schedule(scene, schedule, state)
        out = self._run_padded(scene, schedule, state, params, record, roomy=False)
        over = out.info.pop("overflowed")
        if over.any():
            rows = np.flatnonzero(over)
            again = self._run_padded(scene, Schedule(tuple(_take_phase(p, rows) for p in schedule.phases)),
                                     state.take(rows), None if params is None else params.take(rows), record,
                                     roomy=True)
            out.records = {k: v.copy() for k, v in out.records.items()}  # device arrays are read-only
            out.final = out.final.take(np.arange(state.n_worlds))
            out.diverged = out.diverged.copy()
            for k, v in again.records.items():
                out.records[k][rows] = v
            for f in _STATE_FIELDS:
                getattr(out.final, f)[rows] = getattr(again.final, f)
            out.carry = {k: v.copy() for k, v in out.carry.items()}
            for k, v in again.carry.items():
                out.carry[k][rows] = v
            out.diverged[rows] = again.diverged | again.info.pop("overflowed")
            out.info["rerun_roomy"] = int(rows.size)
        return out

    def _run_padded(self, scene, schedule: Schedule, state: State, params: WorldParams | None,
                    record: tuple[str, ...], roomy: bool) -> Rollout:
        w = state.n_worlds
        # Reruns come in all sizes; a coarser floor keeps them to a few compiles per scene.
        b = bucket(w, 4 * self.min_bucket if roomy else self.min_bucket)
        if b == w:
            return self._run(scene, schedule, state, params, record, roomy)
        # MJX compiles once per world count: pad with copies of world 0, then drop them.
        rows = np.concatenate([np.arange(w), np.zeros(b - w, dtype=int)])
        out = self._run(
            scene,
            Schedule(tuple(_take_phase(p, rows) for p in schedule.phases)),
            state.take(rows),
            None if params is None else params.take(rows),
            record,
            roomy,
        )
        keep = np.arange(w)
        out.records = {k: v[:w] for k, v in out.records.items()}
        out.final = out.final.take(keep)
        out.diverged = out.diverged[:w]
        out.carry = {k: v[:w] for k, v in out.carry.items()}
        out.info["overflowed"] = out.info["overflowed"][:w]
        return out

    def _run(self, scene, schedule: Schedule, state: State, params: WorldParams | None, record: tuple[str, ...],
             roomy: bool = False) -> Rollout:
        m = scene.model
        w = state.n_worlds
        mx = self._device_model(m)
        self._release_graphs((id(m), w, roomy))
        fields = _device_world_fields(scene, params, mx)
        if fields:
            mx = mx.tree_replace(fields)
        d = self._make_data(m, w, roomy)
        d = d.replace(**{f: to_device(getattr(state, f).reshape((w,) + getattr(d, f).shape[1:])) for f in _STATE_FIELDS})

        records: dict[str, list] = {f: [] for f in record}
        ctrl = to_device(state.ctrl)
        mocap = to_device(state.mocap_pos.reshape(w, m.nmocap, 3))
        carry: dict = {}
        for phase in schedule.phases:
            if isinstance(phase, Loop):
                run_loop = _loop_fn(self.impl, phase.rule, tuple(record), tuple(sorted(fields)))
                d, ctrl, mocap, recs, carry = run_loop(
                    mx, d, ctrl, mocap, {k: to_device(v) for k, v in phase.inputs.items()},
                    {k: to_device(v) for k, v in phase.carry.items()}, np.int32(phase.iterations), np.int32(phase.steps))
                for f in record:
                    records[f].append(np.asarray(recs[f]))  # (W, 1, ...)
                continue
            target = ctrl if phase.ctrl is None else to_device(phase.ctrl)
            mtarget = mocap if phase.mocap_pos is None else to_device(phase.mocap_pos)
            xfrc = _device_xfrc(scene, phase, w)
            run_phase = _phase_fn(self.impl, phase.n_records, tuple(record), tuple(sorted(fields)))
            d, recs = run_phase(mx, d, (ctrl, mocap), (target, mtarget), xfrc, np.int32(phase.steps),
                                np.int32(phase.chunk))
            for f in record:
                records[f].append(np.asarray(recs[f]).swapaxes(0, 1))  # (W, R_phase, ...)
            ctrl, mocap = target, mtarget
        d = d.replace(ctrl=ctrl)
        final = State(**{f: np.asarray(getattr(d, f)).reshape(getattr(state, f).shape) for f in _STATE_FIELDS})
        diverged = ~np.isfinite(final.qpos).all(axis=1) | ~np.isfinite(final.qvel).all(axis=1)
        # MJX-Warp's overflow flags are sticky over a run (reset only by reset_data).
        overflowed = ((np.asarray(d._impl.overflow) & SIZE_OVERFLOWS) != 0) if self.impl == "warp" else np.zeros(w, bool)
        return Rollout(
            records={f: np.concatenate(v, axis=1) for f, v in records.items()},
            record_phase=schedule.record_phase,
            final=final,
            diverged=diverged,
            steps=schedule.total_steps,
            info={"impl": self.impl, "overflowed": overflowed.reshape(w)},
            carry={k: np.asarray(v) for k, v in carry.items()},
        )


def _device_world_fields(scene, params: WorldParams | None, mx) -> dict:
    """``world_fields`` on the device, built from the distinct rows of ``params`` only, each in
    the layout of ``mx``'s field with one more axis for the worlds.

    Batches repeat rows (forked pushes, padding, nominal worlds): building the (W, ...)
    model fields on the host for 400K worlds took seconds a call, gathering them here
    does not.
    """
    if params is None:
        return {}
    table = np.stack([np.asarray(v, dtype=float) for v in params.as_dict().values()], axis=1)
    if (table == table[0]).all():  # one physics for all worlds (no randomisation): skip the sort
        first, inverse = np.zeros(1, dtype=int), np.zeros(len(table), dtype=int)
    else:
        # Rows as one opaque value each: a 1-D sort, several times faster than
        # np.unique(axis=0), and this runs for every push interval of a chunk.
        rows = np.ascontiguousarray(table).view(np.dtype((np.void, table.dtype.itemsize * table.shape[1])))
        _, first, inverse = np.unique(rows.ravel(), return_index=True, return_inverse=True)
    # The distinct rows padded to a bucket size, so the gather compiles a handful of shapes.
    first = np.concatenate([first, np.full(bucket(len(first), 8) - len(first), first[0])])
    tables = world_fields(scene, params.take(first))
    # MJX lays some arrays out its own way (geom_aabb (ngeom, 2, 3), MuJoCo's (ngeom, 6)).
    shapes = tuple((k, (len(inverse),) + tuple(getattr(mx, k).shape)) for k in sorted(tables))
    return _gather_worlds(tables, to_device(inverse.reshape(-1)), shapes)


@functools.partial(jax.jit, static_argnums=2)
def _gather_worlds(tables: dict, rows: jax.Array, shapes: tuple) -> dict:
    """Per-world model fields gathered from the distinct rows and laid out as ``shapes`` ((name,
    shape) pairs), in one compiled function (eager reshapes would compile once per shape)."""
    return {k: tables[k][rows].reshape(shape) for k, shape in shapes}


def _device_xfrc(scene, phase: Phase, w: int):
    """``phase_xfrc`` built on the device when the phase only pushes the object: the (W, nbody,
    6) host array of a push interval is 70 MB at 74K worlds, for a (W, 3) force."""
    if phase.xfrc is not None or phase.object_force is None:
        return to_device(phase_xfrc(scene, phase, w))
    return _object_xfrc(to_device(phase.object_force, np.float32), w, int(scene.model.nbody),
                        int(scene.object_body))


@functools.partial(jax.jit, static_argnums=(1, 2, 3))
def _object_xfrc(force: jax.Array, w: int, nbody: int, body: int) -> jax.Array:
    """(w, nbody, 6) applied wrenches: ``force`` ((3,) or (w, 3)) on ``body``, nothing else."""
    return jnp.zeros((w, nbody, 6)).at[:, body, :3].set(jnp.broadcast_to(force, (w, 3)))


def _take_phase(phase, rows: np.ndarray):
    if isinstance(phase, Loop):
        return phase.take(rows)
    per_world = ("ctrl", "mocap_pos", "object_force", "xfrc")
    return replace(phase, **{k: getattr(phase, k)[rows] for k in per_world if getattr(phase, k) is not None})


def _per_world(fn, d):
    """``fn(model, data)`` (an MJX function) vmapped over the worlds of ``d``'s flat leaves:
    ``(mx, fields, leaves) -> leaves``, ``fields`` the per-world model fields (axis 0).

    vmap over flat leaf lists, not over the Model/Data pytrees: an in_axes prefix with None
    leaves does not flatten against MJX-Warp's Data/Model under every jax release.
    """
    d_tree = jax.tree.structure(d)
    d_axes = jax.tree.leaves(data_axes(d), is_leaf=lambda a: a is None)

    def flat(mx, fields, leaves):
        d = jax.tree.unflatten(d_tree, leaves)
        return jax.tree.leaves(fn(mx.tree_replace(fields) if fields else mx, d))

    return jax.vmap(flat, in_axes=(None, 0, d_axes), out_axes=d_axes)


@functools.lru_cache(maxsize=64)
def _phase_fn(impl: str, n_records: int, record: tuple[str, ...], batched_fields: tuple[str, ...]):
    """A jitted phase: scan over ``n_records`` records, each a loop over ``chunk`` steps with
    a ramped ctrl.

    ``steps`` and ``chunk`` are traced arguments, so phases of any length with the same number
    of records share one compile per (model structure, batch size); on MJX-Warp all scales of an
    object share one (see ``SCALE_ARRAYS``).
    ``batched_fields`` are the model fields that carry one row per world (vmap axis 0).
    """
    mjx = _mjx()
    del impl  # part of the cache key only

    def run(mx, d, start, target, xfrc, steps, chunk):
        (ctrl0, mocap0), (ctrl1, mocap1) = start, target
        fields = {k: getattr(mx, k) for k in batched_fields}
        d_leaves, d_tree = jax.tree.flatten(d)
        step_leaves = _per_world(mjx.step, d)

        def one_step(k, leaves):
            alpha = (k + 1.0) / steps
            d = jax.tree.unflatten(d_tree, leaves).replace(
                ctrl=ctrl0 + (ctrl1 - ctrl0) * alpha,
                mocap_pos=mocap0 + (mocap1 - mocap0) * alpha,
                xfrc_applied=xfrc,
            )
            return step_leaves(mx, fields, jax.tree.leaves(d))

        def one_chunk(leaves, first):
            leaves = jax.lax.fori_loop(first, first + chunk, one_step, leaves)
            d = jax.tree.unflatten(d_tree, leaves)
            return leaves, {f: getattr(d, f) for f in record}

        leaves, recs = jax.lax.scan(one_chunk, d_leaves, jnp.arange(n_records, dtype=jnp.int32) * chunk)
        return jax.tree.unflatten(d_tree, leaves), recs

    return jax.jit(run)


@functools.lru_cache(maxsize=16)
def _loop_fn(impl: str, rule, record: tuple[str, ...], batched_fields: tuple[str, ...]):
    """A jitted :class:`~dexfactory.sim.schedule.Loop`: ``iterations`` blocks, each the rule
    (traced with ``jax.numpy``) and then ``steps`` physics steps, all in one device program.

    ``iterations`` and ``steps`` are traced, so loops of any length share one compile per
    (rule, model structure, batch size); the rule's arrays are arguments, not constants.
    """
    mjx = _mjx()
    del impl  # part of the cache key only

    def run(mx, d, ctrl, mocap, inputs, carry, iterations, steps):
        fields = {k: getattr(mx, k) for k in batched_fields}
        d_leaves, d_tree = jax.tree.flatten(d)
        step_leaves = _per_world(mjx.step, d)
        # Block 0 reads the starting state's kinematics, as the cpu engine's Batch.forward gives it.
        d_leaves = _per_world(mjx.kinematics, d)(mx, fields, d_leaves)

        def block(k, c):
            leaves, ctrl, mocap, carry = c
            d = jax.tree.unflatten(d_tree, leaves)
            writes, new_carry = rule(jnp, k, {f: getattr(d, f) for f in rule.reads}, inputs, carry)
            carry = {n: new_carry[n].astype(v.dtype).reshape(v.shape) for n, v in carry.items()}
            if "ctrl" in writes:
                ctrl = writes["ctrl"].astype(ctrl.dtype).reshape(ctrl.shape)
            if "mocap_pos" in writes:
                mocap = writes["mocap_pos"].astype(mocap.dtype).reshape(mocap.shape)
            xfrc = writes["xfrc"].astype(d.xfrc_applied.dtype) if "xfrc" in writes else jnp.zeros_like(d.xfrc_applied)
            new = {"ctrl": ctrl, "mocap_pos": mocap, "xfrc_applied": xfrc.reshape(d.xfrc_applied.shape)}
            if "qpos" in writes:
                new["qpos"] = writes["qpos"].astype(d.qpos.dtype).reshape(d.qpos.shape)
            leaves = jax.lax.fori_loop(0, steps, lambda _, lv: step_leaves(mx, fields, lv), jax.tree.leaves(d.replace(**new)))
            return leaves, ctrl, mocap, carry

        leaves, ctrl, mocap, carry = jax.lax.fori_loop(0, iterations, block, (d_leaves, ctrl, mocap, carry))
        d = jax.tree.unflatten(d_tree, leaves)
        return d, ctrl, mocap, {f: getattr(d, f)[:, None] for f in record}, carry

    return jax.jit(run)
