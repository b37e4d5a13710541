"""Benchmark the synthesis job end to end: candidates/s, accepted grasps/s, acceptance per type.

Runs ``dexfactory.synth.pipeline.run_job`` into a fresh directory and writes a JSON result
(device named) to ``benchmarks/results/synth-<device>.json`` unless ``--out`` says otherwise.

    python benchmarks/synth.py --engine cpu --n 200
    python benchmarks/synth.py --engine mjx --impl warp --n 20000 --candidates-per-round 40000   # on a GPU
"""

from __future__ import annotations

import argparse
import json
import re
import resource
import sys
import tempfile
import time
from pathlib import Path

from device_info import cpu_cores, cpu_model


def device_name(engine: str) -> str:
    """The accelerator (mjx) or the CPU model (cpu), for the result file name and record."""
    if engine == "mjx":
        import jax

        dev = jax.devices()[0]
        return f"{dev.platform}-{getattr(dev, 'device_kind', 'unknown')}"
    return f"cpu-{cpu_cores()}core-{cpu_model()}"


def slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9]+", "-", text).strip("-").lower()[:60]


def gpu_peak_bytes() -> int | None:
    try:
        import jax

        stats = jax.devices()[0].memory_stats() or {}
        return int(stats.get("peak_bytes_in_use", 0)) or None
    except Exception:
        return None


class CompileMeter:
    """Seconds JAX spent tracing, lowering and compiling (its own monitoring events), in all
    and since the last ``lap``: on a GPU compile time, not physics, can bound a job."""

    EVENTS = ("/jax/core/compile/jaxpr_trace_duration", "/jax/core/compile/jaxpr_to_mlir_module_duration",
              "/jax/core/compile/backend_compile_duration")

    def __init__(self):
        import jax

        self.total = self._lap_start = 0.0
        self.compiles = 0
        jax.monitoring.register_event_duration_secs_listener(self._record)

    def _record(self, event, duration, **_):
        if event in self.EVENTS:
            self.total += duration
            self.compiles += event == self.EVENTS[-1]

    def lap(self) -> float:
        seconds, self._lap_start = self.total - self._lap_start, self.total
        return seconds


def print_progress(t0: float, meter: CompileMeter | None = None):
    """A ``run_job`` progress callback printing one line per event (seconds since ``t0``, and
    the compile seconds since the previous line)."""
    def progress(event, **info):
        extra = f" compile_s={meter.lap():.1f}" if meter else ""
        print(f"[{time.perf_counter() - t0:7.1f} s] {event} " + " ".join(f"{k}={v}" for k, v in info.items()) + extra,
              flush=True)
    return progress


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--engine", choices=("cpu", "mjx"), default="cpu")
    ap.add_argument("--impl", choices=("jax", "warp"), default=None)
    ap.add_argument("--n", type=int, default=200, help="validated grasps to produce")
    ap.add_argument("--hand", default="allegro")
    ap.add_argument("--objects", default="household")
    ap.add_argument("--types", default="all")
    ap.add_argument("--replicas", type=int, default=None)
    ap.add_argument("--candidates-per-round", type=int, default=None)
    ap.add_argument("--max-chunk", type=int, default=None)
    ap.add_argument("--rounds", type=int, default=None)
    ap.add_argument("--no-tactile", action="store_true")
    ap.add_argument("--job-dir", type=Path, default=None, help="where the shards go (default: a temp dir)")
    ap.add_argument("--out", type=Path, default=None, help="result JSON (default benchmarks/results/synth-<device>.json)")
    ap.add_argument("--progress", action="store_true", help="print a line per round and chunk (stdout)")
    ap.add_argument("--from-job", type=Path, default=None,
                    help="summarise an existing (possibly killed) job directory instead of running one")
    args = ap.parse_args(argv)

    from dexfactory.data import load_manifest
    from dexfactory.synth.config import load_config
    from dexfactory.synth.pipeline import run_job
    from dexfactory.synth.report import summarize

    cfg = load_config(None, hand=args.hand, objects=args.objects, types=args.types, n=args.n, engine=args.engine,
                      impl=args.impl, replicas=args.replicas, candidates_per_round=args.candidates_per_round,
                      max_chunk=args.max_chunk, max_rounds=args.rounds, tactile=False if args.no_tactile else None)
    device = device_name(args.engine)
    if args.from_job:
        job_dir = args.from_job
        manifest = load_manifest(job_dir)
        s = summarize(manifest)
        # A killed job never wrote its final wall time: stage 1 + the chunk times are a lower bound.
        wall = max(manifest["state"].get("wall_seconds", 0.0), s["align_seconds"] + s["seconds"])
        complete = manifest["complete"]
    else:
        job_dir = args.job_dir or Path(tempfile.mkdtemp(prefix="synth-bench-"))
        meter = CompileMeter()
        t0 = time.perf_counter()
        complete = run_job(cfg, job_dir, progress=print_progress(t0, meter) if args.progress else None).complete
        wall = time.perf_counter() - t0
        manifest = load_manifest(job_dir)
        s = summarize(manifest)
    per_type = {
        str(t): {
            "candidates": int(e["candidates"]), "refined": int(e["refined"]), "success": int(e["success"]),
            "acceptance": e["success"] / e["candidates"] if e["candidates"] else 0.0,
            "soft_success": e["soft_success_sum"] / e["refined"] if e["refined"] else 0.0,
        }
        for t, e in sorted(s["per_type"].items())
    }
    result = {
        "benchmark": "synth",
        "device": device,
        "engine": args.engine,
        "impl": args.impl,
        "python": sys.version.split()[0],
        "config": manifest["config"],
        "wall_seconds": wall,
        "stage_seconds": {"align": s["align_seconds"], **s["stage"]},
        "candidates": s["candidates"],
        "refined": s["rows"],
        "accepted_grasps": s["success"],
        "candidates_per_s": s["candidates"] / wall,
        "accepted_grasps_per_s": s["success"] / wall,
        "physics_steps_per_s": s["steps"] / max(s["seconds"], 1e-9),
        "compile_seconds": None if args.from_job else meter.total,
        "compiles": None if args.from_job else meter.compiles,
        "types_with_success": len(s["types_with_success"]),
        "acceptance_per_type": per_type,
        "replicas": manifest["config"]["replicas"],
        "peak_rss_bytes": None if args.from_job else resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024,
        "peak_device_bytes": gpu_peak_bytes() if args.engine == "mjx" else None,
        "job_dir": str(job_dir),
        "complete": complete,
    }
    out = args.out or Path(__file__).resolve().parent / "results" / f"synth-{slug(device)}-{args.engine}.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=1))
    print(json.dumps({k: result[k] for k in ("device", "engine", "accepted_grasps", "accepted_grasps_per_s",
                                              "candidates_per_s", "wall_seconds")}, indent=1))
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
