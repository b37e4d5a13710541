"""Sim episode benchmark: episodes/minute with rendering, and loader samples/s.

    python benchmarks/episodes.py --from runs/quickstart [--n 8] [--workers 2] [--width 640 --height 480]
    python benchmarks/episodes.py --from runs/quickstart --loaders-only DIR   # loaders over DIR's episodes
    python benchmarks/episodes.py --from runs/quickstart --measured DIR [--time-log T] [--load-log L]

``--measured`` records a finished ``dexfactory episodes`` run instead of rolling out: its rate
from ``episodes.json`` (each run's episodes and seconds), its CPU time from a ``/usr/bin/time -v``
log of the command, the load average from a file of ``uptime`` lines taken during it, then the
loaders over its episodes.

Rolls out ``--n`` episodes of the job's validated grasps into a fresh directory with the given
image size and cameras (default: 640x480 overview + wrist, RGB + depth, full phases, preset
``default``), then times the loaders over them: ``EpisodeDataset`` windows (obs_horizon 2,
action_horizon 16) with and without images, and ``GraspDataset`` rows of the job. Writes
``benchmarks/results/episodes-<device>.json`` (or ``--out``), naming the CPU and core count; the
machine's load average is recorded too (episodes/minute on a shared machine is a lower bound).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import tempfile
import time
from pathlib import Path

from device_info import cpu_cores, cpu_model, write_result

from dexfactory.data.loaders import EpisodeDataset, GraspDataset, iterate_batches
from dexfactory.episodes import EpisodeConfig, run_episodes

RESULTS = Path(__file__).resolve().parent / "results"


def loader_rate(dataset, batch_size: int, min_time: float) -> dict:
    """Samples/s of ``iterate_batches`` over ``dataset`` (shuffled), at least ``min_time`` s of batches."""
    n, t0, batches = 0, time.perf_counter(), 0
    epoch = 0
    while time.perf_counter() - t0 < min_time:
        for b in iterate_batches(dataset, batch_size, shuffle=True, seed=epoch):
            n += len(next(iter(b.values())))
            batches += 1
            if time.perf_counter() - t0 >= min_time:
                break
        epoch += 1
    dt = time.perf_counter() - t0
    return {"samples": n, "batches": batches, "seconds": round(dt, 3), "samples_per_s": round(n / dt, 1)}


def measure_loaders(episodes: Path, job: Path, depth: bool, min_time: float) -> dict:
    """Samples/s of the episode loader with and without frames, and of the grasp loader."""
    ds_img = EpisodeDataset(episodes, obs_horizon=2, action_horizon=16, depth=depth)
    ds_low = EpisodeDataset(episodes, obs_horizon=2, action_horizon=16, cameras=[], tactile=False)
    out = {
        "episodes_images_b32": loader_rate(ds_img, 32, min_time),
        "episodes_lowdim_b256": loader_rate(ds_low, 256, min_time),
        "grasps_b1024": loader_rate(GraspDataset(job), 1024, min_time),
        "episode_samples": len(ds_low), "cameras": ds_img.cameras, "depth": depth,
    }
    ds_img.close()
    return out


def _write(report: dict, out: Path) -> Path:
    write_result(report, out, indent=2)
    print(f"wrote {out}")
    return out


def loaders_only(args) -> Path:
    load_before = os.getloadavg()
    loaders = measure_loaders(args.loaders_only, args.source, not args.no_depth, args.min_time)
    report = {"benchmark": "episodes-loaders",
              "device": {"cpu_model": cpu_model(), "cpu_cores": cpu_cores(), "load_average_before": load_before,
                         "load_average_after": os.getloadavg()},
              "episodes": str(args.loaders_only), "source": str(args.source), "loader": loaders}
    print(json.dumps(loaders, indent=1))
    return _write(report, args.out or RESULTS / f"episodes-loaders-cpu-{cpu_cores()}core.json")


def _time_log_cpu_s(path: Path) -> tuple[float, int]:
    """User + system seconds from a ``/usr/bin/time -v`` log (the command and its workers) and the
    number of commands it covers (a resumed job appends one entry per run)."""
    total, entries = 0.0, 0
    for line in path.read_text().splitlines():
        key, _, value = line.strip().partition(": ")
        if key in ("User time (seconds)", "System time (seconds)"):
            total += float(value)
            entries += key.startswith("User")
    return total, entries


def _load_log(path: Path) -> dict:
    """Min / mean / max of the 1-minute load average over ``uptime`` lines."""
    loads = [float(line.split("load average:")[1].split(",")[0]) for line in path.read_text().splitlines()
             if "load average:" in line]
    if not loads:
        return {}
    return {"samples": len(loads), "min": min(loads), "mean": round(sum(loads) / len(loads), 2), "max": max(loads)}


def measured(args) -> Path:
    """The report of an episode directory written by ``dexfactory episodes`` (no rollout here)."""
    job = json.loads((args.measured / "episodes.json").read_text())
    cfg = EpisodeConfig.model_validate(job["config"])
    runs = job.get("runs", [])
    written = sum(r["written"] for r in runs)
    wall = sum(r["seconds"] for r in runs)
    files = sorted(args.measured.glob("ep-*.h5"))
    size_mb = sum(p.stat().st_size for p in files) / 1e6
    seconds = [e["seconds"] for e in job["episodes"].values()]
    cpu_s, cpu_written = None, 0
    if args.time_log:
        # a run killed together with its time process leaves no entry: the log covers the last runs
        cpu_s, entries = _time_log_cpu_s(args.time_log)
        cpu_written = sum(r["written"] for r in runs[len(runs) - entries:]) if entries else 0
    loaders = measure_loaders(args.measured, args.source, cfg.depth, args.min_time)
    report = {
        "benchmark": "episodes",
        "device": {"cpu_model": cpu_model(), "cpu_cores": cpu_cores(), "load_average_after": os.getloadavg(),
                   "load_average_during": _load_log(args.load_log) if args.load_log else None},
        "source": job["source"], "episodes": str(args.measured), "config": cfg.model_dump(mode="json"),
        "runs": runs,
        "episodes_written": written, "episodes_on_disk": len(files),
        "episodes_successful": sum(1 for e in job["episodes"].values() if e["success"]),
        "steps_per_episode": cfg.n_steps,
        "wall_s": round(wall, 1),
        "episodes_per_minute": round(60.0 * written / wall, 3) if wall > 0 else 0.0,
        "worker_seconds_per_episode_mean": round(sum(seconds) / len(seconds), 1) if seconds else None,
        "episode_mb_mean": round(size_mb / max(1, len(files)), 2),
        "cpu_s": round(cpu_s, 1) if cpu_s else None, "cpu_s_covers_episodes": cpu_written,
        "cpu_s_per_episode": round(cpu_s / cpu_written, 1) if cpu_s and cpu_written else None,
        "episodes_per_minute_if_cores_idle": round(60.0 * cpu_cores() * cpu_written / cpu_s, 3) if cpu_s else None,
        "loader": loaders,
    }
    print(json.dumps({k: report[k] for k in ("episodes_per_minute", "cpu_s_per_episode", "loader")}, indent=1))
    slug = f"cpu-{cpu_cores()}core-{cfg.width}x{cfg.height}-{len(cfg.cameras)}cam-{written}ep"
    return _write(report, args.out or RESULTS / f"episodes-{slug}.json")


def main(argv=None) -> Path:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--from", dest="source", type=Path, required=True, help="synthesis job directory")
    ap.add_argument("--n", type=int, default=8, help="episodes to roll out")
    ap.add_argument("--workers", type=int, default=None, help="processes [every core]")
    ap.add_argument("--width", type=int, default=640)
    ap.add_argument("--height", type=int, default=480)
    ap.add_argument("--cameras", default="overview,wrist")
    ap.add_argument("--no-depth", action="store_true")
    ap.add_argument("--keep", type=Path, default=None, help="write the episodes here (kept) instead of a temp dir")
    ap.add_argument("--min-time", type=float, default=5.0, help="s of loader batches per measurement")
    ap.add_argument("--loaders-only", type=Path, default=None, help="time the loaders over this episode directory only")
    ap.add_argument("--measured", type=Path, default=None, help="report this finished episode directory")
    ap.add_argument("--time-log", type=Path, default=None, help="with --measured: /usr/bin/time -v log of the run")
    ap.add_argument("--load-log", type=Path, default=None, help="with --measured: uptime lines taken during the run")
    ap.add_argument("--out", type=Path, default=None, help="JSON to write")
    args = ap.parse_args(argv)
    if args.loaders_only is not None:
        return loaders_only(args)
    if args.measured is not None:
        return measured(args)

    cfg = EpisodeConfig(width=args.width, height=args.height, cameras=args.cameras.split(","), depth=not args.no_depth)
    tmp = None
    if args.keep is None:
        tmp = Path(tempfile.mkdtemp(prefix="dexfactory-episodes-bench-"))
    out_dir = args.keep or tmp / "episodes"
    workers = args.workers or cpu_cores()
    load_before = os.getloadavg()
    cpu0 = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    times = []
    summary = run_episodes(args.source, out_dir, args.n, cfg, workers=workers,
                           progress=lambda e, i: (times.append(time.perf_counter() - t0), print(e, i, flush=True))
                           if e == "episode" else None)
    wall = time.perf_counter() - t0
    cpu1 = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu_s = sum(b.ru_utime + b.ru_stime - a.ru_utime - a.ru_stime for a, b in zip(cpu0, cpu1))
    load_after = os.getloadavg()
    size_mb = sum(p.stat().st_size for p in Path(out_dir).glob("*.h5")) / 1e6

    loaders = measure_loaders(out_dir, args.source, not args.no_depth, args.min_time)
    report = {
        "benchmark": "episodes",
        "device": {"cpu_model": cpu_model(), "cpu_cores": cpu_cores(), "load_average_before": load_before,
                   "load_average_after": load_after},
        "source": str(args.source),
        "config": cfg.model_dump(mode="json"),
        "workers": workers,
        "episodes_written": summary.written,
        "episodes_failed": len(summary.failed),
        "episodes_successful": summary.successes,
        "steps_per_episode": cfg.n_steps,
        "wall_s": round(wall, 1),
        "episodes_per_minute": round(60.0 * summary.written / wall, 3) if wall > 0 else 0.0,
        # after the first completion: excludes process start-up and the first JAX compile
        "episodes_per_minute_steady": round(60.0 * (len(times) - 1) / (times[-1] - times[0]), 3) if len(times) > 2 else None,
        "episode_mb_mean": round(size_mb / max(1, summary.written), 2),
        # CPU time of this process and its workers: what the rate would be with the cores to itself
        "cpu_s_per_episode": round(cpu_s / max(1, summary.written), 1),
        "episodes_per_minute_if_cores_idle": round(60.0 * cpu_cores() * summary.written / cpu_s, 3) if cpu_s else None,
        "loader": loaders,
    }
    slug = f"cpu-{cpu_cores()}core-{args.width}x{args.height}-{len(cfg.cameras)}cam"
    print(json.dumps({k: report[k] for k in ("episodes_per_minute", "episodes_per_minute_steady", "loader")}, indent=1))
    out = _write(report, args.out or RESULTS / f"episodes-{slug}.json")
    if tmp is not None:
        shutil.rmtree(tmp, ignore_errors=True)
    return out


if __name__ == "__main__":
    main()
