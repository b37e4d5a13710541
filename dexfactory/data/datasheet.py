"""A markdown datasheet of an episode directory ("Datasheets for Datasets" in short).

Read from the episodes' ``/metadata`` and the schema check alone (no frames are loaded), so it
is quick on large directories: counts per grasp type / object category / source / split,
the randomisation actually drawn, QA (schema, success, lift heights, real-side residuals) and
the known limits of the data.
"""

from __future__ import annotations

import json
import os
from collections import Counter, defaultdict
from pathlib import Path

import h5py
import numpy as np

from dexfactory.data.episodes import check_episode, list_episodes, list_incomplete, read_metadata, read_sidecar
from dexfactory.data.splits import MANIFEST_NAME, read_split_manifest
from dexfactory.errors import DataError

DATASHEET_NAME = "DATASHEET.md"

KNOWN_LIMITS_SIM = [
    "Sim physics is rigid-body MuJoCo (elliptic cones, soft contacts ~0.1 mm deep): no deformable objects, "
    "no cable or gear dynamics of the real hand.",
    "Tactile images are the geometric proxy of `dexfactory.tactile` (gel indentation depth per taxel, uint8 = "
    "depth / pad thickness), not rendered GelSight RGB.",
    "An episode's object scale is its grasp's own (drawn from the preset's range at synthesis): a fixed grasp "
    "pose does not fit a re-scaled object.",
    "Cameras render at the control ticks (no 30 Hz camera stream, no motion blur); depth is the exact z-buffer "
    "in mm, no sensor noise or holes except the background (0).",
    "The wrist is a mocap body (an ideal arm): no arm dynamics, reach limits or collisions with the arm.",
    "`success` judges the lift and the 2 s hold only; the place phase is recorded but not judged.",
]
KNOWN_LIMITS_REAL = [
    "Real-side episodes written by the sim stand-in (`dexfactory real collect`) are simulated too: their "
    "'reality gap' is the stand-in's reality profile, not hardware.",
]


def _table(header: list[str], rows: list[list]) -> str:
    lines = ["| " + " | ".join(header) + " |", "| " + " | ".join("---" for _ in header) + " |"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def _type_name(t) -> str:
    from dexfactory.taxonomy import grasp_type  # noqa: PLC0415 - names only

    try:
        return f"{int(t)} {grasp_type(int(t)).name}"
    except Exception:  # noqa: BLE001 - an unknown id still gets a row
        return str(t)


def datasheet_markdown(directory: str | Path) -> str:
    """The datasheet of an episode directory as markdown text.

    Args:
      directory: an episode directory (``*.h5`` + ``normalization.json``; ``splits.json`` and
        ``episodes.json`` are used when present).

    Returns:
      Markdown.
    """
    directory = Path(directory)
    files = list_episodes(directory)
    if not files:
        raise DataError(f"{directory}: no complete episodes (*.h5); nothing to describe")
    bounds = read_sidecar(directory)
    metas = {p.name: read_metadata(p) for p in files}
    problems = {p.name: check_episode(p, bounds) for p in files}
    split_of: dict[str, str] = {}
    if (directory / MANIFEST_NAME).exists():
        split_of = read_split_manifest(directory).assignment()
    out = [f"# Datasheet: `{directory.name}`", ""]

    src = Counter(m.get("source", "?") for m in metas.values())
    succ = sum(bool(m.get("success")) for m in metas.values())
    steps = [int(m.get("n_steps", 0)) for m in metas.values()]
    hz = sorted({float(m.get("control_hz", 0)) for m in metas.values()})
    out += ["## Summary", "",
            f"- episodes: **{len(files)}** ({', '.join(f'{k} {v}' for k, v in sorted(src.items()))}); "
            f"interrupted `.partial` files left out: {len(list_incomplete(directory))}",
            f"- hand: {bounds.hand} ({len(bounds.joint_names)} joints, order in `normalization.json`)",
            f"- success: {succ} of {len(files)} ({100.0 * succ / len(files):.1f}%)",
            f"- length: {min(steps)}-{max(steps)} steps at {', '.join(f'{h:g}' for h in hz)} Hz "
            f"({sum(steps) / max(hz[-1], 1e-9) / 60:.1f} min in all)",
            f"- operators: {', '.join(sorted({str(m.get('operator_id')) for m in metas.values()}))}", ""]

    cams: dict[str, set] = defaultdict(set)
    fingers: dict[str, set] = defaultdict(set)
    first_of_source = {}
    for p in files:
        first_of_source.setdefault(metas[p.name].get("source", "?"), p)
    for p in first_of_source.values():  # one file per source: the frame layout, not the metadata's word for it
        with h5py.File(p, "r") as f:
            for c, ds in f["observations/images"].items():
                cams[c].add(f"{ds.shape[2]}x{ds.shape[1]}" + (" + depth" if f"observations/depth/{c}" in f else ""))
            for finger, ds in f["observations/tactile"].items():
                fingers[finger].add(f"{ds.shape[2]}x{ds.shape[1]}")
    out += ["## Contents", "",
            "Layout: `dexfactory/data/episodes.py` (DESIGN.md \"Episode HDF5\"): `/observations/images/{camera}` "
            "uint8 RGB, `/observations/depth/{camera}` uint16 mm (sim), `/observations/joint_positions` and "
            "`/actions` float32 in [-1, 1] (denormalise with `normalization.json`), `/observations/joint_torques` "
            "float32 N·m, `/observations/tactile/{finger}` uint8, `/metadata` JSON.", "",
            "- cameras: " + (", ".join(c + " (" + ", ".join(sorted(s)) + ")" for c, s in sorted(cams.items())) or "none"),
            "- tactile: " + (", ".join(f + " (" + ", ".join(sorted(s)) + ")" for f, s in sorted(fingers.items())) or "none"),
            ""]

    def count_table(field: str, label: str) -> list[str]:
        by: dict[str, Counter] = defaultdict(Counter)
        for name, m in metas.items():
            key = _type_name(m.get(field)) if field == "grasp_type" else str(m.get(field))
            by[key][m.get("source", "?")] += 1
            by[key]["success"] += bool(m.get("success"))
            by[key][split_of.get(name, "unsplit")] += 1
        sources = sorted(src)
        splits = [s for s in ("train", "val", "test", "unsplit") if any(c[s] for c in by.values())]
        rows = [[k, sum(c[s] for s in sources), *(c[s] for s in sources), *(c[s] for s in splits),
                 f"{100.0 * c['success'] / max(1, sum(c[s] for s in sources)):.0f}%"]
                for k, c in sorted(by.items(), key=lambda kv: (int(kv[0].split(" ")[0]), kv[0]) if field == "grasp_type"
                                   and kv[0].split(" ")[0].isdigit() else (0, kv[0]))]
        return [f"## Per {label}", "", _table([label, "episodes", *sources, *splits, "success"], rows), ""]

    out += count_table("grasp_type", "grasp type")
    out += count_table("object_category", "object category")

    out += ["## Splits", ""]
    if split_of:
        m = read_split_manifest(directory)
        strata = Counter()
        for name, meta in metas.items():
            key = (meta.get("grasp_type"), meta.get("object_category"), meta.get("operator_id"))
            strata[(key, split_of.get(name))] += 1
        keys = {k for k, _ in strata}
        full = sum(all(strata[(k, s)] for s in ("train", "val", "test")) for k in keys)
        unlisted = [n for n in metas if n not in split_of]
        out += [f"`{MANIFEST_NAME}` (seed {m.seed}, fractions {m.fractions}, stratified by "
                f"{', '.join(m.stratify_by)}): " + ", ".join(f"{k} {len(v)}" for k, v in m.splits.items()) + ".",
                f"{full} of {len(keys)} strata appear in all three splits (a stratum needs 3 episodes for that).",
                *([f"{len(unlisted)} episodes are not in the manifest (added after the split): run "
                   "`dexfactory split` again."] if unlisted else []), ""]
    else:
        out += ["No split manifest yet: `dexfactory split DIR` writes `splits.json` (stratified 80/10/10).", ""]

    sims = [m for m in metas.values() if m.get("source") == "sim"]
    out += ["## Sources and provenance", ""]
    runs = Counter(str((m.get("grasp") or {}).get("run")) for m in sims)
    if sims:
        out += [f"- sim: {len(sims)} episodes rolled out from validated grasps of "
                + ", ".join(f"`{r}` ({n})" for r, n in runs.items())
                + "; each episode's `/metadata/grasp` names its shard row, template and seed."]
    reals = [m for m in metas.values() if m.get("source") == "real"]
    if reals:
        out += [f"- real: {len(reals)} episodes from {len({m.get('operator_id') for m in reals})} operators "
                f"(practice episodes are kept apart in `practice/`)."]
    out += [""]

    out += ["## Randomisation", ""]
    draws = [m["randomization"] for m in sims if isinstance(m.get("randomization"), dict)]
    if draws:
        presets = Counter(str(m.get("randomization_preset")) for m in sims)
        rows = []
        for k in sorted(draws[0]):
            v = np.array([d[k] for d in draws if k in d], float)
            rows.append([k, f"{v.min():.4g}", f"{v.mean():.4g}", f"{v.max():.4g}"])
        out += [f"Preset(s): {', '.join(f'`{p}` ({n})' for p, n in presets.items())}. One draw per episode "
                "(`/metadata/randomization`), applied to the physics (friction, object mass, actuator gains, joint "
                "damping, table height) and to the rendering (camera pose noise, light intensity).", "",
                _table(["parameter", "min", "mean", "max"], rows), ""]
    else:
        out += ["No randomisation draws recorded (real episodes only).", ""]

    bad = {k: v for k, v in problems.items() if v}
    out += ["## Quality", "",
            f"- schema check (`dexfactory check-episodes`): {len(files) - len(bad)} of {len(files)} files pass"]
    for name, probs in sorted(bad.items())[:20]:
        out += [f"  - `{name}`: " + "; ".join(probs)]
    lifts = [float(m["lift_height_m"]) for m in sims if "lift_height_m" in m]
    if lifts:
        out += [f"- sim lift height held (lowest over the hold): median {1000 * np.median(lifts):.0f} mm, "
                f"target {1000 * float(sims[0].get('lift_target_m', 0.1)):.0f} mm"]
    qa_path = directory / "qa_report.json"
    if qa_path.exists():
        out += [f"- real-side QA report: `{qa_path.name}`"]
    job = directory / "episodes.json"
    if job.exists():
        doc = json.loads(job.read_text())
        out += [f"- episode job: config `{doc.get('config_hash')}` (`episodes.json`)"]
    out += ["", "## Known limits", ""]
    out += [f"- {line}" for line in (KNOWN_LIMITS_SIM if sims else []) + (KNOWN_LIMITS_REAL if reals else [])]
    return "\n".join(out) + "\n"


def write_datasheet(directory: str | Path, out: str | Path | None = None) -> Path:
    """Write the datasheet (default ``<directory>/DATASHEET.md``) atomically.

    Args:
      directory: an episode directory.
      out: the markdown file.

    Returns:
      The path written.
    """
    text = datasheet_markdown(directory)
    out = Path(out) if out else Path(directory) / DATASHEET_NAME
    tmp = out.with_name(out.name + ".partial")
    tmp.write_text(text)
    os.replace(tmp, out)
    return out
