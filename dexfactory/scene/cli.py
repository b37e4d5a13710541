"""``dexfactory hands ...``: check a hand (shipped or your own) against the conventions."""

from __future__ import annotations

import typer
from rich.console import Console

from dexfactory.errors import DexfactoryError, print_user_error

app = typer.Typer(help="Hands: check one against the conventions the pipeline needs.", no_args_is_help=True)


@app.command("check")
def check(hand: str = typer.Argument(..., help="a hand directory, its hand.yaml, or a shipped hand's name")) -> None:
    """Check every convention (colliders, tip sites, palm frame, fingers, actuators, couplings); exit 2 naming each problem."""
    from dexfactory.scene.check import check_hand

    console = Console(soft_wrap=True, highlight=False)
    try:
        report = check_hand(hand)
    except DexfactoryError as exc:
        print_user_error(exc)
        raise typer.Exit(2) from None
    for line in report.notes:
        console.print(f"note: {line}")
    for line in report.warnings:
        console.print(f"[yellow]warning:[/] {line}")
    for line in report.problems:
        Console(stderr=True, soft_wrap=True, highlight=False).print(f"[bold red]problem:[/] {line}")
    if not report.ok:
        console.print(f"{report.source}: {len(report.problems)} problem(s), {len(report.warnings)} warning(s)")
        raise typer.Exit(2)
    console.print(f"{report.source}: ok ({len(report.warnings)} warning(s))")
