"""Hybrid dataset builder: sim grasps + real episodes -> one weighted, split, normalised manifest.

Per grasp type the recipe sets the share of real samples: ``base_real_weight + gap_gain x gap``
(clipped to ``max_real_weight``; the gap from the transfer trials), or a fixed override. Within
a type, sim samples share the sim weight and real samples the real weight equally; types keep
their natural share of the data. The first seed's modality policy: sim feeds the
vision-proprioception pathway, real data alone the tactile pathway, so every sim sample's
tactile is ``masked`` (or a ``proxy``, by recipe). Every sample names where it came from (job,
shard row, seed, template, generation; or episode file, session, operator, trial); splits are
stratified by (type, category, source, operator) with ``data.splits.stratified_split``. The
manifest is ``hybrid.json`` + ``samples.parquet``; :class:`HybridSampler` draws from it with
those weights.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections import Counter, defaultdict
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dexfactory.errors import ConfigError, DataError
from dexfactory.mix.config import Recipe

MANIFEST = "hybrid.json"
SAMPLES = "samples.parquet"


def recipe_types(recipe: Recipe, where: str) -> set[int] | None:
    """The Feix ids a recipe names (``None`` = all); one ConfigError naming the field for an unknown one."""
    from dexfactory.taxonomy import grasp_type  # noqa: PLC0415

    def ids(values, field):
        out = set()
        for v in values:
            try:
                out.add(grasp_type(int(v) if str(v).isdigit() else v).id)
            except Exception as exc:  # noqa: BLE001 - any lookup failure is the same user error
                raise ConfigError(f"{where}: field '{field}': {v!r} is not a Feix grasp type ({exc}); "
                                  f"use a Feix id 1-33 or a name such as 'tip_pinch'") from None
        return out

    ids(recipe.overrides, "overrides")
    return ids(recipe.types, "types") if recipe.types else None


def real_weight(recipe: Recipe, gtype: int, gap: float | None) -> float:
    """Share of real samples for a type: the override, else base + gain x gap (clipped)."""
    from dexfactory.taxonomy import grasp_type  # noqa: PLC0415

    for key, w in recipe.overrides.items():
        if grasp_type(int(key) if str(key).isdigit() else key).id == gtype:
            if w.real is not None:
                return float(w.real)
            if w.sim is not None:
                return float(1.0 - w.sim)
    g = 0.0 if gap is None else max(float(gap), 0.0)
    return float(min(recipe.max_real_weight, max(0.0, recipe.base_real_weight + recipe.gap_gain * g)))


def check_sim_inputs(jobs) -> None:
    """Refuse sim inputs that cannot be combined: job directories of different hands or job
    configs (``data.integrity.check_mergeable``, the guard ``open_grasps`` applies to several
    runs). Lone shard files carry no manifest; their hands are checked with the rows.

    Args:
      jobs: the ``--sim`` inputs (job directories or shard files).

    Raises:
      DataError: one message naming each run's hand, or what differs between the configs.
    """
    from dexfactory.data import load_manifest, open_grasps  # noqa: PLC0415
    from dexfactory.data.integrity import check_mergeable  # noqa: PLC0415

    dirs = list(dict.fromkeys(str(Path(j).resolve()) for j in jobs if Path(j).is_dir()))
    if len(dirs) < 2:
        return
    hands = {d: set(map(str, open_grasps(d, columns=["hand"])["hand"])) for d in dirs}
    check_mergeable([(d, load_manifest(d)) for d in dirs], hands)


def _sim_rows(jobs, types, recipe: Recipe):
    from dexfactory.data import open_grasps  # noqa: PLC0415

    rows, hands, seen, dup = [], set(), set(), 0
    for job in jobs:
        t = open_grasps(job)            # unfiltered, so a row index points into the job as read back
        if len(t) == 0:
            continue
        keep = np.ones(len(t), bool)
        if types:
            keep &= np.isin(t["grasp_type"], sorted(types))
        if recipe.sim_success_only:
            keep &= t["success"].astype(bool)
        hands |= set(map(str, t["hand"][keep]))
        for i in np.flatnonzero(keep):
            # de-duplication key: the same grasp (object, scale, root pose, joints) listed twice
            key = hashlib.sha1(b"".join(np.round(np.asarray(t[c][i], np.float64), 6).tobytes() for c in
                                        ("object_scale", "root_pos", "root_quat", "grasp_q"))
                               + str(t["object_id"][i]).encode()).hexdigest()
            if key in seen:
                dup += 1
                continue
            seen.add(key)
            prov = {c: (t[c][i].item() if hasattr(t[c][i], "item") else str(t[c][i]))
                    for c in ("seed", "template_id", "generation") if c in t}
            rows.append({"sample_id": f"sim-{key[:16]}", "source": "sim", "kind": "grasp",
                         "grasp_type": int(t["grasp_type"][i]), "object_id": str(t["object_id"][i]),
                         "object_category": str(t["object_category"][i]), "success": bool(t["success"][i]),
                         "path": str(Path(job).resolve()), "row": int(i), "episode_id": None,
                         "provenance": json.dumps({"job": str(Path(job).resolve()), "row": int(i), **prov})})
    return rows, hands, dup


def _real_rows(dirs, types):
    from dexfactory.data.episodes import list_episodes, read_sidecar  # noqa: PLC0415

    rows, bounds, dup = [], [], 0
    by_id: dict[str, tuple[str, str]] = {}
    for d in dirs:
        d = Path(d)
        ep_dir = d / "episodes" if (d / "episodes").is_dir() else d
        files = list_episodes(ep_dir)
        if not files:
            raise DataError(f"{ep_dir}: no episodes; pass a `dexfactory real collect` --out or a `dexfactory transfer` --out")
        try:
            b = read_sidecar(ep_dir)
        except DataError as exc:
            raise DataError(f"{ep_dir}: missing normalisation (normalization.json): {exc}; re-record the "
                            f"directory or write the sidecar with dexfactory.data.episodes.write_sidecar") from None
        bounds.append((ep_dir, b))
        qa = _qa_accepted(ep_dir) or _qa_accepted_trials(d)
        for p in files:
            digest = _episode_digest(p)
            eid = p.stem
            if eid in by_id:
                if by_id[eid][1] == digest:
                    dup += 1
                    continue
                raise DataError(f"episode id {eid!r} is in both {by_id[eid][0]} and {p} with different data; "
                                f"episode ids must be unique across --real directories (rename one session's episodes)")
            by_id[eid] = (str(p), digest)
            meta = _metadata(p)
            if qa is not None and not qa.get(eid, False):
                continue                       # QA-rejected: never in a training set
            g = int(meta["grasp_type"])
            if types and g not in types:
                continue
            rows.append({"sample_id": f"real-{eid}", "source": "real", "kind": "episode", "grasp_type": g,
                         "object_id": str(meta.get("object_id")), "object_category": str(meta.get("object_category", "?")),
                         "success": bool(meta.get("success")), "path": str(p), "row": -1, "episode_id": eid,
                         "provenance": json.dumps({k: meta.get(k) for k in ("session", "operator_id", "robot", "reality",
                                                                            "trial_id", "sim_source", "block")})})
    return rows, bounds, dup


def _qa_accepted(directory: Path) -> dict | None:
    p = directory / "qa_report.json"
    if not p.exists():
        return None
    return {r["episode_id"]: bool(r["accepted"]) for r in json.loads(p.read_text())["episodes"]}


def _qa_accepted_trials(directory: Path) -> dict | None:
    """QA verdicts a transfer directory's trials recorded for their episodes."""
    p = directory / "trials.jsonl"
    if not p.exists():
        return None
    rows = [json.loads(line) for line in p.read_text().splitlines() if line.strip()]
    return {Path(r["episode"]).stem: bool(r.get("qa_accepted")) for r in rows if r.get("episode")}


def _metadata(path: Path) -> dict:
    import h5py  # noqa: PLC0415

    with h5py.File(path, "r") as f:
        return json.loads(f["metadata"][()])


def _episode_digest(path: Path) -> str:
    import h5py  # noqa: PLC0415

    with h5py.File(path, "r") as f:
        h = hashlib.sha1(f["observations/joint_positions"][()].tobytes())
        h.update(f["actions"][()].tobytes())
    return h.hexdigest()


def build_hybrid(sim: list, real: list, recipe: Recipe, out: str | Path, *, gaps: dict[int, float] | None = None,
                 recipe_path: str = "recipe") -> dict:
    """Build the hybrid manifest in ``out`` (written to temp names, renamed when complete).

    Args:
      sim: synthesis job directories.
      real: episode directories (``dexfactory real collect`` or ``dexfactory transfer`` outputs).
      recipe: the recipe.
      out: output directory.
      gaps: per-type gap (Feix id -> sim - real) that sets the real weights; ``None`` = base weight.
      recipe_path: how errors name the recipe.

    Returns:
      The manifest (also ``out/hybrid.json``).
    """
    from dexfactory.data.episodes import NormBounds, write_sidecar  # noqa: PLC0415
    from dexfactory.data.splits import stratified_split  # noqa: PLC0415
    from dexfactory.scene.hands import load_hand  # noqa: PLC0415
    from dexfactory.taxonomy import grasp_type  # noqa: PLC0415

    types = recipe_types(recipe, recipe_path)
    check_sim_inputs(sim)
    sim_rows, sim_hands, sim_dup = _sim_rows(sim, types, recipe)
    real_rows, real_bounds, real_dup = _real_rows(real, types)
    hands = sim_hands | {b.hand for _, b in real_bounds}
    if len(hands) != 1:
        where = ", ".join([f"{j}: {sorted(_hands_of(j))}" for j in sim] + [f"{d}: {b.hand}" for d, b in real_bounds])
        raise DataError(f"inputs are for different hands ({where}); a hybrid dataset holds one hand")
    hand = load_hand(hands.pop())
    bounds = NormBounds.from_hand(hand)
    for d, b in real_bounds:
        if tuple(b.joint_names) != tuple(hand.joint_names):
            raise DataError(f"{d}/normalization.json: joint order {list(b.joint_names)} differs from hand "
                            f"{hand.name!r}'s {list(hand.joint_names)}; re-record with the hand's joint order")
        if not (np.allclose(b.lower, bounds.lower) and np.allclose(b.upper, bounds.upper)):
            raise DataError(f"{d}/normalization.json: bounds differ from hand {hand.name!r}'s normalisation bounds; "
                            f"episodes of one hybrid must share one normalisation")
    rows = sim_rows + real_rows
    if not rows:
        raise DataError("no samples: the inputs hold no grasps or accepted episodes of the recipe's types")
    n_by = Counter((r["grasp_type"], r["source"]) for r in rows)
    n_type = Counter(r["grasp_type"] for r in rows)
    total = len(rows)
    weights = {}
    for g in sorted(n_type):
        w_real = real_weight(recipe, g, (gaps or {}).get(g))
        has_sim, has_real = n_by[(g, "sim")] > 0, n_by[(g, "real")] > 0
        share_real = w_real if has_sim and has_real else (1.0 if has_real else 0.0)
        weights[g] = {"grasp_name": grasp_type(g).name, "type_share": n_type[g] / total, "real": share_real,
                      "sim": 1.0 - share_real, "recipe_real": w_real, "gap": (gaps or {}).get(g),
                      "n_sim": n_by[(g, "sim")], "n_real": n_by[(g, "real")]}
    names = ("train", "val", "test")
    total_t = sum(recipe.split_targets[n] for n in names)
    # stratified by (type, category, source, operator): every split sees each stratum (data/splits.py)
    keys = [(r["grasp_type"], r["object_category"], r["source"], json.loads(r["provenance"]).get("operator_id"))
            for r in rows]
    splits = stratified_split(keys, [recipe.split_targets[n] / total_t for n in names], seed=recipe.seed, names=names)
    for r, split in zip(rows, splits):
        w = weights[r["grasp_type"]]
        part = w["real"] if r["source"] == "real" else w["sim"]
        r["weight"] = w["type_share"] * part / n_by[(r["grasp_type"], r["source"])]
        r["split"] = str(split)
        r["vision_proprio"] = recipe.vision_proprio == "sim+real" or recipe.vision_proprio == r["source"]
        r["tactile"] = "real" if r["source"] == "real" else recipe.tactile
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    write_sidecar(out, bounds)
    _write_rows(rows, out / SAMPLES)
    comp = defaultdict(dict)
    for (g, src), n in sorted(n_by.items()):
        comp[grasp_type(g).name][src] = n
    manifest = {"format": "dexfactory-hybrid", "format_version": 1, "recipe": recipe.model_dump(),
                "hand": hand.name, "joint_names": list(hand.joint_names), "normalization": "normalization.json",
                "inputs": {"sim": [str(Path(s).resolve()) for s in sim], "real": [str(Path(r).resolve()) for r in real]},
                "samples": SAMPLES, "n_samples": total, "duplicates_dropped": {"sim": sim_dup, "real": real_dup},
                "weights": {str(g): w for g, w in weights.items()}, "composition": dict(comp),
                "splits": dict(Counter(r["split"] for r in rows)),
                "modality": {"sim_tactile": recipe.tactile, "vision_proprio": recipe.vision_proprio}}
    tmp = out / (MANIFEST + ".partial")
    tmp.write_text(json.dumps(manifest, indent=1))
    os.replace(tmp, out / MANIFEST)
    return manifest


def _hands_of(job) -> set:
    from dexfactory.data import open_grasps  # noqa: PLC0415

    return set(map(str, open_grasps(job, columns=["hand", "grasp_type"])["hand"]))


def _write_rows(rows, path: Path) -> None:
    import pyarrow as pa  # noqa: PLC0415
    import pyarrow.parquet as pq  # noqa: PLC0415

    tmp = path.with_name(path.name + ".partial")
    pq.write_table(pa.Table.from_pylist(rows), tmp)
    os.replace(tmp, path)


@dataclass
class HybridSampler:
    """Draws samples of a hybrid manifest with its per-sample weights (renormalised within a split)."""

    directory: Path
    rows: list[dict]
    manifest: dict

    @classmethod
    def open(cls, directory: str | Path) -> "HybridSampler":
        import pyarrow.parquet as pq  # noqa: PLC0415

        directory = Path(directory)
        p = directory / MANIFEST
        if not p.exists():
            raise DataError(f"{p}: no hybrid manifest; build one with `dexfactory mix`")
        manifest = json.loads(p.read_text())
        return cls(directory, pq.read_table(directory / manifest["samples"]).to_pylist(), manifest)

    def sample(self, n: int, *, split: str | None = "train", seed: int | np.random.Generator = 0) -> list[dict]:
        """``n`` rows drawn with replacement ∝ weight (from ``split``; ``None`` = all rows).

        Args:
          n: draws.
          split: train | val | test | None.
          seed: seed or generator.

        Returns:
          The drawn sample rows (dicts with source, grasp_type, path, row, weight, tactile, ...).
        """
        rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
        pool = [r for r in self.rows if split is None or r["split"] == split]
        if not pool:
            raise DataError(f"{self.directory}: split {split!r} has no samples")
        w = np.array([r["weight"] for r in pool], float)
        idx = rng.choice(len(pool), size=n, p=w / w.sum())
        return [pool[i] for i in idx]

    def load(self, row: dict) -> dict:
        """Arrays of one sample, joints normalised with the manifest's sidecar; tactile None where masked.

        A sim grasp is the three-waypoint trajectory pregrasp -> grasp -> squeeze; a real sample is its episode.
        """
        from dexfactory.data import open_grasps  # noqa: PLC0415
        from dexfactory.data.episodes import read_episode, read_sidecar  # noqa: PLC0415

        bounds = read_sidecar(self.directory)
        if row["source"] == "sim":
            t = open_grasps(row["path"]).select(np.array([row["row"]]))
            q = np.concatenate([t["pregrasp_q"], t["grasp_q"], t["squeeze_q"]])
            tactile = t["tactile_depth"][0] if row["tactile"] == "proxy" and "tactile_depth" in t else None
            return {"joint_positions": bounds.normalize(q), "actions": bounds.normalize(np.roll(q, -1, axis=0)),
                    "tactile": tactile, "grasp_type": row["grasp_type"], "source": "sim"}
        ep = read_episode(row["path"], images=False)
        return {"joint_positions": ep.joint_positions, "actions": ep.actions, "tactile": ep.tactile or None,
                "grasp_type": row["grasp_type"], "source": "real"}
