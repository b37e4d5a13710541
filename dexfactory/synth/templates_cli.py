"""``dexfactory templates ...``: build the generation-0 grasp templates of a hand, or check that
rebuilding them reproduces the shipped ones."""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Optional

import typer

from dexfactory.errors import ConfigError, DexfactoryError, print_user_error

app = typer.Typer(help="Grasp templates: build them from the hand model, check the shipped ones.", no_args_is_help=True)


def _types(spec: Optional[str]) -> list[int] | None:
    if spec is None:
        return None
    try:
        return [int(x) for x in spec.split(",") if x.strip()]
    except ValueError:
        raise ConfigError(f"--types {spec!r}: give Feix ids, comma-separated (e.g. 11,24)") from None


@app.command()
def make(
    hand: str = typer.Argument(..., help="hand name (allegro | leap | shadow), a hand directory or its hand.yaml"),
    out: Optional[Path] = typer.Option(None, "--templates", "--out",
                                       help="directory to write [the hand's: templates/ beside its hand.yaml; "
                                            "scenes/templates/<hand>/ for a shipped hand]"),
    types: Optional[str] = typer.Option(None, "--types", help="Feix ids, comma-separated [every spec]"),
) -> None:
    """Build the hand's generation-0 templates (reference primitive, fingers closed onto it) and write
    those the quality gate passes; exit 2 naming each rejected type and finger."""
    from rich.console import Console

    from dexfactory.synth.make_templates import make_templates

    console = Console(stderr=True, soft_wrap=True, highlight=False)
    rejected = []

    def show(tpl, path, thumb_err):
        err = "" if thumb_err is None else f", thumb target miss {thumb_err * 1e3:.1f} mm"
        console.print(f"{hand} {tpl.slug}: {len(tpl.contacts)} contacts, groups {tpl.required_groups}{err} -> {path}")

    def reject(tpl, problems):
        rejected.append(tpl.slug)
        for line in problems:
            console.print(f"[bold red]rejected:[/] {hand} {tpl.slug}: {line}")

    try:
        written = make_templates(hand, out, _types(types), on_template=show, on_reject=reject)
    except DexfactoryError as exc:
        print_user_error(exc)
        raise typer.Exit(2) from None
    console.print(f"{len(written)} template(s) written" + (f", {len(rejected)} rejected ({', '.join(rejected)})"
                                                           if rejected else ""))
    if rejected:
        raise typer.Exit(2)


@app.command()
def check(
    hand: str = typer.Argument(..., help="hand name (allegro | leap | shadow), a hand directory or its hand.yaml"),
    types: Optional[str] = typer.Option(None, "--types", help="Feix ids, comma-separated [every spec]"),
    tol: float = typer.Option(1e-5, help="absolute tolerance on q, contact points and normals"),
) -> None:
    """Rebuild the hand's templates in a scratch directory and list what differs from its template files (exit 1 if any)."""
    from rich.console import Console

    from dexfactory.synth.make_templates import check_templates

    console = Console(soft_wrap=True)
    try:
        with tempfile.TemporaryDirectory() as tmp:
            report = check_templates(hand, tmp, _types(types), tol)
    except DexfactoryError as exc:
        print_user_error(exc)
        raise typer.Exit(2) from None
    for name, diffs in report.items():
        console.print(f"{hand} {name}: " + ("reproduced" if not diffs else "DIFFERS"))
        for d in diffs:
            console.print(f"  {d}")
    same = sum(not d for d in report.values())
    console.print(f"{same}/{len(report)} templates reproduced")
    if same != len(report):
        raise typer.Exit(1)
