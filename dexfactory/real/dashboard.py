"""Streamlit coverage dashboard for a collection directory.

Shows demos per (grasp_type, object_category) against the train/val/test targets, success by
grasp type, tactile sensor health, recording integrity and the flagged (rejected) episodes
with their reasons. Run: ``streamlit run dexfactory/real/dashboard.py -- <episodes_dir>``
(or ``dexfactory real dashboard <episodes_dir>``). The tables come from
:func:`dashboard_tables`, which tests compare with the episode files.
"""

from __future__ import annotations

import json
import os
import sys
from collections import defaultdict
from pathlib import Path

from dexfactory.errors import DataError


def dashboard_tables(directory: str | Path, targets: dict | None = None) -> dict:
    """Everything the dashboard shows, as lists of rows (re-runs QA if ``qa_report.json`` is missing)."""
    from dexfactory.real.qa import qa_directory  # noqa: PLC0415
    from dexfactory.real.sessions import coverage  # noqa: PLC0415

    directory = Path(directory)
    if not directory.is_dir():
        raise DataError(f"{directory}: no such episodes directory")
    report_path = directory / "qa_report.json"
    report = json.loads(report_path.read_text()) if report_path.exists() else qa_directory(directory)
    plan_path = directory / "session_plan.json"
    if targets is None:
        targets = (json.loads(plan_path.read_text()).get("split_targets") if plan_path.exists() else None) or \
            {"train": 50, "val": 10, "test": 10}
    records = report["episodes"]
    cov = [{"grasp type": f"{c.grasp_type} {c.grasp_name}", "category": c.object_category, "recorded": c.recorded,
            "accepted": c.accepted, "train": f"{c.train}/{targets['train']}", "val": f"{c.val}/{targets['val']}",
            "test": f"{c.test}/{targets['test']}"} for c in coverage(records, targets)]
    by_type = [{"grasp type": k, "episodes": v["n"], "accepted": v["accepted"], "successes": v["success"],
                "success rate": f"{100 * v['success_rate']:.0f}%"} for k, v in report["by_grasp_type"].items()]
    health = defaultdict(lambda: {"episodes": 0, "dropout": 0.0, "unhealthy": 0, "flat-line": 0, "saturated": 0})
    for r in records:
        for finger, d in r.get("metrics", {}).get("tactile_dropout", {}).items():
            h = health[finger]
            h["episodes"] += 1
            h["dropout"] += d
            th = r.get("tactile_health", {}).get(finger)
            if th is not None:
                h["unhealthy"] += int(not th["healthy"])
                h["flat-line"] += int(th["flat_line"])
                h["saturated"] += int(th["saturation_fraction"] > 0.05)
    tactile = [{"sensor": f, "episodes": h["episodes"], "mean dropout": f"{100 * h['dropout'] / max(1, h['episodes']):.2f}%",
                "unhealthy": h["unhealthy"], "flat-line": h["flat-line"], "saturated": h["saturated"]}
               for f, h in sorted(health.items())]
    s = report["summary"]
    integrity = [{"check": "complete episode files", "value": str(s["episodes"])},
                 {"check": "schema failures", "value": str(s["schema_failures"])},
                 {"check": "interrupted (.partial) files", "value": str(s["incomplete_files"])},
                 {"check": "mean steps per episode",
                  "value": f"{sum(r.get('n_steps', 0) for r in records) / max(1, len(records)):.1f}"}]
    flagged = [{"episode": r["episode_id"], "grasp type": r.get("grasp_name"), "object": r.get("object_id"),
                "operator": r.get("operator_id"), "reasons": "; ".join(r["reasons"])}
               for r in records if not r["accepted"]]
    return {"summary": {"episodes": s["episodes"], "accepted": s["accepted"], "rejected": s["rejected"],
                        "success": s["success"], "incomplete": s["incomplete_files"]},
            "coverage": cov, "by_grasp_type": by_type, "tactile": tactile, "integrity": integrity, "flagged": flagged}


def main(argv: list[str] | None = None) -> None:
    import pandas as pd  # noqa: PLC0415 - dashboard extra
    import streamlit as st  # noqa: PLC0415

    argv = sys.argv[1:] if argv is None else argv
    directory = argv[0] if argv else os.environ.get("DEXFACTORY_EPISODES", ".")
    st.set_page_config(page_title="dexfactory coverage", layout="wide")
    st.title("dexfactory — collection coverage")
    st.caption(f"episodes: {Path(directory).resolve()}")
    try:
        tables = dashboard_tables(directory)
    except DataError as exc:
        st.error(str(exc))
        return
    cols = st.columns(5)
    for col, (label, value) in zip(cols, tables["summary"].items()):
        col.metric(label, value)

    def table(title, rows):
        st.subheader(title)
        if rows:
            st.table(pd.DataFrame(rows))
        else:
            st.write("none")

    table("Demonstrations per (grasp type, object category)", tables["coverage"])
    table("Success by grasp type", tables["by_grasp_type"])
    table("Tactile sensor health", tables["tactile"])
    table("Recording integrity", tables["integrity"])
    table("Flagged episodes", tables["flagged"])


if __name__ == "__main__":
    main()
