"""``dexfactory transfer | gaps | allocate | mix``: the mixing layer's commands (registered by :func:`register`)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Optional

import typer

from dexfactory.cluster import RAY_HELP
from dexfactory.progress import JobProgress


def _console():
    from rich.console import Console  # noqa: PLC0415

    return Console(stderr=True, soft_wrap=True)


def transfer(
    grasps: Path = typer.Option(..., "--grasps", help="synthesis job directory whose grasps are replayed"),
    out: Path = typer.Option(..., "--out", help="transfer directory (trials.jsonl/.parquet, episodes/); resumable"),
    station: str = typer.Option("sim", help="sim (the real module's MuJoCo stand-in)"),
    reality: str = typer.Option("default", help="reality profile of the stand-in (real_finetune/reality/)"),
    hardware: Optional[str] = typer.Option(None, help="hardware profile [sim_allegro for allegro grasps, sim for leap]"),
    per_type: int = typer.Option(10, "--per-type", help="grasps replayed per grasp type"),
    types: Optional[str] = typer.Option(None, help="comma-separated Feix ids/names [all in the job]"),
    validated_only: bool = typer.Option(False, "--validated-only", help="replay only grasps that passed validation"),
    plan: Optional[Path] = typer.Option(None, "--plan", help="follow a session plan's (type, category) demo counts"),
    exclude: list[Path] = typer.Option([], "--exclude", help="transfer directories whose grasps are not drawn again"),
    select: Optional[str] = typer.Option(None, help="pick the best-ranked grasps: sim | hybrid (needs --trials)"),
    trials: list[Path] = typer.Option([], "--trials", help="real-side trial directories the hybrid policy ranks with"),
    qa: str = typer.Option("default", help="QA thresholds (real_finetune/qa/)"),
    episodes: bool = typer.Option(True, help="write each trial's gravity-down run as an episode + QA"),
    seed: int = typer.Option(0),
    quiet: bool = typer.Option(False, "--quiet", help="no progress display"),
    log_json: bool = typer.Option(False, "--log-json", help="progress as JSON lines (also DEXFACTORY_LOG_JSON=1); "
                                                            "off a terminal, plain lines every 30 s otherwise"),
    ray: Optional[str] = typer.Option(None, "--ray", help=RAY_HELP + "; --out on a filesystem every node sees"),
) -> None:
    """Replay a stratified sample of a job's grasps on the station; record each as a real-side trial."""
    from dexfactory.cluster import describe_cluster  # noqa: PLC0415
    from dexfactory.errors import ConfigError  # noqa: PLC0415
    from dexfactory.mix.transfer import plan_cells, read_trials, run_transfer, tried_rows  # noqa: PLC0415

    if station != "sim":
        raise ConfigError(f"--station {station!r}: only the sim stand-in runs here; a real hand uses the same "
                          f"driver protocol (dexfactory.real.adapters) behind SafeHand")
    if select == "hybrid" and not trials:
        raise ConfigError("--select hybrid ranks with real trials: name at least one --trials DIR "
                          "(a `dexfactory transfer` or `real collect` directory)")
    hardware = hardware or _hardware_for(grasps)
    type_list = [t.strip() for t in types.split(",")] if types else None
    ex = tried_rows(exclude, grasps) if exclude else None
    pooled = [r for d in trials for r in read_trials(d)]
    cells = plan_cells(plan) if plan else None
    console = _console()
    # Rich bar on a terminal; off one (a batch job's log) a line every 30 s plus one per trial, or JSON lines.
    with JobProgress("transfer", None, unit="trials", mode="none" if quiet else "auto", console=console,
                     log_json=log_json) as bar:
        bar.update(status="sampling grasps")

        def progress(done, total, row):
            verdict = f"real {'ok' if row['real_success'] else 'fail'}, sim {'ok' if row['sim_success'] else 'fail'}"
            bar.update(done, total=total, status=f"{row['grasp_name']} / {row['object_id']}: {verdict}")
            if bar.mode != "rich":
                bar.event(f"[{done}/{total}] {row['trial_id']} {row['grasp_name']} {row['object_id']}: {verdict}",
                          trial_id=row["trial_id"], real_success=bool(row["real_success"]),
                          sim_success=bool(row["sim_success"]))

        def notify(event, **info):  # on a terminal a line of its own, not the bar's passing status
            if bar.mode == "rich":
                console.print(describe_cluster(info))
            else:
                bar.event(describe_cluster(info), **info)

        rows = run_transfer(grasps, out, per_type=per_type, hardware=hardware, reality=reality, qa=qa, seed=seed,
                            types=type_list, validated_only=validated_only, episodes=episodes, exclude=ex,
                            cells=cells, policy=select, trials=pooled, progress=progress, ray=ray, notify=notify)
    ok = sum(r["real_success"] for r in rows)
    sim_ok = sum(bool(r["sim_success"]) for r in rows)
    typer.echo(f"{len(rows)} trials in {out}: real success {ok}/{len(rows)}, sim success {sim_ok}/{len(rows)} "
               f"(reality {reality}); `dexfactory gaps {out}` for the per-type gaps")


def _hardware_for(job: Path) -> str:
    from dexfactory.data import open_grasps  # noqa: PLC0415

    hands = set(map(str, open_grasps(job, columns=["hand", "grasp_type"])["hand"]))
    return "sim_allegro" if hands == {"allegro"} else "sim"


def _load_rows(dirs, policy_path):
    from dexfactory.mix.config import load_policy  # noqa: PLC0415
    from dexfactory.mix.gaps import compute_gaps  # noqa: PLC0415
    from dexfactory.mix.transfer import read_trials  # noqa: PLC0415

    policy = load_policy(policy_path)
    trials = [r for d in dirs for r in read_trials(d)]
    return compute_gaps(trials, policy), policy


def gaps(
    dirs: list[Path] = typer.Argument(..., help="transfer directories and/or `real collect` directories (trials)"),
    out: Optional[Path] = typer.Option(None, help="report directory [the first DIR]"),
    policy: Optional[Path] = typer.Option(None, help="gap policy YAML (sim_above, real_below, min_trials, ...)"),
    allocation: Optional[Path] = typer.Option(None, help="allocation YAML; with --budget etc. overriding it"),
    budget: Optional[int] = typer.Option(None, help="real demos to allocate (shows the allocation)"),
    demos_per_hour: Optional[float] = typer.Option(None, "--demos-per-hour"),
    hybrid: Optional[Path] = typer.Option(None, help="a `dexfactory mix` output: its composition is reported"),
) -> None:
    """Print and plot sim vs real success per type with intervals (+ allocation, hybrid); gaps.md/.png/.json."""
    from dexfactory.mix.allocate import allocate  # noqa: PLC0415
    from dexfactory.mix.config import load_allocation  # noqa: PLC0415
    from dexfactory.mix.report import markdown, plot, print_report  # noqa: PLC0415

    rows, pol = _load_rows(dirs, policy)
    cells = None
    if budget is not None or allocation is not None:
        cells = allocate(rows, load_allocation(allocation, budget=budget, demos_per_hour=demos_per_hour))
    comp = json.loads((hybrid / "hybrid.json").read_text()) if hybrid else None
    out = out or dirs[0]
    out.mkdir(parents=True, exist_ok=True)
    png = plot(rows, out / "gaps.png")
    from dataclasses import asdict  # noqa: PLC0415

    _write(out / "gaps.json", json.dumps({"policy": pol.model_dump(), "inputs": [str(d) for d in dirs],
                                          "rows": [r.to_json() for r in rows],
                                          "allocation": [asdict(c) for c in cells] if cells else None}, indent=1))
    _write(out / "gaps.md", markdown(rows, cells, comp, png.name))
    print_report(rows, cells, comp)
    typer.echo(f"wrote {out / 'gaps.md'}, {png}, {out / 'gaps.json'}")


def allocate_cmd(
    dirs: list[Path] = typer.Argument(..., help="trial directories (as for `dexfactory gaps`)"),
    out: Path = typer.Option(..., help="where session templates + plans go"),
    budget: Optional[int] = typer.Option(None, help="total real demos [200]"),
    demos_per_hour: Optional[float] = typer.Option(None, "--demos-per-hour", help="throughput [25]"),
    floor: Optional[int] = typer.Option(None, help="demos every cell gets at least [0]"),
    cap: Optional[int] = typer.Option(None, help="most demos per cell [100]"),
    by: Optional[str] = typer.Option(None, help="type | type_category [type_category]"),
    config: Optional[Path] = typer.Option(None, help="allocation YAML (flags override its fields)"),
    policy: Optional[Path] = typer.Option(None, help="gap policy YAML"),
) -> None:
    """Allocate a real-demo budget ∝ gap × uncertainty; write session plans `dexfactory real collect --plan` runs."""
    from dexfactory.mix.allocate import allocate, write_sessions  # noqa: PLC0415
    from dexfactory.mix.report import print_report  # noqa: PLC0415
    from dexfactory.mix.config import load_allocation  # noqa: PLC0415
    rows, _ = _load_rows(dirs, policy)
    cfg = load_allocation(config, budget=budget, demos_per_hour=demos_per_hour, floor=floor, cap=cap, by=by)
    cells = allocate(rows, cfg)
    plans = write_sessions(cells, out, cfg)
    print_report(None, cells, None)
    total = sum(c.demos for c in cells)
    typer.echo(f"{total} of {cfg.budget} demos allocated ({total / cfg.demos_per_hour:.1f} h at "
               f"{cfg.demos_per_hour:g}/h); plans: " + ", ".join(str(p) for p in plans)
               + (f"; run one with `dexfactory real collect --plan {plans[0]} --hardware <profile>`" if plans else ""))


def mix(
    sim: list[Path] = typer.Option(..., "--sim", help="synthesis job directories"),
    real: list[Path] = typer.Option([], "--real", help="episode directories (real collect / transfer outputs)"),
    recipe: str = typer.Option("hybrid", help="recipe name (real_finetune/recipes/) or YAML path"),
    out: Path = typer.Option(..., "--out", help="hybrid dataset directory"),
    trials: list[Path] = typer.Option([], "--trials", help="trial directories the gaps come from [the --real ones with trials]"),
    policy: Optional[Path] = typer.Option(None, help="gap policy YAML"),
) -> None:
    """Build a hybrid dataset: per-type sim/real weights from the gaps, modality policy, splits, normalisation."""
    from dexfactory.mix.config import load_recipe  # noqa: PLC0415
    from dexfactory.mix.gaps import ALL  # noqa: PLC0415
    from dexfactory.mix.hybrid import build_hybrid  # noqa: PLC0415
    from dexfactory.mix.report import print_report  # noqa: PLC0415
    from dexfactory.resources import resolve  # noqa: PLC0415

    rec_path = resolve("real_finetune", recipe, subdir="recipes")
    rec = load_recipe(rec_path)
    sources = list(trials) or [d for d in real if (d / "trials.jsonl").exists()]
    gap_by_type = None
    if sources:
        rows, _ = _load_rows(sources, policy)
        gap_by_type = {r.grasp_type: r.gap for r in rows if r.category == ALL and r.gap is not None}
    manifest = build_hybrid(list(sim), list(real), rec, out, gaps=gap_by_type, recipe_path=str(rec_path))
    print_report(None, None, manifest)
    typer.echo(f"wrote {out / 'hybrid.json'} ({manifest['n_samples']} samples, splits {manifest['splits']}); "
               f"sample with dexfactory.mix.hybrid.HybridSampler.open({str(out)!r}).sample(n)")


def _write(path: Path, text: str) -> None:
    import os  # noqa: PLC0415

    tmp = path.with_name(path.name + ".partial")
    tmp.write_text(text)
    os.replace(tmp, path)


def register(app: typer.Typer) -> None:
    """Add the mixing layer's commands to the main app."""
    app.command("transfer")(transfer)
    app.command("gaps")(gaps)
    app.command("allocate")(allocate_cmd)
    app.command("mix")(mix)
