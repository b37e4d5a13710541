"""Record one closed loop of the mixing layer (transfer -> gaps -> allocate -> collect -> hybrid ->
re-select) as a JSON result: the per-type gap tables each `dexfactory gaps` report wrote.

Usage: python benchmarks/mix_loop.py --name mix-loop-cpu STAGE=REPORT_DIR ... (each REPORT_DIR
holds a gaps.json from `dexfactory gaps`) [--qa LABEL=EPISODES_DIR ...] (the QA summary of a
`dexfactory real collect` / `real qa` directory: episodes, accepted, rejection reasons)
[--wall STEP=SECONDS ...] (wall time of each loop step, as timed by the caller)
[--commands LOG] (the loop's commands: `benchmarks/mix_loop.sh`'s loop.log, step<TAB>seconds<TAB>command).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from device_info import cpu_cores, cpu_model, write_result  # noqa: E402

ROW_KEYS = ("grasp_type", "grasp_name", "category", "n_sim", "n_real", "n_demo", "sim_success", "real_success",
            "real_lo", "real_hi", "gap", "gap_lo", "gap_hi", "flag", "priority")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--name", default="mix-loop-cpu")
    ap.add_argument("--note", default="")
    ap.add_argument("stages", nargs="+", help="stage=report_dir")
    ap.add_argument("--qa", action="append", default=[], help="label=episodes_dir with a qa_report.json")
    ap.add_argument("--wall", action="append", default=[], help="step=seconds")
    ap.add_argument("--commands", type=Path, help="loop.log of benchmarks/mix_loop.sh (step, seconds, command)")
    args = ap.parse_args()
    out = {"benchmark": "mix_loop", "device": {"cpu": cpu_model(), "cores": cpu_cores()}, "note": args.note,
           "stages": {}, "qa": {}, "wall_s": {}}
    if args.commands:
        out["commands"] = [dict(zip(("step", "wall_s", "command"), line.split("\t", 2)))
                           for line in args.commands.read_text().splitlines() if line]
        for c in out["commands"]:
            c["wall_s"] = float(c["wall_s"])
    for item in args.qa:
        label, _, d = item.partition("=")
        r = json.loads((Path(d) / "qa_report.json").read_text())
        s = r["summary"]
        out["qa"][label] = {"directory": d, "episodes": s["episodes"], "accepted": s["accepted"],
                            "rejected": s["rejected"], "reason_counts": s["reason_counts"],
                            "max_residual_mm": [min(e["metrics"]["max_residual_mm"] for e in r["episodes"]),
                                                max(e["metrics"]["max_residual_mm"] for e in r["episodes"])]
                            if r["episodes"] else None}
    for item in args.wall:
        step, _, sec = item.partition("=")
        out["wall_s"][step] = float(sec)
    for item in args.stages:
        stage, _, d = item.partition("=")
        g = json.loads((Path(d) / "gaps.json").read_text())
        out["stages"][stage] = {"inputs": g["inputs"], "policy": g["policy"],
                                "rows": [{k: r.get(k) for k in ROW_KEYS} for r in g["rows"] if r["category"] == "*"]}
    path = Path(__file__).resolve().parent / "results" / f"{args.name}.json"
    write_result(out, path)
    print(path)


if __name__ == "__main__":
    main()
