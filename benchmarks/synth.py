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
        self.by_function: dict[str, dict] = {}  # XLA builds and seconds per traced function's name
        jax.monitoring.register_event_duration_secs_listener(self._record)

    def _record(self, event, duration, fun_name=None, **_):
        if event in self.EVENTS:
            self.total += duration
            self.compiles += event == self.EVENTS[-1]
            entry = self.by_function.setdefault(str(fun_name), {"compiles": 0, "seconds": 0.0})
            entry["compiles"] += event == self.EVENTS[-1]
            entry["seconds"] += duration

    def lap(self) -> float:
        seconds, self._lap_start = self.total - self._lap_start, self.total
        return seconds


def _nbytes(obj) -> int:
    """Bytes of the numpy arrays in a dataclass, dict, tuple or array (what crosses to the device)."""
    import dataclasses

    import numpy as np

    if obj is None:
        return 0
    if isinstance(obj, np.ndarray):
        return obj.nbytes
    if isinstance(obj, dict):
        return sum(_nbytes(v) for v in obj.values())
    if isinstance(obj, (tuple, list)):
        return sum(_nbytes(v) for v in obj)
    if dataclasses.is_dataclass(obj):
        return sum(_nbytes(getattr(obj, f.name)) for f in dataclasses.fields(obj))
    return 0


class CallMeter:
    """Device-independent counts of one job, from wrapping the engines' entry points: calls of
    ``Backend.run``, the padded device runs under them (roomy reruns included), the phases each
    dispatches (one jitted program call each), the worlds per device run, the bytes of arrays
    crossing the run boundary each way, device models and blank batched Data made, and stage 1's
    optimiser calls. These measure the GPU path's shape (many small calls vs few big ones) on
    any machine, so the redesign can be compared without a GPU."""

    def __init__(self):
        self.counts = {"backend_run_calls": 0, "device_runs": 0, "device_worlds": 0, "phase_dispatches": 0,
                       "host_to_device_bytes": 0, "device_to_host_bytes": 0, "device_models": 0,
                       "blank_data_allocs": 0, "align_optimiser_calls": 0}
        self._wrap_engines()

    def _guard(self, hook, *args, **kwargs):
        # A counting hook must never break the job it measures: a failure is recorded instead.
        if hook is None:
            return
        try:
            hook(*args, **kwargs)
        except Exception as exc:  # noqa: BLE001
            self.counts["meter_errors"] = f"{type(exc).__name__}: {exc}"

    def _wrap(self, owner, name, before=None, after=None):
        original = getattr(owner, name)

        def wrapped(*args, **kwargs):
            self._guard(before, *args, **kwargs)
            out = original(*args, **kwargs)
            self._guard(after, out, *args, **kwargs)
            return out

        setattr(owner, name, wrapped)

    def _wrap_engines(self):
        c = self.counts
        from dexfactory.sim import cpu
        from dexfactory.synth import align

        def count_run(*_a, **_k):
            c["backend_run_calls"] += 1

        self._wrap(cpu.CpuBackend, "run", before=count_run)
        self._wrap(align, "_optimise_chunk", before=lambda *a, **k: c.__setitem__(
            "align_optimiser_calls", c["align_optimiser_calls"] + 1))
        try:
            from dexfactory.sim import mjx
        except ImportError:
            return
        self._wrap(mjx.MjxBackend, "run", before=count_run)

        def device_run_in(_self, scene, schedule, state, params=None, record=("qpos",), roomy=False):
            c["device_runs"] += 1
            c["device_worlds"] += state.n_worlds
            c["phase_dispatches"] += len(schedule.phases)
            c["host_to_device_bytes"] += _nbytes(state) + _nbytes(params) + _nbytes(schedule.phases)

        def device_run_out(out, *_a, **_k):
            c["device_to_host_bytes"] += _nbytes(out.records) + _nbytes(out.final)

        self._wrap(mjx.MjxBackend, "_run", before=device_run_in, after=device_run_out)
        models_before = {}

        def model_in(_self, model):
            models_before["n"] = len(_self._models)

        def model_out(_out, _self, model):
            c["device_models"] += len(_self._models) - models_before["n"]

        self._wrap(mjx.MjxBackend, "_device_model", before=model_in, after=model_out)
        self._wrap(mjx.MjxBackend, "_new_data", before=lambda *a, **k: c.__setitem__(
            "blank_data_allocs", c["blank_data_allocs"] + 1))

    def summary(self, compiles: int | None, accepted: int) -> dict:
        """The counts, and each per 1,000 accepted grasps."""
        out = dict(self.counts, xla_compiles=compiles)
        out["mean_worlds_per_device_run"] = (self.counts["device_worlds"] / self.counts["device_runs"]
                                             if self.counts["device_runs"] else None)
        per = 1000.0 / accepted if accepted else None
        out["per_1000_accepted"] = ({k: v * per for k, v in out.items()
                                     if isinstance(v, (int, float)) and not isinstance(v, bool) and not k.startswith("mean")} if per else None)
        return out


def print_progress(t0: float, meter: CompileMeter | None = None):
    """A ``run_job`` progress callback printing one line per event (seconds since ``t0``, and
    the compile seconds since the previous line)."""
    def progress(event, **info):
        extra = f" compile_s={meter.lap():.1f}" if meter else ""
        print(f"[{time.perf_counter() - t0:7.1f} s] {event} " + " ".join(f"{k}={v}" for k, v in info.items()) + extra,
              flush=True)
    return progress


def coverage_cells(cov: dict) -> dict:
    """The report's (type x category) grid as JSON: per type, its categories with candidates or
    rows ({candidates, refined, success}) and how many categories validated a grasp."""
    out = {}
    for t in cov["types"]:
        cells = {c: cov["cells"][(t, c)] for c in cov["categories"]
                 if cov["cells"][(t, c)]["candidates"] or cov["cells"][(t, c)]["refined"]}
        out[str(t)] = {"categories_with_success": sum(e["success"] > 0 for e in cells.values()), "cells": cells}
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--engine", choices=("cpu", "mjx"), default="cpu")
    ap.add_argument("--impl", choices=("jax", "warp"), default=None)
    ap.add_argument("--n", type=int, default=200, help="validated grasps to produce")
    ap.add_argument("--config", type=Path, default=None, help="job config YAML (the flags override its fields)")
    ap.add_argument("--hand", default=None)
    ap.add_argument("--objects", default=None)
    ap.add_argument("--types", default=None)
    ap.add_argument("--replicas", type=int, default=None)
    ap.add_argument("--candidates-per-round", type=int, default=None)
    ap.add_argument("--max-chunk", type=int, default=None)
    ap.add_argument("--rounds", type=int, default=None)
    ap.add_argument("--batch-candidates", type=int, default=None,
                    help="SynthConfig.batch_candidates (0 = each chunk alone; mjx default 16384)")
    ap.add_argument("--no-tactile", action="store_true")
    ap.add_argument("--sizing", choices=("gpu", "cpu"), default=None,
                    help="MJX batch floor and push checks per call of that device (default: this one's); "
                         "'gpu' on a CPU counts a GPU run's calls and compiles")
    ap.add_argument("--job-dir", type=Path, default=None, help="where the shards go (default: a temp dir)")
    ap.add_argument("--out", type=Path, default=None, help="result JSON (default benchmarks/results/synth-<device>.json)")
    ap.add_argument("--progress", action="store_true", help="print a line per round and chunk (stdout)")
    ap.add_argument("--from-job", type=Path, default=None,
                    help="summarise an existing (possibly killed) job directory instead of running one")
    ap.add_argument("--note", default=None, help="a remark stored with the result (how the machine was loaded, which calls ran)")
    args = ap.parse_args(argv)

    from dexfactory.data import load_manifest
    from dexfactory.synth.config import load_config
    from dexfactory.synth.pipeline import run_job
    from dexfactory.synth.report import coverage, summarize

    cfg = load_config(args.config, hand=args.hand, objects=args.objects, types=args.types, n=args.n, engine=args.engine,
                      impl=args.impl, replicas=args.replicas, candidates_per_round=args.candidates_per_round,
                      max_chunk=args.max_chunk, max_rounds=args.rounds, tactile=False if args.no_tactile else None,
                      batch_candidates=args.batch_candidates)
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
        if args.sizing and args.engine == "mjx":
            import functools

            import dexfactory.synth.context as context

            context.make_backend = functools.partial(context.make_backend, sizing=args.sizing)
        meter = CompileMeter()
        calls = CallMeter()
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
        "compiles_by_function": None if args.from_job else dict(
            sorted(meter.by_function.items(), key=lambda kv: -kv[1]["compiles"])),
        "calls": None if args.from_job else calls.summary(meter.compiles, s["success"]),
        "types_with_success": len(s["types_with_success"]),
        "acceptance_per_type": per_type,
        "objects": len(manifest.get("state", {}).get("objects", {})),
        "coverage": coverage_cells(coverage(manifest)),
        "replicas": manifest["config"]["replicas"],
        "peak_rss_bytes": None if args.from_job else resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024,
        "peak_device_bytes": gpu_peak_bytes() if args.engine == "mjx" else None,
        "job_dir": str(job_dir),
        "complete": complete,
        "note": args.note,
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
