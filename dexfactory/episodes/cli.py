"""``dexfactory episodes``: sim demonstration episodes from a synthesis job (command code)."""

from __future__ import annotations

from pathlib import Path

import typer
from rich.console import Console

from dexfactory.cluster import RAY_HELP


def episodes(
    source: Path = typer.Option(..., "--from", help="synthesis job directory (its validated grasps are rolled out)"),
    n: int = typer.Option(..., "--n", min=1, help="episodes wanted in --out in all (those already there are skipped)"),
    out: Path = typer.Option(..., "--out", help="episode directory"),
    config: Path = typer.Option(None, help="episode config YAML (EpisodeConfig fields; flags override it)"),
    cameras: str = typer.Option(None, help="comma-separated cameras: overview, wrist, overhead [overview,wrist]"),
    width: int = typer.Option(None, help="image width [640]"),
    height: int = typer.Option(None, help="image height [480]"),
    depth: bool = typer.Option(None, "--depth/--no-depth", help="store depth images [on]"),
    randomization: str = typer.Option(None, help="randomisation preset name or path [default]"),
    seed: int = typer.Option(None, help="episode seed (grasp order and randomisation draws) [0]"),
    workers: int = typer.Option(None, min=1, help="processes [every core]"),
    quiet: bool = typer.Option(False, help="no progress display"),
    log_json: bool = typer.Option(False, "--log-json", help="progress as JSON lines (also DEXFACTORY_LOG_JSON=1)"),
    ray: str = typer.Option(None, "--ray", help=RAY_HELP + "; --out on a filesystem every node sees"),
) -> None:
    """Roll out validated grasps as full sim episodes (approach, pre-grasp, grasp, lift, hold, place)."""
    from dexfactory.episodes.config import EpisodeConfig

    console = Console(soft_wrap=True)
    overrides = dict(cameras=cameras.split(",") if cameras else None, width=width, height=height, depth=depth,
                     randomization=randomization, seed=seed)
    if config:
        cfg = EpisodeConfig.from_yaml(config, **overrides)
    else:
        import pydantic

        from dexfactory.errors import ConfigError
        from dexfactory.yamlconfig import format_validation_error

        try:
            cfg = EpisodeConfig(**{k: v for k, v in overrides.items() if v is not None})
        except pydantic.ValidationError as exc:
            raise ConfigError(format_validation_error("dexfactory episodes flags", exc)) from None
    try:
        _run(source, n, out, cfg, workers, quiet, console, log_json, ray)
    except KeyboardInterrupt:
        console.print(f"interrupted: every episode file in {out} is complete; run the same command again to resume")
        raise typer.Exit(130) from None


def _run(source, n, out, cfg, workers, quiet, console, log_json=False, ray=None) -> None:
    from dexfactory.cluster import describe_cluster
    from dexfactory.episodes.job import run_episodes
    from dexfactory.progress import JobProgress

    # Rich bar on a terminal; off one a line every 30 s plus one per episode, or JSON lines.
    with JobProgress("episodes", n, unit="episodes", mode="none" if quiet else "auto", console=console,
                     log_json=log_json) as bar:
        bar.update(status="starting workers")

        def progress(event, info):
            if event == "cluster":  # on a terminal a line of its own, not the bar's passing status
                if bar.mode == "rich":
                    console.print(describe_cluster(info))
                else:
                    bar.event(describe_cluster(info), **info)
            elif event == "start":
                bar.update(info["skipped"], status=f"{info['skipped']} already done")
                bar.event(f"{info['todo']} to roll out, {info['skipped']} already in {out}", todo=info["todo"],
                          skipped=info["skipped"])
            elif event == "episode":
                bar.update(advance=1, status=f"{info['file']} {'ok' if info['success'] else 'dropped'} "
                                             f"({info['seconds']:.0f} s)")
                if bar.mode != "rich":
                    bar.event(f"episode {info['file']}: grasp {info['grasp']} type {info['grasp_type']} on "
                              f"{info['object_id']}: {'success' if info['success'] else 'failure'} "
                              f"({info['seconds']:.1f} s)", file=str(info["file"]), success=bool(info["success"]))
            elif event == "failed":
                bar.update(advance=1, status=f"{info['file']} failed: {info['error']}")
                if bar.mode != "rich":
                    bar.event(f"episode {info['file']} failed: {info['error']}", file=str(info["file"]),
                              error=str(info["error"]))

        summary = run_episodes(source, out, n, cfg, workers=workers, progress=progress, ray=ray)
    console.print(f"{summary.written} episodes written, {summary.skipped} already there, {len(summary.failed)} failed "
                  f"in {summary.seconds:.0f} s ({summary.episodes_per_minute:.2f} episodes/min); "
                  f"{summary.successes} successful in {out}")
    for line in summary.failed:
        console.print(f"failed: {line}")
