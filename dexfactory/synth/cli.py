"""``dexfactory synth``: run (or resume) the grasp synthesis job with a rich progress display.

Wire into the main CLI either as a command (``app.command("synth")(synth)``) or as a sub-app
(``app.add_typer(synth_app, name="synth")``): ``app`` below has ``synth`` as its callback.
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from dexfactory.cluster import RAY_HELP
from dexfactory.errors import DexfactoryError, print_user_error


def synth(
    out: Path = typer.Option(..., "--out", help="output directory (shards, manifest.json, report.md)"),
    hand: Optional[str] = typer.Option(None, help="hand name, directory or hand.yaml path [allegro]"),
    templates: Optional[str] = typer.Option(None, "--templates", help="the hand's template directory [its own: "
                                            "templates/ beside its hand.yaml; scenes/templates/<hand>/ if shipped]"),
    objects: Optional[str] = typer.Option(None, help="object set name or path [household]"),
    types: Optional[str] = typer.Option(None, help="'all', power|intermediate|precision, or Feix ids/names, comma-separated [all]"),
    n: Optional[int] = typer.Option(None, "--n", help="stop after this many validated grasps [1000]"),
    engine: Optional[str] = typer.Option(None, help="cpu | mjx [cpu]"),
    impl: Optional[str] = typer.Option(None, help="mjx implementation: jax | warp"),
    randomization: Optional[str] = typer.Option(None, help="randomisation preset name or path [default]"),
    replicas: Optional[int] = typer.Option(None, help="K randomised replicas per grasp [2]"),
    seed: Optional[int] = typer.Option(None, help="job seed [0]"),
    max_rounds: Optional[int] = typer.Option(None, "--rounds", help="most align->grow rounds [6]"),
    candidates_per_round: Optional[int] = typer.Option(None, "--candidates-per-round", help="stage-2 candidates per round [3000]"),
    config: Optional[Path] = typer.Option(None, "--config", help="job config YAML (flags override its fields)"),
    tactile: Optional[bool] = typer.Option(None, "--tactile/--no-tactile", help="render tactile maps [on]"),
    quiet: bool = typer.Option(False, "--quiet", help="no progress display"),
    log_json: bool = typer.Option(False, "--log-json", help="progress as JSON lines (also DEXFACTORY_LOG_JSON=1); "
                                                            "off a terminal, plain lines every 30 s otherwise"),
    ray: Optional[str] = typer.Option(None, "--ray", help=RAY_HELP),
    ray_gpus: Optional[float] = typer.Option(None, "--ray-gpus", help="GPUs per Ray worker [1 for mjx on a GPU cluster, else 0]"),
) -> None:
    """Synthesise validated, taxonomy-labelled grasps into columnar HDF5 shards + a report."""
    from rich.console import Console

    console = Console(stderr=True, soft_wrap=True)  # paths in messages stay whole off a TTY
    try:
        _run(out, config, quiet, console, log_json, ray, ray_gpus, hand=hand, templates=templates, objects=objects, types=types, n=n, engine=engine, impl=impl,
             randomization=randomization, replicas=replicas, seed=seed, max_rounds=max_rounds,
             candidates_per_round=candidates_per_round, tactile=tactile)
    except DexfactoryError as exc:
        print_user_error(exc)
        raise typer.Exit(2) from None


def _run(out, config_path, quiet, console, log_json=False, ray_address=None, ray_gpus=None, **overrides) -> None:
    from dexfactory.progress import JobProgress
    from dexfactory.synth.config import load_config
    from dexfactory.synth.pipeline import run_job

    cfg = load_config(config_path, **overrides)
    executor = None
    if ray_address:
        from dexfactory.cluster import describe_cluster
        from dexfactory.synth.distributed import RayExecutor, ray_config

        cfg = ray_config(cfg)

        def cluster(event, **info):
            console.print(f"{describe_cluster(info)}; waves of {cfg.batch_candidates} candidates")

        executor = RayExecutor(cfg, ray_address, gpus_per_worker=ray_gpus, notify=cluster)
    # Rich bar on a terminal; off one (a batch job's log) a line every 30 s, or JSON lines.
    with JobProgress("synth", cfg.n, unit="validated grasps", mode="none" if quiet else "auto", console=console,
                     log_json=log_json) as bar:
        bar.update(status="loading")

        def progress(event, **info):
            if event == "round_start":
                bar.event(f"round {info['round']}: aligning {info['templates']} templates", round=info["round"])
            elif event == "planned":
                bar.event(f"round {info['round']}: {info['candidates']} candidates in {info['chunks']} chunks "
                          f"(stage 1 {info['align_seconds']:.0f} s)", round=info["round"], chunks=info["chunks"])
            elif event == "chunk":
                bar.update(min(info["total_success"], cfg.n), status=f"round {info['round']} chunk {info['chunk'] + 1}/"
                           f"{info['chunks']}: {info['success']}/{info['candidates']} passed",
                           round=info["round"], chunk=info["chunk"] + 1, chunks=info["chunks"], rows=info["rows"])
            elif event == "round_skipped":
                bar.event(f"round {info['round']}: its plan repeats round {info['repeats']}'s; no further rounds",
                          round=info["round"])
            elif event == "fill":
                bar.event(f"no growth round left: filling n from the rounds' unrun candidates (a type's share: "
                          f"{info['share']} grasps)")
            elif event == "interrupt":
                bar.event("stopping after this chunk (Ctrl-C again to stop now)")
            elif event == "done":
                bar.update(min(info["total_success"], cfg.n), status="report written")

        summary = run_job(cfg, out, progress=progress, executor=executor)
    if bar.mode == "json":  # every line machine-readable
        bar.event("finished", total_success=summary.total_success, total_rows=summary.total_rows, out=str(out),
                  seconds=round(summary.seconds, 1), complete=summary.complete, interrupted=summary.interrupted)
    else:
        console.print(f"{summary.total_success} validated grasps ({summary.total_rows} refined) in {out} "
                      f"[{summary.seconds:.0f} s this run]; report: {Path(out) / 'report.md'}")
    if summary.interrupted:
        if bar.mode != "json":
            console.print("interrupted: run the same command again to resume")
        raise typer.Exit(130)


app = typer.Typer(help="Grasp synthesis.", add_completion=False)
app.callback(invoke_without_command=True)(synth)


if __name__ == "__main__":
    app()
