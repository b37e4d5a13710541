"""Jobs over a real Ray cluster on 127.0.0.1: the synthesis job with a worker killed mid-unit, the
same rows as the single-process job, a unit that keeps failing reported with its error; and
``episodes --ray`` / ``transfer --ray``, the same episodes and trial rows as without."""

from __future__ import annotations

import contextlib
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


def _die_with_this_process() -> None:
    """(In a child, before exec) SIGTERM it when this process dies, however it dies (Linux)."""
    import ctypes

    ctypes.CDLL(None).prctl(1, signal.SIGTERM, 0, 0, 0)  # PR_SET_PDEATHSIG


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """A Ray cluster of this module's own on 127.0.0.1: a head with 2 CPUs (two worker processes), its
    own port and temp dir, stopped at the end without touching any other Ray cluster on the machine.

    ``ray start --head --block`` stays in the foreground, the parent of every process of the cluster
    (GCS, raylet, agents, workers); at the end it gets SIGTERM and stops them, and any of its process
    tree still alive after that is killed by pid. (``ray stop`` stops every Ray cluster of every user
    it may signal: Ray 2.61's has no address to scope it to one.) ``processes()`` lists the tree.

    Ray 2.61 starts clusters with token authentication on: the cluster gets a token of its own
    (``RAY_AUTH_TOKEN``), given to the job's processes and to this one, not written to ~/.ray."""
    tmp = tmp_path_factory.mktemp("ray")
    port = _free_port()
    auth = {"RAY_AUTH_MODE": "token", "RAY_AUTH_TOKEN": secrets.token_hex(32)}
    saved = {k: os.environ.get(k) for k in auth}
    os.environ.update(auth)  # this process connects too (ray.init in the failing-unit test)
    env = dict(os.environ, RAY_USAGE_STATS_ENABLED="0")
    log = tmp / "head.log"
    head = None
    seen: dict[int, psutil.Process] = {}  # every process of the tree ever listed (one orphaned is still ours)

    def processes() -> list:
        tree = psutil.Process(head.pid).children(recursive=True) if head.poll() is None else []
        seen.update((p.pid, p) for p in tree)
        return tree

    try:
        with log.open("wb") as sink:
            head = subprocess.Popen([RAY, "start", "--head", "--block", "--node-ip-address=127.0.0.1", f"--port={port}",
                                     "--num-cpus=2", "--include-dashboard=false", "--disable-usage-stats",
                                     f"--temp-dir={tmp / 'r'}"], env=env, stdout=sink, stderr=subprocess.STDOUT,
                                    preexec_fn=_die_with_this_process if sys.platform.startswith("linux") else None)
        deadline = time.time() + 180
        while "Ray runtime started" not in log.read_text(errors="replace"):
            assert head.poll() is None and time.time() < deadline, log.read_text(errors="replace")[-3000:]
            time.sleep(0.2)
        processes()
        yield dict(address=f"127.0.0.1:{port}", env=env, tmp=tmp, processes=processes)
    finally:
        if head is not None:
            processes()
            head.terminate()
            try:
                head.wait(timeout=60)
            except subprocess.TimeoutExpired:
                head.kill()
                head.wait(timeout=10)
            _, alive = psutil.wait_procs(list(seen.values()), timeout=30)
            for p in alive:
                with contextlib.suppress(psutil.NoSuchProcess):
                    p.kill()  # psutil checks it is still the process listed (pid and start time)
            psutil.wait_procs(alive, timeout=10)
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


def _run_killing_a_worker(cluster, command: list[str], actor: str) -> str:
    """Run ``dexfactory COMMAND --quiet --ray <the cluster>`` and SIGKILL one of the cluster's worker
    processes as soon as one is seen running a work unit; the command must still succeed.

    Args:
      cluster: the ``cluster`` fixture.
      command: the subcommand and its options.
      actor: the job's worker class: a worker in a unit has the process title ``ray::<actor>.run``.

    Returns:
      The command's output.
    """
    proc = subprocess.Popen([sys.executable, "-m", "dexfactory.cli", *command, "--quiet", "--ray", cluster["address"]],
                            env=cluster["env"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    killed = None
    deadline = time.time() + 400
    while killed is None and proc.poll() is None and time.time() < deadline:
        for p in cluster["processes"]():
            with contextlib.suppress(psutil.Error):
                if any(f"ray::{actor}.run" in part for part in p.cmdline()):
                    p.send_signal(signal.SIGKILL)  # mid-unit: its title says it is running one
                    killed = p.pid
                    break
        time.sleep(0.02)
    log = proc.communicate(timeout=600)[0].decode()
    assert killed is not None, f"no {actor} was seen running a unit: " + log[-2000:]
    assert proc.returncode == 0, log[-3000:]
    return log


def test_a_worker_killed_mid_unit_loses_and_duplicates_nothing(cluster, reference):
    cfg_path, single = reference
    out = cluster["tmp"] / "distributed"
    shutil.copytree(single / "plans", out / "plans")  # stage 1's plan resumes: the test is about stage 2 on
    _run_killing_a_worker(cluster, ["synth", "--config", str(cfg_path), "--out", str(out)], "UnitWorker")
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


@pytest.fixture(scope="module")
def episodes_reference(tmp_path_factory):
    """A LEAP example job and its 3 episodes rolled out in this process (the run ``--ray`` must equal)."""
    tmp = tmp_path_factory.mktemp("episodes")
    job = write_example_job(tmp / "job", hand="leap")
    summary = run_episodes(job, tmp / "single", 3, EpisodeConfig(**FAST), workers=1)
    assert summary.written == 3 and not summary.failed
    return job, tmp / "single"


def _assert_same_episodes(single: Path, dist: Path) -> None:
    """``dist`` holds the episodes of ``single``: the same files (names, arrays) and ``episodes.json`` entries."""
    names = [p.name for p in list_episodes(single)]
    assert [p.name for p in list_episodes(dist)] == names and names
    for name in names:
        a, b = _episode(single / name), _episode(dist / name)
        assert a.keys() == b.keys()
        for k in a:
            np.testing.assert_array_equal(a[k], b[k], err_msg=f"{name} {k}")
    jobs = [json.loads((d / "episodes.json").read_text()) for d in (single, dist)]

    def entries(doc):
        return {k: {f: v for f, v in e.items() if f != "seconds"} for k, e in doc["episodes"].items()}

    assert entries(jobs[0]) == entries(jobs[1])


def test_distributed_episodes_are_the_single_process_episodes(connected, episodes_reference, tmp_path):
    job, single = episodes_reference
    n = 3
    seen = []
    dist = run_episodes(job, tmp_path / "dist", n, EpisodeConfig(**FAST), ray=connected["address"],
                        progress=lambda event, info: seen.append((event, info)))
    assert dist.written == n and not dist.failed
    assert dist.successes == sum(e["success"] for e in json.loads((single / "episodes.json").read_text())["episodes"]
                                 .values())
    assert seen[0][0] == "cluster" and seen[0][1]["workers"] == 2
    assert sum(event == "episode" for event, _ in seen) == n
    _assert_same_episodes(single, tmp_path / "dist")
    runs = json.loads((tmp_path / "dist" / "episodes.json").read_text())["runs"]
    assert runs[-1]["ray"] == connected["address"] and runs[-1]["workers"] == 2


def _trial_rows(directory: Path) -> dict:
    rows = {}
    for r in read_trials(directory):
        r = dict(r)
        r["episode"] = Path(r["episode"]).name if r["episode"] else None  # the directory differs
        assert r["trial_id"] not in rows, f"trial {r['trial_id']} is in {directory} twice"
        rows[r["trial_id"]] = r
    return rows


@pytest.fixture(scope="module")
def transfer_reference(tmp_path_factory):
    """An Allegro example job and its 3 station trials (one per type) run in this process."""
    tmp = tmp_path_factory.mktemp("transfer")
    job = write_example_job(tmp / "job", hand="allegro")
    run_transfer(job, tmp / "single", per_type=1, hardware="sim_allegro", reality="default")
    return job, tmp / "single"


def _assert_same_trials(single: Path, dist: Path) -> None:
    """``dist`` holds the trial rows of ``single`` (any order, each once) and the same trial episodes."""
    a, b = _trial_rows(single), _trial_rows(dist)
    assert len(a) == 3 and a == b
    for tid, row in a.items():  # and the same episodes: each trial's sensor noise is its own
        x, y = _episode(single / "episodes" / row["episode"]), _episode(dist / "episodes" / row["episode"])
        for k in x:
            np.testing.assert_array_equal(x[k], y[k], err_msg=f"{tid} {k}")


def test_distributed_transfer_writes_the_single_process_rows(connected, transfer_reference, tmp_path):
    job, single = transfer_reference
    dist = tmp_path / "dist"
    seen, done = [], []
    run_transfer(job, dist, per_type=1, hardware="sim_allegro", reality="default", ray=connected["address"],
                 notify=lambda event, **info: seen.append((event, info)),
                 progress=lambda n, total, row: done.append((n, total)))
    assert seen == [("cluster", dict(workers=2, nodes=1, cpus=2.0, gpus=0.0))]
    assert done == [(1, 3), (2, 3), (3, 3)]
    _assert_same_trials(single, dist)


def test_episodes_with_a_worker_killed_mid_unit_are_the_single_process_episodes(cluster, episodes_reference,
                                                                               tmp_path):
    job, single = episodes_reference
    config = tmp_path / "episodes.yaml"
    config.write_text(yaml.safe_dump(FAST))
    log = _run_killing_a_worker(cluster, ["episodes", "--from", str(job), "--n", "3", "--out", str(tmp_path / "dist"),
                                          "--config", str(config)], "EpisodeWorker")
    assert "3 episodes written, 0 already there, 0 failed" in log, log[-2000:]  # the re-run unit stored once
    _assert_same_episodes(single, tmp_path / "dist")


def test_transfer_with_a_worker_killed_mid_unit_writes_the_single_process_rows(cluster, transfer_reference,
                                                                              tmp_path):
    job, single = transfer_reference
    _run_killing_a_worker(cluster, ["transfer", "--grasps", str(job), "--out", str(tmp_path / "dist"), "--per-type",
                                    "1", "--hardware", "sim_allegro"], "TrialWorker")
    _assert_same_trials(single, tmp_path / "dist")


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

