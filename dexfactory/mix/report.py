"""The gaps report: sim vs real success per type with intervals, the allocation, the hybrid's
composition, as rich tables (terminal), a PNG and markdown."""

from __future__ import annotations

import os
import sys
from pathlib import Path

from dexfactory.mix.gaps import ALL, GapRow


def _pct(x) -> str:
    return "-" if x is None else f"{100 * x:.0f}%"


def _ci(lo, hi) -> str:
    return "-" if lo is None else f"[{100 * lo:.0f}, {100 * hi:.0f}]"


def _signed(x) -> str:
    return "-" if x is None else f"{100 * x:+.0f}"


def _gap(r: GapRow) -> str:
    return "-" if r.gap is None else f"{100 * r.gap:+.0f} [{100 * r.gap_lo:+.0f}, {100 * r.gap_hi:+.0f}]"


def gap_lines(rows: list[GapRow]) -> tuple[list[str], list[list[str]]]:
    """Header and cells of the per-type table (category rows only for types seen on several)."""
    per_type = {}
    for r in rows:
        per_type.setdefault((r.hand, r.grasp_type), []).append(r)
    head = ["hand", "type", "category", "sim", "sim 95%", "real", "real 95%", "gap (pp) [95%]", "n sim/real", "flag"]
    out = []
    for (_, _), rs in per_type.items():
        cats = [r for r in rs if r.category != ALL]
        for r in [x for x in rs if x.category == ALL] + (cats if len(cats) > 1 else []):
            flag = r.flag if r.flag != "ok" else ("PRIORITY" if r.priority else "gap" if r.significant else "")
            out.append([r.hand, f"{r.grasp_type} {r.grasp_name}" if r.category == ALL else "",
                        "all" if r.category == ALL else r.category, _pct(r.sim_success), _ci(r.sim_lo, r.sim_hi),
                        _pct(r.real_success), _ci(r.real_lo, r.real_hi), _gap(r),
                        f"{r.n_sim}/{r.n_real}" + (f" ({r.n_demo} demos)" if r.n_demo else ""), flag])
    return head, out


def print_report(rows: list[GapRow], cells=None, hybrid: dict | None = None, console=None) -> None:
    """Rich tables of the gaps, the allocation and the hybrid composition."""
    from rich.console import Console  # noqa: PLC0415
    from rich.table import Table  # noqa: PLC0415

    # off a terminal rich would wrap the tables at 80 columns; logs read better whole
    console = console or Console(width=None if sys.stdout.isatty() else 160)
    if rows:
        head, body = gap_lines(rows)
        t = Table(title="Transfer gaps (sim - real)")
        for h in head:
            t.add_column(h)
        for b in body:
            t.add_row(*b, style="bold red" if b[-1] == "PRIORITY" else None)
        console.print(t)
    if cells:
        a = Table(title="Real-demo allocation")
        for h in ("type", "category", "gap", "score", "demos", "hours", "why"):
            a.add_column(h)
        for c in cells:
            a.add_row(f"{c.grasp_type} {c.grasp_name}", c.category, _signed(c.gap),
                      f"{c.score:.3f}", str(c.demos), f"{c.hours:.1f}", c.reason)
        console.print(a)
    if hybrid:
        h = Table(title=f"Hybrid composition ({hybrid['n_samples']} samples)")
        for col in ("type", "sim", "real", "real weight", "gap"):
            h.add_column(col)
        for w in hybrid["weights"].values():
            h.add_row(w["grasp_name"], str(w["n_sim"]), str(w["n_real"]), f"{w['real']:.2f}", _signed(w["gap"]))
        console.print(h)


def markdown(rows: list[GapRow], cells=None, hybrid: dict | None = None, png: str | None = None) -> str:
    """The same report as markdown."""
    head, body = gap_lines(rows)
    md = ["# Transfer gaps", "", "Gap = sim success - real success, percentage points; intervals 95 % "
          "(Wilson for rates, Newcombe's hybrid score interval for the gap).", ""]
    if png:
        md += [f"![sim vs real success per type]({png})", ""]
    md += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)] + ["| " + " | ".join(b) + " |" for b in body]
    if cells:
        md += ["", "## Allocation", "", "| type | category | gap | score | demos | hours | why |", "|---|---|---|---|---|---|---|"]
        md += [f"| {c.grasp_type} {c.grasp_name} | {c.category} | {_signed(c.gap)} | "
               f"{c.score:.3f} | {c.demos} | {c.hours:.1f} | {c.reason} |" for c in cells]
    if hybrid:
        md += ["", f"## Hybrid composition ({hybrid['n_samples']} samples, sim tactile {hybrid['modality']['sim_tactile']})",
               "", "| type | sim | real | real weight | gap |", "|---|---|---|---|---|"]
        md += [f"| {w['grasp_name']} | {w['n_sim']} | {w['n_real']} | {w['real']:.2f} | {_signed(w['gap'])} |"
               for w in hybrid["weights"].values()]
    return "\n".join(md) + "\n"


def plot(rows: list[GapRow], path: str | Path, title: str = "sim vs real success per grasp type") -> Path:
    """Sim and real success per type with 95 % intervals (bars + error bars), priority types marked."""
    import matplotlib  # noqa: PLC0415

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415
    import numpy as np  # noqa: PLC0415

    types = [r for r in rows if r.category == ALL]
    x = np.arange(len(types))
    fig, ax = plt.subplots(figsize=(max(6.0, 0.8 * len(types) + 2), 4.2))
    for off, key, colour, label in ((-0.2, "sim", "#4c72b0", "sim"), (0.2, "real", "#dd8452", "real (station)")):
        val = np.array([getattr(r, f"{key}_success") if getattr(r, f"{key}_success") is not None else np.nan for r in types])
        lo = np.array([getattr(r, f"{key}_lo") if getattr(r, f"{key}_lo") is not None else np.nan for r in types])
        hi = np.array([getattr(r, f"{key}_hi") if getattr(r, f"{key}_hi") is not None else np.nan for r in types])
        ax.bar(x + off, val, 0.4, color=colour, label=label)
        ax.errorbar(x + off, val, yerr=[val - lo, hi - val], fmt="none", ecolor="black", capsize=3, lw=1)
    for i, r in enumerate(types):
        if r.priority:
            ax.annotate("priority", (i, 1.04), ha="center", color="red", fontsize=8)
        elif r.flag != "ok":
            ax.annotate("few trials", (i, 1.04), ha="center", color="gray", fontsize=8)
    ax.set_xticks(x, [f"{r.grasp_type}\n{r.grasp_name}" for r in types], fontsize=7)
    ax.set_ylim(0, 1.25)
    ax.set_ylabel("success")
    ax.set_title(title)
    ax.legend(loc="upper right", ncol=2, fontsize=8)
    fig.tight_layout()
    path = Path(path)
    tmp = path.with_name(path.stem + ".partial.png")
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    os.replace(tmp, path)
    return path
