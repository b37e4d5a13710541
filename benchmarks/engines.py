"""Engine throughput on one hand + object scene: physics steps/s and validated grasps/s.

For each engine (cpu = mujoco.batch on all cores; mjx-jax; mjx-warp when warp-lang and a GPU
are present) and each batch size, two numbers:

- ``steps_per_s``: world-steps per second of a 0.8 s close-and-squeeze schedule (the
  validation test's approach) on B worlds, compile excluded (a warm-up run first);
- ``grasps_per_s``: grasp candidates validated per second by the full six-direction test
  (one nominal world per grasp, pushes forked from the squeeze; the cpu engine stops failed
  pushes early), compile excluded.

The grasps are, by default, the bundled example grasps of Allegro on the tennis ball (passing
and failing; a sphere, so every hand-object pair is a primitive collision). ``--grasps`` takes
any grasp source ``dexfactory validate`` reads (a YAML list, a synthesis job directory) and
``--object`` picks the object: e.g. a quick start's water-bottle grasps, whose object is a
convex mesh and so collides through GJK/EPA. The grasps (of the object's most common scale) are
tiled to B with 1 mm root-position jitter so worlds differ. Writes JSON naming the device.

    python benchmarks/engines.py --engines cpu,mjx-jax --batch-sizes 64,256 --out benchmarks/results/engines-cpu.json
    python benchmarks/engines.py --grasps runs/quickstart --object water_bottle --engines cpu --batch-sizes 256
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

import numpy as np
from device_info import cpu_cores, cpu_model, write_result


def device_info() -> dict:
    import jax

    dev = jax.devices()[0]
    return {
        "cpu": cpu_model(),
        "cpu_cores": cpu_cores(),
        "jax_backend": jax.default_backend(),
        "jax_device": getattr(dev, "device_kind", str(dev)),
        "jax_version": jax.__version__,
        "hostname": platform.node(),
    }


def load_group(source: str, object_id: str):
    """The grasp group of ``object_id`` in ``source`` (see ``dexfactory validate``), reduced to
    the object's most common scale (one scene)."""
    from dexfactory.validate.grasp_files import is_stored_grasps, load_grasp_file, load_stored_grasps, resolve_grasp_file

    path = resolve_grasp_file(source)
    groups = load_stored_grasps(path) if is_stored_grasps(path) else load_grasp_file(path)
    matching = [g for g in groups if g.object == object_id]
    if not matching:
        raise SystemExit(f"{path}: no grasps on {object_id!r}; objects there: {sorted({g.object for g in groups})}")
    group = matching[0]
    scale = np.round(group.grasps.object_scale, 6)
    values, counts = np.unique(scale, return_counts=True)
    keep = np.flatnonzero(scale == values[np.argmax(counts)])
    return group.hand, group.object_set, group.grasps.take(keep)


def make_grasps(base, n: int, seed: int = 0):
    from dexfactory.validate import Grasps

    g = base.take(np.arange(n) % len(base))
    rng = np.random.default_rng(seed)
    return Grasps(g.root_pos + rng.normal(scale=0.001, size=g.root_pos.shape), g.root_quat, g.pregrasp_q, g.grasp_q, g.squeeze_q,
                  g.object_scale)


def bench_engine(name: str, batch_sizes: list[int], repeats: int, group, object_id: str,
                 on_row=lambda row: None) -> list[dict]:
    """``group``: (hand name, object set, grasps) from :func:`load_group`."""
    from dexfactory.scene.assemble import assemble
    from dexfactory.scene.hands import load_hand
    from dexfactory.scene.objects import get_object
    from dexfactory.sim import Phase, Schedule, State, make_backend
    from dexfactory.validate import disturbance_test

    engine, _, impl = name.partition("-")
    backend = make_backend(engine, impl=impl or None) if engine == "mjx" else make_backend("cpu")
    hand_name, object_set, base = group
    hand, obj = load_hand(hand_name), get_object(object_id, set=object_set)
    scene = assemble(hand, obj, scale=float(base.object_scale[0]))
    rows = []
    for b in batch_sizes:
        g = make_grasps(base, b)
        state = State.initial(
            scene.model,
            scene.initial_qpos(g.pregrasp_q, root_pos=g.root_pos, root_quat=g.root_quat),
            ctrl=g.pregrasp_q,
            mocap_pos=g.root_pos[:, None],
            mocap_quat=g.root_quat[:, None],
        )
        sched = Schedule((Phase("grasp", 100, ctrl=g.grasp_q), Phase("squeeze", 100, ctrl=g.squeeze_q)))
        t0 = time.perf_counter()
        backend.run(scene, sched, state)  # warm-up (compiles on mjx)
        warm = time.perf_counter() - t0
        times = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            backend.run(scene, sched, state)
            times.append(time.perf_counter() - t0)
        step_t = float(np.median(times))

        t0 = time.perf_counter()
        disturbance_test(hand, obj, g, engine=backend, replicas=0)  # warm-up
        vwarm = time.perf_counter() - t0
        vt, labels = [], None
        for _ in range(repeats):
            t0 = time.perf_counter()
            res = disturbance_test(hand, obj, g, engine=backend, replicas=0)
            vt.append(time.perf_counter() - t0)
            labels = res.success
        val_t = float(np.median(vt))
        row = {
            "engine": name,
            "batch": b,
            "steps_per_s": b * sched.total_steps / step_t,
            "grasps_per_s": b / val_t,
            "validated_steps_per_s": res.steps / val_t,
            "success_rate": float(labels.mean()),
            "warmup_s": warm,
            "validate_warmup_s": vwarm,
            "schedule_s": step_t,
            "validate_s": val_t,
        }
        print(json.dumps({k: (round(v, 1) if isinstance(v, float) else v) for k, v in row.items()}), flush=True)
        rows.append(row)
        on_row(row)
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--engines", default="cpu,mjx-jax", help="comma list of cpu, mjx-jax, mjx-warp")
    ap.add_argument("--batch-sizes", default="64,256,1024", help="comma list, or per engine: 'cpu=1024,4096;mjx-warp=4096,65536'")
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--grasps", default="examples", help="grasp source: 'examples', a YAML grasp list, or a synthesis job directory")
    ap.add_argument("--object", default="tennis_ball", help="object id of the scene (its grasps in --grasps)")
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args()
    info = device_info()
    out = args.out or Path("benchmarks/results") / f"engines-{info['jax_backend']}-{info['cpu_cores']}core.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    results: list[dict] = []
    group = load_group(args.grasps, args.object)  # read once: a job directory is every shard
    scene = f"{group[0]} + {args.object}"

    def write(row=None) -> None:
        # Rewritten after every measurement, so a run cut short still leaves its numbers.
        if row is not None:
            results.append(row)
        write_result({"benchmark": "engines", "scene": scene, "grasps": args.grasps, "device": info, "results": results}, out)

    per_engine = {}
    if "=" in args.batch_sizes:
        for part in args.batch_sizes.split(";"):
            k, v = part.split("=")
            per_engine[k.strip()] = [int(x) for x in v.split(",")]
    for name in (n.strip() for n in args.engines.split(",")):
        sizes = per_engine.get(name) or [int(x) for x in args.batch_sizes.split(",")]
        try:
            bench_engine(name, sizes, args.repeats, group, args.object, on_row=write)
        except Exception as exc:  # report the engine that failed and go on with the others
            print(f"{name}: failed: {type(exc).__name__}: {exc}", flush=True)
            write({"engine": name, "error": f"{type(exc).__name__}: {exc}"})
    write()
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
