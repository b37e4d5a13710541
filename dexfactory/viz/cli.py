"""`dexfactory viz episode FILE --out X.mp4` and `dexfactory viz grasp RUN --index I --out X.png`."""

from __future__ import annotations

from pathlib import Path

import typer

app = typer.Typer(help="Pictures and videos: an episode as a multi-panel MP4, a stored grasp as a PNG.",
                  no_args_is_help=True)


@app.command()
def episode(
    file: Path = typer.Argument(..., help="an episode HDF5 file (its directory's normalization.json gives radians)"),
    out: Path = typer.Option(None, help="MP4 to write (default: FILE with .mp4)"),
    fps: int = typer.Option(None, min=1, help="frame rate (default: the episode's control rate, real time)"),
) -> None:
    """Every camera, the tactile maps and the joint angles over time (with a cursor), one frame per step."""
    from dexfactory.viz.episode import write_episode_video  # noqa: PLC0415

    out = out or file.with_suffix(".mp4")
    info = write_episode_video(file, out, fps=fps)
    typer.echo(f"wrote {out}: {info['frames']} frames, {info['video.width']}x{info['video.height']} at {info['video.fps']} fps")


@app.command()
def grasp(
    run: Path = typer.Argument(..., help="a synthesis job directory or one grasps-*.h5 shard"),
    index: int = typer.Option(0, min=0, help="grasp row, counted over the job's shards"),
    out: Path = typer.Option(Path("grasp.png"), help="PNG to write"),
    stage: str = typer.Option("grasp_q", help="pose the hand at pregrasp_q, grasp_q or squeeze_q"),
    objects: str = typer.Option(None, help="object set of the grasp's object (default: the job's)"),
) -> None:
    """One grasp, hand and object rendered headless from three views, with its type and label."""
    from dexfactory.viz.grasp import write_grasp_png  # noqa: PLC0415

    typer.echo(f"wrote {write_grasp_png(run, index, out, stage=stage, object_set=objects)}")
