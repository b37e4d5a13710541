"""`dexfactory real ...`: plan a session, collect it (sim stand-in), QA a directory, open the dashboard."""

from __future__ import annotations

import json
import subprocess
import sys
from dataclasses import asdict
from pathlib import Path

import typer

app = typer.Typer(help="Real-robot collection: session plans, teleoperated recording, QA, coverage dashboard.",
                  no_args_is_help=True)


@app.command()
def plan(
    template: str = typer.Option("precision_gap", help="session template name (real_finetune/sessions/) or YAML path"),
    out: Path = typer.Option(Path("runs/real/session_plan.json"), help="where to write the plan JSON"),
    demos: int = typer.Option(None, help="production demos (default: blocks x block length x demos/hour)"),
    hand: str = typer.Option(None, help="override the template's hand"),
) -> None:
    """Generate a session plan (grasp types x objects, blocks, breaks, operator rotation)."""
    from dexfactory.real.profiles import load_session_template  # noqa: PLC0415
    from dexfactory.real.sessions import make_plan  # noqa: PLC0415

    tpl = load_session_template(template)
    if hand:
        tpl = tpl.model_copy(update={"hand": hand})
    p = make_plan(tpl, n_demos=demos)
    p.save(out)
    prod = p.production_demos
    typer.echo(f"wrote {out}: {len(prod)} production demos (+{len(p.demos) - len(prod)} warm-up), "
               f"{len(p.grasp_types)} grasp types x {len(p.objects)} objects, "
               f"{sum(b.kind == 'production' for b in p.blocks)} production blocks, "
               f"{p.blocks[-1].end_min:.0f} min, operators {sorted({b.operator_id for b in p.blocks if b.operator_id})}")


@app.command()
def collect(
    out: Path = typer.Option(Path("runs/real/session"), help="episodes directory"),
    robot: str = typer.Option("sim", help="sim (the MuJoCo stand-in)"),
    operator: str = typer.Option("scripted", help="scripted (synthetic operator)"),
    plan_file: Path = typer.Option(None, "--plan", help="session plan JSON (default: generate from --template)"),
    template: str = typer.Option("precision_gap", help="session template when no --plan is given"),
    demos: int = typer.Option(None, help="production demos when generating the plan"),
    hardware: str = typer.Option("sim", help="hardware profile (real_finetune/hardware/)"),
    reality: str = typer.Option("default", help="reality profile of the stand-in (real_finetune/reality/)"),
    qa: str = typer.Option("default", help="QA thresholds (real_finetune/qa/)"),
    cameras: bool = typer.Option(True, help="render the sim cameras"),
    seed: int = typer.Option(0),
    quiet: bool = typer.Option(False, "--quiet", help="no progress display"),
    log_json: bool = typer.Option(False, "--log-json", help="progress as JSON lines (also DEXFACTORY_LOG_JSON=1); "
                                                            "off a terminal, plain lines every 30 s otherwise"),
) -> None:
    """Run a whole session end to end: plan -> record -> QA -> coverage."""
    from rich.console import Console  # noqa: PLC0415

    from dexfactory.progress import JobProgress  # noqa: PLC0415
    from dexfactory.real.collect import run_session  # noqa: PLC0415
    from dexfactory.real.profiles import load_hardware, load_session_template  # noqa: PLC0415
    from dexfactory.real.sessions import SessionPlan, make_plan  # noqa: PLC0415

    if plan_file is not None:
        p = SessionPlan.load(plan_file)
    else:
        tpl = load_session_template(template)
        tpl = tpl.model_copy(update={"hand": load_hardware(hardware).hand})
        p = make_plan(tpl, n_demos=demos)
    # Rich bar on a terminal; off one (a batch job's log) a line every 30 s plus one per episode, or JSON lines.
    with JobProgress("collect", len(p.demos), unit="episodes", mode="none" if quiet else "auto",
                     console=Console(stderr=True, soft_wrap=True), log_json=log_json) as bar:
        bar.update(status="starting the station")

        def progress(i, n, demo, res):
            what = f"{demo.episode_id} {demo.grasp_name} / {demo.object_id}: {res.status}"
            bar.update(i, status=what)
            if bar.mode != "rich":
                bar.event(f"[{i}/{n}] {what}", episode=demo.episode_id, status=res.status)

        res = run_session(p, out, robot=robot, operator=operator, hardware=hardware, reality=reality, qa=qa,
                          cameras=cameras, seed=seed, progress=progress)
    summary = {k: v for k, v in asdict(res).items() if k != "coverage"}
    (Path(out) / "session_summary.json").write_text(json.dumps(summary, indent=1))
    typer.echo(f"{res.recorded} episodes recorded ({res.practice} warm-up kept out, {res.aborted} aborted) in "
               f"{res.wall_s:.1f} s; QA: {res.accepted} accepted, {res.rejected} rejected -> {res.qa_report}")


@app.command()
def qualify(
    operator_id: str = typer.Argument("scripted", help="operator id"),
    out: Path = typer.Option(Path("runs/real/qualification"), help="where the test episodes go"),
    skill: float = typer.Option(0.9, help="scripted operator skill"),
    hardware: str = typer.Option("sim"),
) -> None:
    """Standardised 10-object grasp test (> 85 % qualifies), run with the scripted operator on the stand-in."""
    from dexfactory.real.collect import run_qualification  # noqa: PLC0415
    from dexfactory.real.teleop import ScriptedOperator  # noqa: PLC0415

    q = run_qualification(ScriptedOperator(operator_id, skill=skill, squeeze=1.2), out, hardware=hardware)
    (Path(out) / f"qualification-{operator_id}.json").write_text(json.dumps(q.to_json(), indent=1))
    typer.echo(f"{operator_id}: {q.successes}/{q.trials} = {100 * q.rate:.0f}% -> "
               f"{'qualified' if q.qualified else 'not qualified'} (needs > {100 * q.pass_rate:.0f}%)")


@app.command("qa")
def qa_cmd(
    directory: Path = typer.Argument(..., help="episodes directory"),
    thresholds: str = typer.Option("default", help="QA thresholds (real_finetune/qa/)"),
) -> None:
    """QA every episode of a directory; writes qa_report.json with the reasons of each rejection."""
    from dexfactory.real.profiles import load_qa  # noqa: PLC0415
    from dexfactory.real.qa import qa_directory  # noqa: PLC0415

    report = qa_directory(directory, load_qa(thresholds))
    s = report["summary"]
    typer.echo(f"{s['episodes']} episodes: {s['accepted']} accepted, {s['rejected']} rejected "
               f"({100 * s['rejected_fraction']:.0f}%), {s['incomplete_files']} interrupted files")
    for r in report["episodes"]:
        if not r["accepted"]:
            typer.echo(f"  {r['episode_id']}: " + "; ".join(r["reasons"]))


@app.command()
def dashboard(
    directory: Path = typer.Argument(..., help="episodes directory"),
    port: int = typer.Option(8501),
    address: str = typer.Option("127.0.0.1"),
) -> None:
    """Open the Streamlit coverage dashboard (needs the `dashboard` extra)."""
    try:
        import streamlit  # noqa: F401,PLC0415
    except ImportError:
        from dexfactory.errors import DexfactoryError  # noqa: PLC0415

        raise DexfactoryError("the dashboard needs streamlit: pip install 'dexfactory[dashboard]'") from None
    script = Path(__file__).resolve().parent / "dashboard.py"
    raise typer.Exit(subprocess.call([sys.executable, "-m", "streamlit", "run", str(script), "--server.port", str(port),
                                      "--server.address", address, "--server.headless", "true", "--", str(directory)]))
