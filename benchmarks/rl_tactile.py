"""What the tactile observation costs an environment step: ``env.step`` jitted and vmapped over B
environments, with and without ``env.tactile``, on the same grasps and physics.

    python benchmarks/rl_tactile.py [--hand allegro] [--batch 8] [--steps 20] [--grid 8x6]

The bundled example grasps (tests/example_job.py; Shadow's from tests/shadow_grasps.yaml) are the
reset set, the tiny CPU config's physics, nominal worlds. Writes
``benchmarks/results/rl-tactile-<device>-<hand>.json``: seconds per vmapped step with and
without the pads (medians of ``--steps`` interleaved steps, after the compiles), the pads'
reading alone (the same states, jit + vmap), and the compile times.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "tests"))

from device_info import cpu_model, write_result  # noqa: E402
from rl import device_name  # noqa: E402


def _stepper(env, batch: int):
    """A compiled ``jit(vmap(env.step))`` from B resets: ``(run_one_step, compile + first step s)``."""
    import jax
    import jax.numpy as jnp

    box = [jax.jit(jax.vmap(env.reset))(jax.random.split(jax.random.PRNGKey(0), batch))]
    step = jax.jit(jax.vmap(env.step))
    action = jnp.zeros((batch, env.action_size))

    def run() -> float:
        t0 = time.perf_counter()
        box[0] = step(box[0], action)
        jax.block_until_ready(box[0].obs)
        return time.perf_counter() - t0

    return run, run(), box


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hand", default="allegro")
    ap.add_argument("--batch", type=int, default=8)
    ap.add_argument("--steps", type=int, default=30)
    ap.add_argument("--grid", default="8x6", help="tactile taxels WxH")
    ap.add_argument("--out", type=Path)
    args = ap.parse_args()

    import jax
    import numpy as np

    from dexfactory.rl.config import RLConfig
    from dexfactory.rl.train import build_env
    from example_job import write_example_job

    width, height = (int(v) for v in args.grid.split("x"))
    grasp_file = HERE.parent / "tests" / "shadow_grasps.yaml" if args.hand == "shadow" else "examples"
    base = RLConfig.from_yaml(HERE.parent / "dexfactory" / "rl" / "configs" / "tiny-cpu.yaml").model_dump()
    rows, runs = {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        job = write_example_job(Path(tmp) / "job", hand=args.hand, grasp_file=grasp_file)
        for name, tactile in (("none", None), ("pads", {"width": width, "height": height, "surface_offset": 0.001})):
            doc = {**base, "env": {**base["env"], "tactile": tactile}}
            env = build_env(args.hand, None, RLConfig.model_validate(doc), job, randomization="none")
            runs[name], first, box = _stepper(env, args.batch)
            rows[name] = {"compile_and_first_step_s": round(first, 2), "observation_size": env.observation_size,
                          "pads": env.n_tactile}
        # The pads' reading alone, on the last states of the tactile environment.
        read = jax.jit(jax.vmap(env.tactile))
        jax.block_until_ready(read(box[0].pipeline_state))
        times = {"none": [], "pads": [], "reading": []}
        for _ in range(args.steps):  # interleaved: a shared machine's load drifts alike for both
            for name in ("none", "pads"):
                times[name].append(runs[name]())
            t0 = time.perf_counter()
            jax.block_until_ready(read(box[0].pipeline_state))
            times["reading"].append(time.perf_counter() - t0)
        for name in ("none", "pads"):
            rows[name]["step_s"] = round(float(np.median(times[name])), 5)
        rows["pads"]["reading_s"] = round(float(np.median(times["reading"])), 6)
        print(rows)
    report = {"benchmark": "rl-tactile", "device": device_name(), "cpu": cpu_model(),
              "jax_backend": jax.default_backend(), "hand": args.hand, "batch": args.batch, "steps": args.steps,
              "grid": [width, height], "substeps": RLConfig.model_validate(base).env.substeps, "rows": rows,
              "reading_share_of_step": round(rows["pads"]["reading_s"] / rows["none"]["step_s"], 4)}
    out = args.out or HERE / "results" / f"rl-tactile-{device_name()}-{args.hand}.json"
    write_result(report, out)
    print(f"{out}: {rows['none']['step_s'] * 1e3:.1f} ms per step without the pads, "
          f"{rows['pads']['step_s'] * 1e3:.1f} ms with them, their reading alone "
          f"{rows['pads']['reading_s'] * 1e3:.2f} ms ({args.batch} envs)")


if __name__ == "__main__":
    main()
