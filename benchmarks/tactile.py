"""Tactile renderer throughput: sensor frames/s for 3 sensors at 32x24 and 320x240.

Writes ``benchmarks/results/tactile-<device>.json`` (or ``--out``) naming the JAX device
(device_kind, platform) and the CPU model. The object is a mug-like compound of the household
set's mug (a 32-segment convex cylinder mesh, 34 half-spaces, plus three capsules), the worst
common case for the renderer; every world gets its own random pad and object poses around a
press, so most frames hold a contact patch.

    python benchmarks/tactile.py                          # CPU defaults
    python benchmarks/tactile.py --batch-sizes 1024,16384,131072 --hires-batch-sizes 16,128,512
"""

from __future__ import annotations

import argparse
import re
import sys
import time
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
from device_info import cpu_model, write_result
from scipy.spatial.transform import Rotation

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from dexfactory.tactile import Primitive, TactileConfig, object_arrays, render_batch  # noqa: E402
from dexfactory.scene.frames import quat_to_mat  # noqa: E402

N_SENSORS = 3
RESULTS = Path(__file__).resolve().parent / "results"


def mug_like() -> list[Primitive]:
    """The household mug's geometry (body r 40 mm, h 95 mm; a three-capsule handle)."""
    angles = np.linspace(0, 2 * np.pi, 32, endpoint=False)
    ring = np.stack([0.04 * np.cos(angles), 0.04 * np.sin(angles)], -1)
    body = np.concatenate([np.c_[ring, np.full(32, -0.0475)], np.c_[ring, np.full(32, 0.0475)]])
    side = np.array([np.cos(np.pi / 4), 0.0, np.sin(np.pi / 4), 0.0])
    return [
        Primitive("mesh", vertices=body),
        Primitive("capsule", np.array([0.006, 0.012]), np.array([0.052, 0.0, 0.03]), side),
        Primitive("capsule", np.array([0.006, 0.012]), np.array([0.052, 0.0, -0.03]), side),
        Primitive("capsule", np.array([0.006, 0.03]), np.array([0.064, 0.0, 0.0])),
    ]


def poses(batch: int, seed: int):
    """Pads pressed ~1 mm into the mug side from random directions around it."""
    rng = np.random.default_rng(seed)
    theta = rng.uniform(0, 2 * np.pi, (batch, N_SENSORS))
    z = rng.uniform(-0.03, 0.03, (batch, N_SENSORS))
    normal = -np.stack([np.cos(theta), np.sin(theta), np.zeros_like(theta)], -1)  # pad faces the mug
    depth = rng.uniform(-0.0005, 0.002, (batch, N_SENSORS, 1))
    pad_pos = -normal * (0.04 - depth) + np.stack([np.zeros_like(z), np.zeros_like(z), z], -1)
    # Pad z along `normal`, x along the mug axis: rotation whose third column is `normal`.
    x_axis = np.broadcast_to([0.0, 0.0, 1.0], normal.shape)
    y_axis = np.cross(normal, x_axis)
    rot = np.stack([x_axis, y_axis, normal], -1)
    # scipy's matrix -> quaternion (robust for every rotation), xyzw -> wxyz.
    quat = np.roll(Rotation.from_matrix(rot.reshape(-1, 3, 3)).as_quat(), 1, axis=-1).reshape(batch, N_SENSORS, 4)
    assert np.allclose(quat_to_mat(quat), rot, atol=1e-6)
    obj_pos = rng.normal(size=(batch, 3)) * 1e-4
    obj_quat = np.tile([1.0, 0.0, 0.0, 0.0], (batch, 1))
    return pad_pos, quat, obj_pos, obj_quat




def measure(config: TactileConfig, batch: int, arrays, min_time: float, seed: int) -> dict:
    pad_pos, pad_quat, obj_pos, obj_quat = (jnp.asarray(a, jnp.float32) for a in poses(batch, seed))
    start = time.perf_counter()
    frame = render_batch(pad_pos, pad_quat, obj_pos, obj_quat, arrays, config)
    jax.block_until_ready(frame)
    first_call = time.perf_counter() - start
    contact_fraction = float(np.asarray(frame.in_contact).mean())
    reps, elapsed = 0, 0.0
    start = time.perf_counter()
    while elapsed < min_time or reps < 3:
        frame = render_batch(pad_pos, pad_quat, obj_pos, obj_quat, arrays, config)
        jax.block_until_ready(frame)
        reps += 1
        elapsed = time.perf_counter() - start
    per_call = elapsed / reps
    return {
        "batch_size": batch,
        "sensors": N_SENSORS,
        "width": config.width,
        "height": config.height,
        "first_call_s": round(first_call, 4),
        "calls": reps,
        "seconds_per_call": per_call,
        "world_frames_per_s": batch / per_call,
        "sensor_frames_per_s": batch * N_SENSORS / per_call,
        "sensors_in_contact": contact_fraction,
    }


def main(argv=None) -> Path:
    gpu = jax.devices()[0].platform != "cpu"
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--batch-sizes", default="4096,32768,131072" if gpu else "16,128,1024",
                        help="worlds per call at 32x24 (comma-separated)")
    parser.add_argument("--hires-batch-sizes", default="16,128,512" if gpu else "1,4,16",
                        help="worlds per call at 320x240 (comma-separated)")
    parser.add_argument("--min-time", type=float, default=1.0, help="seconds of timed calls per point")
    parser.add_argument("--out", type=Path, default=None, help="JSON to write")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    device = jax.devices()[0]
    slug = re.sub(r"[^a-z0-9]+", "-", f"{device.device_kind}".lower()).strip("-") or device.platform
    out = args.out or RESULTS / f"tactile-{slug}.json"
    arrays = object_arrays(mug_like())
    results = []
    for (width, height), sizes in (((32, 24), args.batch_sizes), ((320, 240), args.hires_batch_sizes)):
        config = TactileConfig(width=width, height=height)
        for batch in [int(b) for b in sizes.split(",") if b.strip()]:
            point = measure(config, batch, arrays, args.min_time, args.seed)
            results.append(point)
            print(f"{width}x{height} batch {batch:>7}: {point['sensor_frames_per_s']:>14,.0f} sensor frames/s "
                  f"(first call {point['first_call_s']:.2f} s, {point['sensors_in_contact']:.0%} sensors in contact)",
                  flush=True)
    best = {f"{w}x{h}": max(p["sensor_frames_per_s"] for p in results if (p["width"], p["height"]) == (w, h))
            for w, h in ((32, 24), (320, 240)) if any((p["width"], p["height"]) == (w, h) for p in results)}
    report = {
        "benchmark": "tactile",
        "device": {"platform": device.platform, "device_kind": device.device_kind, "count": jax.device_count()},
        "cpu_model": cpu_model(),
        "cpu_count": __import__("os").cpu_count(),
        "jax_version": jax.__version__,
        "object": "mug-like: 34-plane convex cylinder + 3 capsules",
        "target_32x24_sensor_frames_per_s_h100": 100_000,
        "best_sensor_frames_per_s": best,
        "results": results,
    }
    write_result(report, out, indent=2)
    print(f"wrote {out}")
    return out


if __name__ == "__main__":
    main()
