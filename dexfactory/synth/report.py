"""The run report of a synthesis job: ``report.md`` + PNG plots, from the manifest alone.

Everything is computed from ``manifest.json`` (per-shard counts and per-chunk statistics), so a
report can be regenerated for any job directory, finished or not, without reading the shards.

Definitions (per grasp type):
- candidates: stage-1 survivors sent to stage 2;
- refined: candidates that passed stage 2 and were validated (stored);
- acceptance: validated successes / candidates (the Dexonomy GSR counts successes / refined:
  both are reported);
- soft success: mean over refined grasps of the fraction of randomised replicas that passed.

Coverage (per grasp type x object category, :func:`coverage`): the types the job ran templates
of and the categories of its object set (``state.types`` / ``state.objects``, which the job
records when it starts), every cell shown, the empty ones too, so a user sees where data is thin.
"""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import numpy as np

from dexfactory.data.shards import load_manifest


def _type_name(t: int) -> str:
    try:
        from dexfactory.taxonomy import grasp_type

        return grasp_type(int(t)).name
    except Exception:  # an unknown id still gets a row
        return f"type {t}"


def coverage(manifest: dict) -> dict:
    """Candidates, refined and validated grasps per (grasp type, object category), every cell.

    Types: those the job ran templates of (``state.types``) and any with rows or candidates;
    categories: those of the job's object set (``state.objects``, object id -> category) and any
    with rows. A manifest written before the job recorded them shows the cells it has data for.

    Args:
      manifest: a job's manifest (``data.load_manifest``).

    Returns:
      ``{"types": [id], "categories": [name], "cells": {(type, category): {"candidates",
      "refined", "success"}}}`` with a zero entry for every cell without data.
    """
    state = manifest.get("state", {})
    category_of = dict(state.get("objects", {}))
    types = {int(t) for t in state.get("types", [])}
    categories = set(category_of.values())
    cells: dict = defaultdict(lambda: {"candidates": 0, "refined": 0, "success": 0})
    for s in manifest["shards"]:
        st = s.get("stats", {})
        category = category_of.get(st.get("object_id"))
        if category is None:  # an older manifest: a chunk is one object, its rows name the category
            category = next((c["object_category"] for c in s.get("counts", [])), None)
        for t, e in st.get("per_type", {}).items():
            types.add(int(t))
            if category is not None:
                cells[(int(t), category)]["candidates"] += int(e.get("candidates", 0))
    for c in manifest["counts"]:
        key = (int(c["grasp_type"]), c["object_category"])
        types.add(key[0])
        categories.add(key[1])
        cells[key]["refined"] += int(c["rows"])
        cells[key]["success"] += int(c["success"])
    categories |= {c for (_, c) in cells}
    types, categories = sorted(types), sorted(categories)
    return {"types": types, "categories": categories,
            "cells": {(t, c): dict(cells[(t, c)]) for t in types for c in categories}}


def summarize(manifest: dict) -> dict:
    """Per-type, per-round and per-(type, category) aggregates plus throughput.

    Args:
      manifest: a job's manifest (``data.load_manifest``).

    Returns:
      The aggregates as a dict (what ``report.md`` shows).
    """
    per_type = defaultdict(lambda: defaultdict(float))
    per_round = defaultdict(lambda: defaultdict(lambda: defaultdict(float)))
    reasons = defaultdict(int)
    seconds = steps = 0.0
    timeline = []
    stage = defaultdict(float)
    for s in manifest["shards"]:
        st = s.get("stats", {})
        for t, e in st.get("per_type", {}).items():
            for k, v in e.items():
                per_type[int(t)][k] += v
                per_round[s["round"]][int(t)][k] += v
        for r, v in st.get("reasons", {}).items():
            reasons[r] += v
        for t, v in st.get("skipped", {}).items():  # candidates of dead (type, object) pairs, not run
            per_type[int(t)]["skipped"] += v
        seconds += st.get("seconds", 0.0)
        steps += st.get("steps", 0)
        for k in ("refine_s", "validate_s", "tactile_s"):
            stage[k] += st.get(k, 0.0)
        timeline.append((seconds, s["success"], sum(e["candidates"] for e in st.get("per_type", {}).values())))
    cand_total = sum(v["candidates"] for v in per_type.values())
    align_s = sum(r.get("align_seconds", 0.0) for r in manifest["state"].get("rounds", {}).values())
    return {
        "per_type": per_type, "per_round": per_round, "reasons": dict(reasons),
        "seconds": seconds, "align_seconds": align_s, "steps": steps, "timeline": timeline, "stage": dict(stage),
        "candidates": cand_total, "rows": manifest["total_rows"], "success": manifest["total_success"],
        "types_with_success": sorted(t for t, v in per_type.items() if v["success"] > 0),
        "coverage": coverage(manifest),
    }


def _rate(a, b) -> float:
    return float(a) / float(b) if b else 0.0


def _plots(summary: dict, out: Path) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    files = []
    types = sorted(summary["per_type"])
    labels = [f"{t} {_type_name(t)}" for t in types]

    # coverage heat map: validated grasps per (type, category); grey = no candidates there
    cov = summary["coverage"]
    if cov["types"] and cov["categories"]:
        ct, cc = cov["types"], cov["categories"]
        grid = np.full((len(ct), len(cc)), np.nan)
        for (t, c), e in cov["cells"].items():
            if e["candidates"] or e["refined"]:
                grid[ct.index(t), cc.index(c)] = e["success"]
        cmap = plt.get_cmap("viridis").with_extremes(bad="0.85")
        fig, ax = plt.subplots(figsize=(2.0 + 0.6 * len(cc), 1.2 + 0.35 * len(ct)))
        im = ax.imshow(np.ma.masked_invalid(grid), cmap=cmap, aspect="auto", vmin=0)
        ax.set_xticks(range(len(cc)), cc, rotation=45, ha="right")
        ax.set_yticks(range(len(ct)), [f"{t} {_type_name(t)}" for t in ct], fontsize=7)
        for i in range(len(ct)):
            for j in range(len(cc)):
                ax.text(j, i, "·" if np.isnan(grid[i, j]) else int(grid[i, j]), ha="center", va="center", fontsize=6,
                        color="0.4" if np.isnan(grid[i, j]) else "w")
        fig.colorbar(im, ax=ax, label="validated grasps")
        ax.set_title("validated grasps per (type, category); grey: no candidates")
        fig.savefig(out / "grasps_per_type_category.png", dpi=110, bbox_inches="tight")
        plt.close(fig)
        files.append("grasps_per_type_category.png")

    if types:
        acc = [_rate(summary["per_type"][t]["success"], summary["per_type"][t]["candidates"]) for t in types]
        soft = [_rate(summary["per_type"][t]["soft_success_sum"], summary["per_type"][t]["refined"]) for t in types]
        x = np.arange(len(types))
        fig, ax = plt.subplots(figsize=(max(6, 0.45 * len(types)), 4))
        ax.bar(x - 0.2, acc, 0.4, label="acceptance (success / candidates)")
        ax.bar(x + 0.2, soft, 0.4, label="soft success (mean over refined)")
        ax.set_xticks(x, labels, rotation=60, ha="right", fontsize=7)
        ax.set_ylim(0, 1)
        ax.legend(fontsize=8)
        ax.set_title("acceptance and soft success per type")
        fig.tight_layout()
        fig.savefig(out / "acceptance_per_type.png", dpi=110)
        plt.close(fig)
        files.append("acceptance_per_type.png")

        rounds = sorted(summary["per_round"])
        fig, ax = plt.subplots(figsize=(6, 4))
        for t in types:
            ys = [_rate(summary["per_round"][r][t]["success"], summary["per_round"][r][t]["candidates"])
                  if summary["per_round"][r][t]["candidates"] else np.nan for r in rounds]
            ax.plot(rounds, ys, marker="o", label=str(t))
        ax.set_xlabel("round")
        ax.set_ylabel("acceptance")
        ax.set_xticks(rounds)
        ax.set_title("per-round acceptance per type (template growth)")
        ax.legend(fontsize=6, ncol=3)
        fig.tight_layout()
        fig.savefig(out / "per_round_acceptance.png", dpi=110)
        plt.close(fig)
        files.append("per_round_acceptance.png")

    if summary["timeline"]:
        t = np.array([e[0] for e in summary["timeline"]])
        s = np.cumsum([e[1] for e in summary["timeline"]])
        c = np.cumsum([e[2] for e in summary["timeline"]])
        fig, ax = plt.subplots(figsize=(6, 4))
        ax.plot(t, s, label="validated grasps")
        ax.plot(t, c, label="candidates processed")
        ax.set_xlabel("processing time (s, stage 2 + validation + tactile)")
        ax.set_ylabel("count")
        ax.set_title("throughput")
        ax.legend()
        fig.tight_layout()
        fig.savefig(out / "throughput.png", dpi=110)
        plt.close(fig)
        files.append("throughput.png")
    return files


def _coverage_lines(cov: dict) -> list[str]:
    """The report's coverage section: one row per type, one column per category, empty cells shown."""
    ct, cc, cells = cov["types"], cov["categories"], cov["cells"]
    if not (ct and cc):
        return []
    lines = ["", "## Coverage per (type, category)", "",
             "Each cell: validated / candidates (stage-1 survivors sent to stage 2); **—**: the job ran no "
             "candidate of that type on that category. Categories with a validated grasp: the last column.", "",
             "| type | name | " + " | ".join(cc) + " | categories |", "|---:|---|" + "---:|" * len(cc) + "---:|"]
    empty = thin = 0
    for t in ct:
        row = []
        for c in cc:
            e = cells[(t, c)]
            row.append(f"{e['success']}/{e['candidates']}" if e["candidates"] or e["refined"] else "—")
            empty += e["success"] == 0
        covered = sum(cells[(t, c)]["success"] > 0 for c in cc)
        thin += covered < min(3, len(cc))
        lines.append(f"| {t} | {_type_name(t)} | " + " | ".join(row) + f" | {covered} |")
    lines += ["", f"{empty} of {len(ct) * len(cc)} cells have no validated grasp; {thin} of {len(ct)} types validate "
              f"on fewer than {min(3, len(cc))} categories."]
    return lines


def write_report(job_dir: str | Path) -> Path:
    """Write ``report.md`` and its plots into ``job_dir``.

    Args:
      job_dir: a job directory with a manifest.

    Returns:
      The report's path.
    """
    job_dir = Path(job_dir)
    manifest = load_manifest(job_dir)
    summary = summarize(manifest)
    plots = _plots(summary, job_dir)
    cfg = manifest["config"]
    state = manifest["state"]
    wall = state.get("wall_seconds", 0.0)
    lines = [
        f"# Synthesis report — {cfg.get('hand')} on {cfg.get('objects')}",
        "",
        f"- engine: `{cfg.get('engine')}`, randomization `{cfg.get('randomization')}`, K = {cfg.get('replicas')} replicas, "
        f"seed {cfg.get('seed')}, code {manifest.get('code_version')}, config hash `{manifest['config_hash'][:12]}`",
        f"- validated grasps (success): **{summary['success']}** of {summary['rows']} refined "
        f"({int(summary['candidates'])} stage-2 candidates); types with a success: {len(summary['types_with_success'])}",
        f"- complete: {manifest.get('complete')} (target n = {cfg.get('n')})",
        f"- wall time (all runs of this job): {wall:.1f} s; stage 1 {summary['align_seconds']:.1f} s, "
        f"stage 2 {summary['stage'].get('refine_s', 0):.1f} s, validation {summary['stage'].get('validate_s', 0):.1f} s, "
        f"tactile {summary['stage'].get('tactile_s', 0):.1f} s",
    ]
    if wall > 0:
        lines.append(f"- throughput: {summary['success'] / wall:.2f} validated grasps/s, "
                     f"{summary['candidates'] / wall:.2f} candidates/s end to end; "
                     f"{summary['steps'] / max(summary['seconds'], 1e-9):,.0f} physics steps/s in stages 2 + validation")
    lines += ["", "## Per grasp type", "",
              "| type | name | candidates | refined | success | acceptance | GSR (success/refined) | soft success |",
              "|---:|---|---:|---:|---:|---:|---:|---:|"]
    for t in sorted(summary["per_type"]):
        e = summary["per_type"][t]
        lines.append(f"| {t} | {_type_name(t)} | {int(e['candidates'])} | {int(e['refined'])} | {int(e['success'])} | "
                     f"{_rate(e['success'], e['candidates']):.3f} | {_rate(e['success'], e['refined']):.3f} | "
                     f"{_rate(e['soft_success_sum'], e['refined']):.3f} |")
    lines += _coverage_lines(summary["coverage"])
    rounds = sorted(summary["per_round"])
    if rounds:
        lines += ["", "## Per-round acceptance per type (template growth)", "",
                  "Acceptance = successes / candidates of that round; round r uses the templates grown "
                  "from rounds < r.", "",
                  "| type | " + " | ".join(f"round {r}" for r in rounds) + " |",
                  "|---:|" + "---:|" * len(rounds)]
        for t in sorted(summary["per_type"]):
            cells = []
            for r in rounds:
                e = summary["per_round"][r].get(t)
                cells.append(f"{_rate(e['success'], e['candidates']):.3f} ({int(e['success'])}/{int(e['candidates'])})"
                             if e and e["candidates"] else "—")
            lines.append(f"| {t} | " + " | ".join(cells) + " |")
        rs = state.get("rounds", {})
        lines += ["", "| round | templates | grown templates | stage-1 optimised | stage-1 accepted | candidates |",
                  "|---:|---:|---:|---:|---:|---:|"]
        for r in sorted(rs, key=int):
            e = rs[r]
            lines.append(f"| {r} | {e.get('templates')} | {e.get('grown_templates')} | {e.get('aligned')} | "
                         f"{e.get('align_accepted')} | {e.get('candidates')} |")
        if any("aligned_templates" in e for e in rs.values()):
            lines += ["", "Growth rounds (type quota) aligned only the templates grown for the types under their "
                      "share: " + ", ".join(f"round {r}: {rs[r]['aligned_templates']}" for r in sorted(rs, key=int)
                                            if "aligned_templates" in rs[r]) + "."]
        fill = state.get("fill")
        if fill:
            filled = [s for s in manifest["shards"] if s.get("stats", {}).get("fill")]
            lines += ["", f"Type quota: {fill['share']} grasps a type; once no growth round was left, "
                      f"{len(filled)} unrun chunks of the rounds' plans filled n "
                      f"({sum(s['success'] for s in filled)} grasps, the best estimated success rate first)."]
    if summary["reasons"]:
        lines += ["", "## Stage-2 verdicts", "", "| verdict | candidates |", "|---|---:|"]
        for k, v in sorted(summary["reasons"].items(), key=lambda kv: -kv[1]):
            lines.append(f"| {k} | {v} |")
    skipped = {t: int(e["skipped"]) for t, e in summary["per_type"].items() if e.get("skipped")}
    if skipped:
        lines += ["", "Not run (their (type, object) pair had validated none of its first `prune_after` "
                  "candidates that round): " + ", ".join(f"type {t}: {n}" for t, n in sorted(skipped.items())) + "."]
    if plots:
        lines += ["", "## Plots", ""] + [f"![{p[:-4]}]({p})" for p in plots]
    path = job_dir / "report.md"
    path.write_text("\n".join(lines) + "\n")
    return path
