"""`dexfactory export {lerobot,rlds,robomimic} EPISODES_DIR --out DIR`."""

from __future__ import annotations

from pathlib import Path

import typer

app = typer.Typer(help="Export an episode directory to LeRobot v3, RLDS (TFDS) or robomimic HDF5.",
                  no_args_is_help=True)

EPISODES = typer.Argument(..., help="directory of episode HDF5 files with their normalization.json")
OVERWRITE = typer.Option(False, help="replace an existing --out (only once the new export is complete)")


def _run(fmt: str, episodes_dir: Path, out: Path, **kwargs) -> None:
    from rich.console import Console  # noqa: PLC0415
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn  # noqa: PLC0415

    from dexfactory.data.export import export, open_episode_set  # noqa: PLC0415

    console = Console(stderr=True, soft_wrap=True)
    n = len(open_episode_set(episodes_dir).paths)
    if console.is_terminal:
        with Progress(TextColumn(f"export {fmt}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                      console=console, transient=True) as bar:
            task = bar.add_task(fmt, total=n)
            path = export(fmt, episodes_dir, out, progress=lambda k: bar.advance(task, k), **kwargs)
    else:
        done = [0]

        def log(k: int) -> None:
            done[0] += k
            console.print(f"export {fmt}: {done[0]}/{n} episodes", highlight=False)

        path = export(fmt, episodes_dir, out, progress=log, **kwargs)
    console.print(f"wrote {n} episodes as {fmt} to {path}", highlight=False)


@app.command()
def lerobot(
    episodes_dir: Path = EPISODES,
    out: Path = typer.Option(..., help="dataset root to create (LeRobotDataset(repo_id, root=OUT))"),
    repo_id: str = typer.Option(None, help="dataset name in its metadata (default dexfactory/<episodes dir name>)"),
    codec: str = typer.Option("libx264", help="MP4 encoder in PyAV's FFmpeg (libx264, libsvtav1, ...)"),
    overwrite: bool = OVERWRITE,
) -> None:
    """LeRobot v3.0: parquet frames, one MP4 per camera, meta/ (info, stats, tasks, episodes)."""
    _run("lerobot", episodes_dir, out, repo_id=repo_id, codec=codec, overwrite=overwrite)


@app.command()
def rlds(
    episodes_dir: Path = EPISODES,
    out: Path = typer.Option(..., help="TFDS data directory to create; the dataset lands in OUT/NAME/VERSION"),
    name: str = typer.Option("dexfactory_episodes", help="TFDS dataset name"),
    version: str = typer.Option("1.0.0", help="TFDS dataset version"),
    overwrite: bool = OVERWRITE,
) -> None:
    """RLDS episodes in TFDS format, the action extended to the hand's joints (16-DoF)."""
    _run("rlds", episodes_dir, out, name=name, version=version, overwrite=overwrite)


@app.command()
def robomimic(
    episodes_dir: Path = EPISODES,
    out: Path = typer.Option(..., help="directory to create; the file is OUT/dataset.hdf5"),
    seed: int = typer.Option(0, help="seed of the 90/10 train/valid mask"),
    overwrite: bool = OVERWRITE,
) -> None:
    """robomimic HDF5: data/demo_N/{obs,next_obs,actions,rewards,dones}, env_args, mask/ splits."""
    _run("robomimic", episodes_dir, out, seed=seed, overwrite=overwrite)
