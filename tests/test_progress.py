"""Batch-job logging: off a terminal, long commands print a progress line at a steady interval
(plain, or JSON with --log-json / DEXFACTORY_LOG_JSON=1), captured here from a non-TTY stream."""

from __future__ import annotations

import io
import json
import time
from pathlib import Path

from rich.console import Console

from dexfactory.progress import JobProgress, resolve_mode


def _console():
    buf = io.StringIO()
    return Console(file=buf, force_terminal=False, width=80, soft_wrap=True), buf


def test_mode_is_rich_on_a_terminal_plain_off_it_and_json_on_request(monkeypatch):
    monkeypatch.delenv("DEXFACTORY_LOG_JSON", raising=False)
    off, _ = _console()
    assert resolve_mode(console=off) == "plain"
    assert resolve_mode(console=Console(file=io.StringIO(), force_terminal=True)) == "rich"
    assert resolve_mode(console=off, log_json=True) == "json"
    monkeypatch.setenv("DEXFACTORY_LOG_JSON", "1")
    assert resolve_mode(console=off) == "json"
    assert resolve_mode("none", console=off) == "none"


def test_plain_lines_at_a_steady_interval_with_rate_and_eta():
    console, buf = _console()
    now = [0.0]
    with JobProgress("synth", 100, unit="validated grasps", console=console, interval=0.05, clock=lambda: now[0]) as p:
        now[0] = 20.0
        p.update(40, status="round 0 chunk 3/9")
        deadline = time.monotonic() + 5
        while buf.getvalue().count("\n") < 2 and time.monotonic() < deadline:
            time.sleep(0.02)  # the heartbeat prints with no update needed
        assert "40/100 validated grasps (40%)" in p.line()
        assert "120.0/min" in p.line() and "ETA 30s" in p.line() and "round 0 chunk 3/9" in p.line()
        p.event("round 1: aligning 20 templates")
    lines = buf.getvalue().splitlines()
    assert sum(line.startswith("synth: 40/100") for line in lines) >= 2  # repeated while nothing changes
    assert "synth: round 1: aligning 20 templates" in lines
    assert lines[-1].endswith("| finished")
    assert "\x1b[" not in buf.getvalue()  # no terminal control codes in a log file


def test_json_lines_are_one_object_each(monkeypatch):
    monkeypatch.setenv("DEXFACTORY_LOG_JSON", "1")
    console, buf = _console()
    now = [0.0]
    with JobProgress("episodes", 10, console=console, interval=0, clock=lambda: now[0]) as p:
        now[0] = 5.0
        p.update(advance=2, status="ep-000002.h5 ok", round=0)
        p.emit()
        p.event("interrupted", written=2)
    rows = [json.loads(line) for line in buf.getvalue().splitlines()]
    assert rows[0]["stage"] == "episodes" and rows[0]["done"] == 2 and rows[0]["total"] == 10
    assert rows[0]["rate"] == 0.4 and rows[0]["eta_s"] == 20.0 and rows[0]["round"] == 0
    assert rows[1]["event"] == "interrupted" and rows[1]["written"] == 2
    assert rows[-1]["final"] is True


def test_synth_off_a_terminal_logs_its_progress(monkeypatch, tmp_path):
    # The command's wiring, with the job replaced by one that reports like the real one.
    import dexfactory.synth.pipeline as pipeline
    from dexfactory.synth import cli

    def fake_job(cfg, out, progress=None, executor=None):
        progress("round_start", round=0, templates=5)
        progress("planned", round=0, candidates=30, chunks=3, align_seconds=12.0)
        for c in range(3):
            progress("chunk", round=0, chunk=c, chunks=3, rows=8, success=4, total_success=4 * (c + 1), target=cfg.n,
                     candidates=10, seconds=1.0, refine_s=0.5, validate_s=0.4, tactile_s=0.1)
        progress("done", total_success=12, total_rows=24)
        return pipeline.JobSummary(out=out, total_rows=24, total_success=12, rounds=1, seconds=3.0, complete=True)

    monkeypatch.setattr(pipeline, "run_job", fake_job)
    console, buf = _console()
    cli._run(tmp_path / "job", None, False, console, False, n=12)
    text = buf.getvalue()
    assert "synth: round 0: 30 candidates in 3 chunks" in text
    assert "synth: 12/12 validated grasps (100%)" in text and "finished" in text
    console, buf = _console()
    cli._run(tmp_path / "job", None, False, console, True, n=12)
    rows = [json.loads(line) for line in buf.getvalue().splitlines()]
    assert rows[-1]["event"] == "finished" and rows[-1]["total_success"] == 12
    assert any(r.get("final") and r["done"] == 12 for r in rows)


def test_validate_off_a_terminal_ends_with_a_json_progress_line(monkeypatch, tmp_path):
    import yaml
    from typer.testing import CliRunner

    from dexfactory.cli import _add_stage_apps, app
    from dexfactory.resources import tree

    one = {"grasps": yaml.safe_load((tree("scenes") / "grasps" / "examples.yaml").read_text())["grasps"][:1]}
    path = tmp_path / "one.yaml"
    path.write_text(yaml.safe_dump(one))
    _add_stage_apps()
    res = CliRunner().invoke(app, ["validate", str(path), "--replicas", "0", "--log-json"])
    assert res.exit_code == 0, res.output
    rows = [json.loads(line) for line in res.output.splitlines() if line.startswith("{")]
    assert rows and rows[-1]["stage"] == "validate" and rows[-1]["done"] == rows[-1]["total"] == 1 and rows[-1]["final"]


def test_episodes_off_a_terminal_logs_each_episode_and_the_total(monkeypatch, tmp_path):
    import dexfactory.episodes.job as job
    from dexfactory.episodes import cli
    from dexfactory.episodes.config import EpisodeConfig

    def fake_run(source, out, n, cfg, workers=None, progress=None, ray=None):
        progress("start", {"total": n, "skipped": 1, "todo": 2})
        progress("episode", {"file": "ep-000001.h5", "grasp": 3, "grasp_type": 11, "object_id": "tennis_ball",
                             "success": True, "seconds": 2.0})
        progress("failed", {"file": "ep-000002.h5", "error": "boom"})
        return job.EpisodesSummary(out=out, n=n, written=1, skipped=1, failed=["ep-000002.h5: boom"], successes=2,
                                   seconds=3.0)

    monkeypatch.setattr(job, "run_episodes", fake_run)
    console, buf = _console()
    cli._run(tmp_path / "job", 3, tmp_path / "eps", EpisodeConfig(), 1, False, console)
    text = buf.getvalue()
    assert "episodes: 2 to roll out, 1 already in" in text
    assert "episodes: episode ep-000001.h5: grasp 3 type 11 on tennis_ball: success" in text
    assert "episodes: episode ep-000002.h5 failed: boom" in text
    assert "episodes: 3/3 episodes (100%)" in text and "| finished" in text


def _trial(i: int, ok: bool) -> dict:
    return {"trial_id": f"job-{i:06d}", "grasp_name": "tripod", "object_id": "egg", "real_success": ok,
            "sim_success": True}


def test_transfer_off_a_terminal_logs_each_trial_and_ends_with_a_final_line(monkeypatch, tmp_path):
    from typer.testing import CliRunner

    import dexfactory.mix.transfer as transfer
    from dexfactory.cli import _add_stage_apps, app

    def fake_transfer(job, out, progress=None, notify=None, ray=None, **kw):
        if ray:
            notify("cluster", workers=2, nodes=1, cpus=2.0, gpus=0.0)
        rows = [_trial(1, True), _trial(2, False)]
        for i, row in enumerate(rows):
            progress(i + 1, len(rows), row)
        return rows

    monkeypatch.setattr(transfer, "run_transfer", fake_transfer)
    _add_stage_apps()
    args = ["transfer", "--grasps", str(tmp_path), "--out", str(tmp_path / "t"), "--hardware", "sim_allegro"]
    res = CliRunner().invoke(app, args)
    assert res.exit_code == 0, res.output
    assert "transfer: [1/2] job-000001 tripod egg: real ok, sim ok" in res.output
    assert "transfer: [2/2] job-000002 tripod egg: real fail, sim ok" in res.output
    assert "transfer: 2/2 trials (100%)" in res.output and "| finished" in res.output
    res = CliRunner().invoke(app, args + ["--log-json", "--ray", "local:2"])
    assert res.exit_code == 0, res.output
    rows = [json.loads(line) for line in res.output.splitlines() if line.startswith("{")]
    assert rows[0]["event"] == "ray: 2 workers on 1 node(s) (2 CPUs, 0 GPUs)" and rows[0]["workers"] == 2
    assert [r["trial_id"] for r in rows if "trial_id" in r] == ["job-000001", "job-000002"]
    assert rows[-1]["stage"] == "transfer" and rows[-1]["done"] == rows[-1]["total"] == 2 and rows[-1]["final"]


def test_real_collect_off_a_terminal_logs_each_episode(monkeypatch, tmp_path):
    from types import SimpleNamespace

    from typer.testing import CliRunner

    import dexfactory.real.collect as collect
    from dexfactory.real.cli import app
    from dexfactory.real.sessions import SessionPlan

    def fake_session(plan, out, progress=None, **kw):
        for i, demo in enumerate(plan.demos[:2]):
            progress(i + 1, len(plan.demos), demo, SimpleNamespace(status="complete"))
        Path(out).mkdir(parents=True, exist_ok=True)
        return collect.SessionResult(str(out), 2, 0, 0, 2, 0, 1.0, 0.5, 0.5, str(Path(out) / "qa_report.json"), [])

    monkeypatch.setattr(collect, "run_session", fake_session)
    plan = tmp_path / "plan.json"
    assert CliRunner().invoke(app, ["plan", "--out", str(plan), "--demos", "3", "--hand", "leap"]).exit_code == 0
    demos = SessionPlan.load(plan).demos
    res = CliRunner().invoke(app, ["collect", "--out", str(tmp_path / "s"), "--plan", str(plan), "--log-json"])
    assert res.exit_code == 0, res.output
    rows = [json.loads(line) for line in res.output.splitlines() if line.startswith("{")]
    assert [r["episode"] for r in rows if "episode" in r] == [d.episode_id for d in demos[:2]]
    assert rows[-1]["stage"] == "collect" and rows[-1]["done"] == 2 and rows[-1]["total"] == len(demos)
    assert rows[-1]["final"] is True
