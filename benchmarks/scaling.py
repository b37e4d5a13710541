"""Validated grasps/s of the Ray-distributed synthesis job against the number of workers.

    python benchmarks/scaling.py --workers 1,2 [--n 200] [--engine cpu|mjx] [--address auto]
        [--config JOB.yaml] [--work-dir DIR [--reuse-reference]] [--out benchmarks/results/scaling-<device>.json]

One job config (the quick start's, cut to ``--n`` and one round unless ``--config`` says
otherwise) runs first in one process (the reference), then once per worker count over Ray:
a local cluster of that many CPUs (``--address local``, the default) or, with ``--address``,
the running cluster, whose workers are limited to the count (one per GPU for mjx). Every run
reuses the reference's stage-1 plan (the driver's serial part, timed once and reported
apart), so the figures are of what Ray spreads: stage 2, validation and tactile. Each run is
checked against the reference with ``compare_jobs.compare`` (every shard dataset equal).
Efficiency of n workers = rate(n) / (n x rate(1)). ``--reuse-reference`` keeps a finished
reference in ``--work-dir`` (a job of this config, else the job refuses it) and takes its times
from its manifest, so on a slow shared machine the reference and the Ray runs can be two
invocations, each shorter.
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from compare_jobs import compare  # noqa: E402
from device_info import cpu_cores, cpu_model, write_result  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--workers", default="1,2", help="comma-separated worker counts")
    ap.add_argument("--n", type=int, default=200)
    ap.add_argument("--engine", choices=("cpu", "mjx"), default="cpu")
    ap.add_argument("--config", type=Path, default=None)
    ap.add_argument("--address", default="local", help="local (a cluster of N CPUs per run) or a cluster address")
    ap.add_argument("--work-dir", type=Path, default=None)
    ap.add_argument("--reuse-reference", action="store_true",
                    help="keep WORK_DIR/single if it is a finished job (its times from its manifest)")
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args(argv)

    import ray

    from dexfactory.synth.config import load_config
    from dexfactory.synth.distributed import RayExecutor, ray_config
    from dexfactory.synth.pipeline import run_job

    overrides = {} if args.config else {"max_rounds": 1, "candidates_per_round": 3 * args.n}
    cfg = ray_config(load_config(args.config, n=args.n, engine=args.engine, **overrides))
    work = args.work_dir or Path(tempfile.mkdtemp(prefix="scaling-"))
    from dexfactory.data import load_manifest

    ref = work / "single"
    reused = args.reuse_reference and (ref / "manifest.json").exists() and load_manifest(ref).get("complete", False)
    if not reused:
        shutil.rmtree(ref, ignore_errors=True)
    load_start = os.getloadavg()  # the machine may be shared: its load beside every figure
    t, cpu = time.perf_counter(), time.process_time()
    ref_wall = load_manifest(ref)["state"]["wall_seconds"] if reused else None
    summary = run_job(cfg, ref)  # a finished job of this config: only read back
    ref_wall = ref_wall if reused else time.perf_counter() - t
    ref_cpu = None if reused else time.process_time() - cpu  # stage 1 included
    align_s = sum(r.get("align_seconds", 0.0) for r in load_manifest(ref)["state"].get("rounds", {}).values())
    runs = [{"workers": 0, "mode": "one process", "wall_s": ref_wall - align_s, "wall_with_align_s": ref_wall, "align_s": align_s,
             "validated": summary.total_success, "rows": summary.total_rows,
             "cpu_with_align_s": ref_cpu, "load_average_after": None if reused else os.getloadavg(),
             "reused": reused}]
    for w in [int(x) for x in args.workers.split(",")]:
        out = work / f"ray-{w}"
        shutil.rmtree(out, ignore_errors=True)
        shutil.copytree(ref / "plans", out / "plans")  # stage 1 once: the runs time what Ray spreads
        if args.address == "local":
            ray.init(num_cpus=w, include_dashboard=False, logging_level="ERROR")
        else:
            ray.init(address=args.address, logging_level="ERROR")
        try:
            gpus = 1.0 if args.engine == "mjx" else 0.0
            ex = RayExecutor(cfg, args.address, gpus_per_worker=gpus)
            ex.workers = ex.workers[:w]  # a larger cluster: use only w of its slots
            t = time.perf_counter()
            s = run_job(cfg, out, executor=ex)
            wall = time.perf_counter() - t
            # CPU seconds of the workers' processes (context load included, as in wall_s): a worker
            # that got less than a core of a shared machine shows as cpu_per_worker_s < wall_s.
            cpu = ray.get([a.__ray_call__.remote(lambda self: time.process_time()) for a in ex.workers])
            ex.close()
        finally:
            ray.shutdown()
        runs.append({"workers": w, "mode": "ray", "wall_s": wall, "validated": s.total_success, "rows": s.total_rows,
                     "workers_cpu_s": sum(cpu), "cpu_per_worker_s": sum(cpu) / len(cpu),
                     "same_rows_as_one_process": not compare(ref, out, ignore_plan=set()),
                     "load_average_after": os.getloadavg()})
        print(runs[-1], flush=True)
    base = next((r for r in runs if r["workers"] == 1), None)
    for r in runs:
        r["validated_per_s"] = r["validated"] / r["wall_s"]
    for r in runs:  # after every rate: --workers in any order
        if r["mode"] == "ray" and base:
            r["efficiency"] = r["validated_per_s"] / (r["workers"] * base["validated_per_s"])
    result = {"benchmark": "scaling", "device": {"cpu": cpu_model(), "cores": cpu_cores(),
                                                    "load_average_start": load_start}, "engine": args.engine,
              "config": {"n": cfg.n, "batch_candidates": cfg.batch_candidates, "max_rounds": cfg.max_rounds,
                         "candidates_per_round": cfg.candidates_per_round, "types": cfg.types},
              "note": "ray runs reuse the one-process run's stage-1 plan (align_s, serial, on the driver; the one-process "
                      "wall_s leaves it out too); wall_s of a ray run includes its workers' start and context load",
              "runs": runs}
    out = args.out or Path(__file__).resolve().parent / "results" / f"scaling-{args.engine}-{cpu_cores()}core.json"
    write_result(result, out)
    print(out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
