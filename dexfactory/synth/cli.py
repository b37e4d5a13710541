"""``dexfactory synth``: run (or resume) the grasp synthesis job with a rich progress display.

Wire into the main CLI either as a command (``app.command("synth")(synth)``) or as a sub-app
(``app.add_typer(synth_app, name="synth")``): ``app`` below has ``synth`` as its callback.
"""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Optional

import typer

from dexfactory.errors import DexfactoryError, print_user_error


def synth(
    out: Path = typer.Option(..., "--out", help="output directory (shards, manifest.json, report.md)"),
    hand: Optional[str] = typer.Option(None, help="hand name or path [allegro]"),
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
    ray: Optional[str] = typer.Option(None, "--ray", help="run over a Ray cluster: auto | HOST:PORT | local[:N] "
                                                           "(same rows as without; pip install 'dexfactory[ray]')"),
    ray_gpus: Optional[float] = typer.Option(None, "--ray-gpus", help="GPUs per Ray worker [1 for mjx on a GPU cluster, else 0]"),
) -> None:
    """Synthesise validated, taxonomy-labelled grasps into columnar HDF5 shards + a report."""
    from rich.console import Console

    console = Console(stderr=True, soft_wrap=True)  # paths in messages stay whole off a TTY
    try:
        _run(out, config, quiet, console, ray, ray_gpus, hand=hand, objects=objects, types=types, n=n, engine=engine, impl=impl,
             randomization=randomization, replicas=replicas, seed=seed, max_rounds=max_rounds,
             candidates_per_round=candidates_per_round, tactile=tactile)
    except DexfactoryError as exc:
        print_user_error(exc)
        raise typer.Exit(2) from None


def _run(out, config_path, quiet, console, ray_address=None, ray_gpus=None, **overrides) -> None:
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from dexfactory.synth.config import load_config
    from dexfactory.synth.pipeline import run_job

    cfg = load_config(config_path, **overrides)
    executor = None
    if ray_address:
        from dexfactory.synth.distributed import RayExecutor, ray_config

        cfg = ray_config(cfg)

        def cluster(event, **info):
            console.print(f"ray: {info['workers']} workers on {info['nodes']} node(s) ({info['cpus']:g} CPUs, "
                          f"{info['gpus']:g} GPUs); waves of {cfg.batch_candidates} candidates")

        executor = RayExecutor(cfg, ray_address, gpus_per_worker=ray_gpus, notify=cluster)
    run = functools.partial(run_job, executor=executor)
    if quiet:
        summary = run(cfg, out)
    else:
        columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                   TextColumn("{task.fields[status]}"))
        with Progress(*columns, console=console, transient=False) as bar:
            task = bar.add_task("validated grasps", total=cfg.n, status="loading")

            def progress(event, **info):
                if event == "round_start":
                    bar.update(task, status=f"round {info['round']}: aligning {info['templates']} templates")
                elif event == "planned":
                    bar.update(task, status=f"round {info['round']}: {info['candidates']} candidates in "
                                            f"{info['chunks']} chunks (stage 1 {info['align_seconds']:.0f} s)")
                elif event == "chunk":
                    bar.update(task, completed=min(info["total_success"], cfg.n),
                               status=f"round {info['round']} chunk {info['chunk'] + 1}/{info['chunks']}: "
                                      f"{info['success']}/{info['candidates']} passed")
                elif event == "interrupt":
                    bar.update(task, status="stopping after this chunk (Ctrl-C again to stop now)")
                elif event == "done":
                    bar.update(task, completed=min(info["total_success"], cfg.n), status="report written")

            summary = run(cfg, out, progress=progress)
    console.print(f"{summary.total_success} validated grasps ({summary.total_rows} refined) in {out} "
                  f"[{summary.seconds:.0f} s this run]; report: {Path(out) / 'report.md'}")
    if summary.interrupted:
        console.print("interrupted: run the same command again to resume")
        raise typer.Exit(130)


app = typer.Typer(help="Grasp synthesis.", add_completion=False)
app.callback(invoke_without_command=True)(synth)


if __name__ == "__main__":
    app()
