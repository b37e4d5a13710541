"""Dataset commands: ``check``, ``check-episodes``, ``split``, ``datasheet`` (command code; wired in ``dexfactory/cli.py``)."""

from __future__ import annotations

from pathlib import Path

import typer
from rich.console import Console

from dexfactory.errors import DataError


def check_episodes(
    directories: list[Path] = typer.Argument(..., help="episode directories (sim, real, or both: checked as one set)"),
) -> None:
    """Check every episode file against the episode schema; list each deviation (file + path inside it)."""
    from dexfactory.data.episodes import check_episode_dirs, list_episodes

    console = Console(soft_wrap=True)
    report = check_episode_dirs(directories)
    n = sum(len(list_episodes(d)) for d in directories if Path(d).is_dir())
    if report:
        lines = [f"{path}: {problem}" for path, problems in report.items() for problem in problems]
        raise DataError(f"{len(report)} of {n} episode files (or sidecars) deviate from the episode schema:\n"
                        + "\n".join(lines))
    console.print(f"{n} episodes in {len(directories)} director{'y' if len(directories) == 1 else 'ies'}: "
                  "all match the episode schema")


def split(
    path: Path = typer.Argument(..., help="an episode directory, a synthesis job directory, or one grasp shard"),
    out: Path = typer.Option(None, help="manifest to write [<path>/splits.json]"),
    seed: int = typer.Option(0, help="split seed"),
    fractions: str = typer.Option("0.8,0.1,0.1", help="train,val,test fractions"),
) -> None:
    """Stratified train/val/test split by (grasp_type, object_category, operator_id) into a JSON manifest."""
    from dexfactory.data.splits import read_split_manifest, split_directory

    try:
        fr = tuple(float(x) for x in fractions.split(","))
    except ValueError as exc:
        raise DataError(f"--fractions {fractions!r}: three comma-separated numbers, e.g. 0.8,0.1,0.1") from exc
    path_out = split_directory(path, out, fractions=fr, seed=seed)
    m = read_split_manifest(path_out)
    Console(soft_wrap=True).print(f"wrote {path_out}: " + ", ".join(f"{k} {len(v)}" for k, v in m.splits.items()))


def datasheet(
    directory: Path = typer.Argument(..., help="an episode directory"),
    out: Path = typer.Option(None, help="markdown file [<directory>/DATASHEET.md]"),
) -> None:
    """Write a markdown datasheet: counts per type/category/split, sources, randomisation, QA, known limits."""
    from dexfactory.data.datasheet import write_datasheet

    Console(soft_wrap=True).print(f"wrote {write_datasheet(directory, out)}")


def check(
    directory: Path = typer.Argument(..., help="a synthesis job directory (its manifest.json lists the shards)"),
    duplicates: bool = typer.Option(True, "--duplicates/--no-duplicates", help="look for duplicate rows across the run"),
) -> None:
    """Verify a synthesis run: shard checksums, schema, row counts against the manifest, manifest
    consistency and duplicate rows. Each problem is one line naming the shard or field and the fix;
    exit status 2 if any is an error."""
    from rich.table import Table

    from dexfactory.data.integrity import check_run

    console = Console(soft_wrap=True)
    result = check_run(directory, duplicates=duplicates)
    for p in result.problems:
        style = "bold red" if p.severity == "error" else "yellow"
        console.print(f"[{style}]{p.severity}:[/] {p.where}: {p.what}; {p.fix}", highlight=False)
    if not result.ok:
        console.print(f"{len(result.errors)} problem{'s' if len(result.errors) != 1 else ''} in {directory}",
                      highlight=False)
        raise typer.Exit(2)
    table = Table(title=f"{directory}: ok")
    for col in ("shards", "checksums verified", "rows", "validated", "duplicate rows", "warnings"):
        table.add_column(col)
    table.add_row(str(result.shards), f"{result.verified}/{result.shards}", str(result.rows), str(result.success),
                  str(result.duplicates) if duplicates else "not checked", str(len(result.problems)))
    console.print(table)
