"""Jobs over a real Ray cluster on 127.0.0.1: the synthesis job with a worker killed mid-unit, the
same rows as the single-process job, a unit that keeps failing reported with its error; and
``episodes --ray`` / ``transfer --ray``, the same episodes and trial rows as without."""

from __future__ import annotations

import dataclasses
import json
import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from dexfactory.cluster import WorkerPool, connect, small_units, split_runs
from dexfactory.data import load_manifest, open_grasps
from dexfactory.data.episodes import list_episodes, read_episode
from dexfactory.episodes import EpisodeConfig, run_episodes
from dexfactory.mix.transfer import read_trials, run_transfer
from dexfactory.synth.config import load_config
from dexfactory.synth.distributed import UnitFailed, split_wave
from dexfactory.synth.pipeline import run_job

ray = pytest.importorskip("ray", reason="the ray extra is not installed")
psutil = pytest.importorskip("psutil")

sys.path.insert(0, str(Path(__file__).parent))
from example_job import write_example_job  # noqa: E402
from test_synth_job import tiny_config  # noqa: E402

RAY = shutil.which("ray", path=str(Path(sys.executable).parent)) or "ray"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """A Ray head on 127.0.0.1 with 2 CPUs (two worker processes), stopped at the end.

    Ray 2.61 starts clusters with token authentication on: the cluster gets a token of its own
    (``RAY_AUTH_TOKEN``), given to the job's processes and to this one, not written to ~/.ray."""
    tmp = tmp_path_factory.mktemp("ray")
    port = _free_port()
    auth = {"RAY_AUTH_MODE": "token", "RAY_AUTH_TOKEN": secrets.token_hex(32)}
    saved = {k: os.environ.get(k) for k in auth}
    os.environ.update(auth)  # this process connects too (ray.init in the failing-unit test)
    env = dict(os.environ, RAY_USAGE_STATS_ENABLED="0")
    try:
        start = subprocess.run([RAY, "start", "--head", "--node-ip-address=127.0.0.1", f"--port={port}", "--num-cpus=2",
                                "--include-dashboard=false", "--disable-usage-stats", f"--temp-dir={tmp / 'r'}"],
                               env=env, capture_output=True, text=True, timeout=180)
        assert start.returncode == 0, start.stdout[-2000:] + start.stderr[-2000:]
        yield dict(address=f"127.0.0.1:{port}", env=env, tmp=tmp)
    finally:
        subprocess.run([RAY, "stop", "--force"], env=env, capture_output=True, timeout=120)
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


@pytest.fixture(scope="module")
def reference(cluster):
    """The single-process job of the config the Ray run uses (waves of 24 candidates)."""
    tmp = cluster["tmp"]
    cfg = yaml.safe_load(tiny_config(tmp).read_text()) | {"types": "11,14", "max_rounds": 1, "batch_candidates": 24}
    path = tmp / "ray_job.yaml"
    path.write_text(yaml.safe_dump(cfg))
    run_job(load_config(path), tmp / "single")
    return path, tmp / "single"


def _rows(out: Path):
    g = open_grasps(out)
    order = np.lexsort((g["grasp_q"][:, 0], g["template_id"], g["object_id"]))
    return {k: np.asarray(g[k])[order] for k in ("object_id", "template_id", "grasp_type", "root_pos", "grasp_q",
                                                 "squeeze_q", "pregrasp_q", "success")}


def test_a_worker_killed_mid_unit_loses_and_duplicates_nothing(cluster, reference):
    cfg_path, single = reference
    out = cluster["tmp"] / "distributed"
    shutil.copytree(single / "plans", out / "plans")  # stage 1's plan resumes: the test is about stage 2 on
    proc = subprocess.Popen([sys.executable, "-m", "dexfactory.cli", "synth", "--config", str(cfg_path), "--out",
                             str(out), "--quiet", "--ray", cluster["address"]], env=cluster["env"],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    killed = None
    deadline = time.time() + 400
    while killed is None and proc.poll() is None and time.time() < deadline:
        for p in psutil.process_iter(["cmdline"]):
            if any("ray::UnitWorker.run" in part for part in (p.info["cmdline"] or [])):
                p.send_signal(signal.SIGKILL)  # mid-unit: its title says it is running one
                killed = p.pid
                break
        time.sleep(0.02)
    log = proc.communicate(timeout=600)[0].decode()
    assert killed is not None, "no worker was seen running a unit: " + log[-2000:]
    assert proc.returncode == 0, log[-3000:]
    got, ref = load_manifest(out), load_manifest(single)
    assert got["config_hash"] == ref["config_hash"] and got["complete"]
    assert [(s["round"], s["chunk"], s["rows"], s["success"]) for s in got["shards"]] == \
        [(s["round"], s["chunk"], s["rows"], s["success"]) for s in ref["shards"]]
    a, b = _rows(out), _rows(single)
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)  # cpu engine: equal bit for bit


def test_a_client_without_the_clusters_token_gets_one_clear_error(cluster, reference):
    cfg_path, _ = reference
    env = {k: v for k, v in cluster["env"].items() if k != "RAY_AUTH_TOKEN"}
    env["RAY_AUTH_TOKEN_PATH"] = str(cluster["tmp"] / "no-such-token")
    out = cluster["tmp"] / "no-token"
    r = subprocess.run([sys.executable, "-m", "dexfactory.cli", "synth", "--config", str(cfg_path), "--out", str(out),
                        "--quiet", "--ray", cluster["address"]], env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 2, r.stdout[-2000:] + r.stderr[-2000:]
    said = r.stdout + r.stderr
    assert "uses token authentication" in said and "RAY_AUTH_TOKEN" in said, said[-2000:]
    assert "Traceback" not in said and "no Ray cluster there" not in said


def test_a_unit_that_keeps_failing_is_reported_with_its_error(cluster, reference):
    from dexfactory.synth.context import load_context
    from dexfactory.synth.distributed import RayExecutor, ray_config
    from dexfactory.synth.plan import load_plan, plan_path
    from dexfactory.synth.templates import load_templates

    cfg_path, single = reference
    cfg = ray_config(load_config(cfg_path))
    ray.init(address=cluster["address"], logging_level="ERROR")
    try:
        ex = RayExecutor(cfg, cluster["address"], retries=1)
        ctx = load_context(cfg)
        plan = load_plan(plan_path(single, 0), 0, load_templates(ctx.hand, cfg.types, generations=0),
                         load_manifest(single)["config_hash"])
        broken = dataclasses.replace(plan, scale=np.zeros(0))  # every worker's chunk lookup fails
        with pytest.raises(UnitFailed, match=r"chunks \[0\].*failed 2 times.*IndexError"):
            list(ex(ctx, broken, [(0, set())]))
        ex.close()
    finally:
        ray.shutdown()


def test_waves_split_into_consecutive_runs_of_about_equal_size():
    reqs = [(c, set()) for c in range(7)]
    runs = split_wave(reqs, [10, 10, 10, 10, 10, 10, 40], 3)
    assert [r for run in runs for r in run] == reqs and len(runs) == 3
    assert [sum(10 if c < 6 else 40 for c, _ in run) for run in runs] == [30, 30, 40]
    assert split_wave(reqs[:2], [5, 5], 4) == [[reqs[0]], [reqs[1]]]


# ------------------------------------------------------------------ episodes --ray, transfer --ray, the pool
# test_episodes_sim's short phases and 32x24 images: a few seconds an episode
FAST = dict(width=32, height=24, approach_s=0.3, pregrasp_s=0.2, lift_s=0.5, hold_s=0.5, place_s=0.3, release_s=0.2)


def test_no_cluster_at_the_address_is_one_error_before_out_is_touched(tmp_path):
    """(Before the tests that keep this process connected: a connection made earlier is reused.)"""
    from dexfactory.errors import ConfigError

    job = write_example_job(tmp_path / "job", hand="allegro")
    address = f"127.0.0.1:{_free_port()}"  # nothing listens there
    with pytest.raises(ConfigError, match="no Ray cluster there"):
        run_episodes(job, tmp_path / "eps", 1, EpisodeConfig(**FAST), ray=address)
    with pytest.raises(ConfigError, match="no Ray cluster there"):
        run_transfer(job, tmp_path / "trials", per_type=1, hardware="sim_allegro", ray=address)
    assert not (tmp_path / "eps").exists() and not (tmp_path / "trials").exists()


@pytest.fixture(scope="module")
def connected(cluster):
    """This process as a driver of the cluster (as the commands' ``--ray HOST:PORT`` connect)."""
    connect(cluster["address"])
    try:
        yield cluster
    finally:
        ray.shutdown()


def _episode(path: Path) -> dict:
    e = read_episode(path)
    return {"joint_positions": e.joint_positions, "actions": e.actions, "joint_torques": e.joint_torques,
            **{f"image/{k}": v for k, v in e.images.items()}, **{f"tactile/{k}": v for k, v in e.tactile.items()}}


def test_distributed_episodes_are_the_single_process_episodes(connected, tmp_path):
    job = write_example_job(tmp_path / "job", hand="leap")
    cfg = EpisodeConfig(**FAST)
    n = 3
    single = run_episodes(job, tmp_path / "single", n, cfg, workers=1)
    seen = []
    dist = run_episodes(job, tmp_path / "dist", n, cfg, ray=connected["address"],
                        progress=lambda event, info: seen.append((event, info)))
    assert dist.written == single.written == n and not dist.failed and dist.successes == single.successes
    assert seen[0][0] == "cluster" and seen[0][1]["workers"] == 2
    assert sum(event == "episode" for event, _ in seen) == n
    names = [p.name for p in list_episodes(tmp_path / "single")]
    assert [p.name for p in list_episodes(tmp_path / "dist")] == names and len(names) == n
    for name in names:
        a, b = _episode(tmp_path / "single" / name), _episode(tmp_path / "dist" / name)
        assert a.keys() == b.keys()
        for k in a:
            np.testing.assert_array_equal(a[k], b[k], err_msg=f"{name} {k}")
    jobs = [json.loads((tmp_path / d / "episodes.json").read_text()) for d in ("single", "dist")]

    def entries(doc):
        return {k: {f: v for f, v in e.items() if f != "seconds"} for k, e in doc["episodes"].items()}

    assert entries(jobs[0]) == entries(jobs[1])
    assert jobs[1]["runs"][-1]["ray"] == connected["address"] and jobs[1]["runs"][-1]["workers"] == 2


def _trial_rows(directory: Path) -> dict:
    rows = {}
    for r in read_trials(directory):
        r = dict(r)
        r["episode"] = Path(r["episode"]).name if r["episode"] else None  # the directory differs
        rows[r["trial_id"]] = r
    return rows


def test_distributed_transfer_writes_the_single_process_rows(connected, tmp_path):
    job = write_example_job(tmp_path / "job", hand="allegro")
    single, dist = tmp_path / "single", tmp_path / "dist"
    run_transfer(job, single, per_type=1, hardware="sim_allegro", reality="default")
    seen, done = [], []
    run_transfer(job, dist, per_type=1, hardware="sim_allegro", reality="default", ray=connected["address"],
                 notify=lambda event, **info: seen.append((event, info)),
                 progress=lambda n, total, row: done.append((n, total)))
    assert seen == [("cluster", dict(workers=2, nodes=1, cpus=2.0, gpus=0.0))]
    assert done == [(1, 3), (2, 3), (3, 3)]
    a, b = _trial_rows(single), _trial_rows(dist)
    assert len(a) == 3 and a == b  # the same rows (any order)
    for tid, row in a.items():  # and the same episodes: each trial's sensor noise is its own
        x, y = _episode(single / "episodes" / row["episode"]), _episode(dist / "episodes" / row["episode"])
        for k in x:
            np.testing.assert_array_equal(x[k], y[k], err_msg=f"{tid} {k}")


def test_a_unit_that_keeps_failing_names_its_unit_and_error(connected):
    @ray.remote
    class Flaky:
        def run(self, unit):
            if unit == ["bad"]:
                raise ValueError("no such grasp")
            return unit

    pool = WorkerPool(ray, Flaky, retries=1)
    try:
        units = [["a"], ["bad"], ["b"]]
        got = []
        with pytest.raises(UnitFailed, match=r"work unit of items \['bad'\] failed 2 times.*ValueError: no such grasp"):
            for u, result in pool.run(units, lambda w, unit: w.run.remote(unit), lambda unit: f"items {unit}",
                                      ordered=True):
                got.append(result)
        assert ["b"] not in got  # in order: nothing after the failing unit is yielded
    finally:
        pool.close()


def test_small_units_cover_the_work_in_order():
    items = list(range(11))
    runs = small_units(items, workers=2, most=4)
    assert [i for run in runs for i in run] == items and len(runs) == 4 and max(map(len, runs)) <= 4
    assert len(small_units(items, workers=8, most=4)) == 11  # never an empty unit
    assert split_runs(items[:3], [1, 1, 1], 1) == [items[:3]]

