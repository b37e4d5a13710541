"""The synthesis job over a real Ray cluster on 127.0.0.1: a worker killed mid-unit, the same rows
as the single-process job, and a unit that keeps failing reported with its error."""

from __future__ import annotations

import dataclasses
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

from dexfactory.data import load_manifest, open_grasps
from dexfactory.synth.config import load_config
from dexfactory.synth.distributed import UnitFailed, split_wave
from dexfactory.synth.pipeline import run_job

ray = pytest.importorskip("ray", reason="the ray extra is not installed")
psutil = pytest.importorskip("psutil")

sys.path.insert(0, str(Path(__file__).parent))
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
