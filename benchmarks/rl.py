"""The closed-loop stage's PPO run as a benchmark: compile time, training env steps/s, returns.

    python benchmarks/rl.py --work /tmp/rl-bench [--grasps JOB] [--config dexfactory/rl/configs/tiny-cpu.yaml]

Without ``--grasps`` the bundled example grasps are written as a job first (tests/example_job.py).
Writes ``benchmarks/results/rl-<device>-<config name>.json``: the metrics lines, seconds to the
first line (compiles), env steps/s after it, first and last mean return and success.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "tests"))

from device_info import cpu_model, write_result  # noqa: E402


def device_name() -> str:
    import jax

    d = jax.devices()[0]
    if d.platform != "cpu":
        return f"{d.platform}-{d.device_kind}".replace(" ", "_").lower()
    return f"cpu-{os.cpu_count()}core"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--work", type=Path, required=True, help="scratch directory (the run goes in WORK/run)")
    ap.add_argument("--grasps", type=Path, help="synthesis job directory [the bundled examples]")
    ap.add_argument("--config", type=Path, default=HERE.parent / "dexfactory" / "rl" / "configs" / "tiny-cpu.yaml")
    ap.add_argument("--hand", default="allegro")
    ap.add_argument("--out", type=Path, help="result JSON [benchmarks/results/rl-<device>-<config>.json]")
    args = ap.parse_args()

    import jax

    from dexfactory.rl.config import RLConfig
    from dexfactory.rl.train import train

    grasps = args.grasps
    if grasps is None:
        from example_job import write_example_job

        grasps = args.work / "job"
        if not grasps.exists():
            write_example_job(grasps, hand=args.hand)
    config = RLConfig.from_yaml(args.config)
    t0 = time.perf_counter()
    s = train(args.work / "run", hand=args.hand, types=None, config=config, grasps=grasps)
    wall = time.perf_counter() - t0
    lines = s.metrics
    first, last = lines[0], lines[-1]
    sps = (last["step"] - first["step"]) / max(last["time_s"] - first["time_s"], 1e-9)
    report = {
        "benchmark": "rl", "device": device_name(), "cpu": cpu_model(), "jax_backend": jax.default_backend(),
        "config": str(args.config.name), "hand": args.hand, "grasps": str(grasps), "env_steps": s.steps,
        "resumed_from": s.resumed_from, "wall_s": round(wall, 1),
        "seconds_to_first_update": first["time_s"], "train_env_steps_per_s": round(sps, 1),
        "return_first": first["sum_reward"], "return_last": last["sum_reward"],
        "success_first": first["success"], "success_last": last["success"],
        "metrics": lines,
    }
    out = args.out or HERE / "results" / f"rl-{device_name()}-{args.config.stem}.json"
    write_result(report, out)
    print(f"{out}: {s.steps} env steps in {wall:.0f} s ({first['time_s']:.0f} s to the first update), "
          f"{sps:.1f} env steps/s after it; return {first['sum_reward']:.3f} -> {last['sum_reward']:.3f}")


if __name__ == "__main__":
    main()
