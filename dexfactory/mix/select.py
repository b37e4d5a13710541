"""Grasp selection with and without real trials (closing the loop before a learned generator exists).

``sim`` policy: rank a type's validated grasps by what sim knows, the soft success over the
randomised replicas (ties broken at random). ``hybrid`` policy: the same grasps ranked by a
k-nearest-neighbour estimate of real success from the real-side trials of the hybrid (each
trial episode names the sim grasp it replayed), over standardised grasp features (joint
targets, squeeze depth, object scale; same object category only), shrunk towards the type's
real rate where few neighbours are close. Selecting with either and replaying the picks on
the station measures how much of a type's gap the real data closes.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from dexfactory.errors import DataError


def grasp_features(table, rows: np.ndarray) -> np.ndarray:
    """Per-grasp features: grasp and squeeze joint targets, squeeze depth per joint, object scale."""
    g, s = table["grasp_q"][rows], table["squeeze_q"][rows]
    return np.concatenate([g, s - g, table["object_scale"][rows, None]], axis=1).astype(float)


def _job_rows(trials: list[dict], job: Path) -> tuple[np.ndarray, np.ndarray]:
    """Rows of ``job`` that trials replayed and their real outcomes."""
    root = str(job.resolve())
    rows, ok = [], []
    for t in trials:
        src = t.get("source") or t.get("sim_source")
        if not src or t.get("real_success") is None:
            continue
        path, _, row = src.rpartition("#")
        if path == root:
            rows.append(int(row)), ok.append(bool(t["real_success"]))
    return np.asarray(rows, int), np.asarray(ok, bool)


def rank(job: str | Path, candidates: np.ndarray, policy: str, trials: list[dict] | None = None, *,
         k: int = 5, prior_weight: float = 2.0, seed: int = 0) -> np.ndarray:
    """Scores of ``candidates`` (row indices of ``job``) under a policy; higher = pick first.

    Args:
      job: the synthesis job (read with ``open_grasps``).
      candidates: row indices to score.
      policy: ``sim`` (soft success) or ``hybrid`` (kNN estimate of real success from ``trials``).
      trials: real-side trial rows (``read_trials``) for ``hybrid``.
      k: neighbours.
      prior_weight: pseudo-trials of the type's real rate mixed into each estimate.
      seed: tie-breaking noise.

    Returns:
      (len(candidates),) scores.
    """
    from dexfactory.data import open_grasps  # noqa: PLC0415

    job = Path(job)
    table = open_grasps(job)
    rng = np.random.default_rng(seed)
    jitter = rng.uniform(0, 1e-6, len(candidates))
    soft = table["soft_success"] if "soft_success" in table else table["success"].astype(float)
    if policy == "sim":
        return soft[candidates] + jitter
    if policy != "hybrid":
        raise DataError(f"unknown selection policy {policy!r}; use sim or hybrid")
    seen, ok = _job_rows(trials or [], job)
    if len(seen) == 0:
        raise DataError(f"no real trials of {job} to select with; run `dexfactory transfer --grasps {job}` first")
    feats = grasp_features(table, np.concatenate([seen, candidates]))
    mu, sd = feats.mean(0), feats.std(0) + 1e-9
    f_seen, f_cand = (feats[: len(seen)] - mu) / sd, (feats[len(seen):] - mu) / sd
    gtype, cat = table["grasp_type"], table["object_category"]
    scores = np.empty(len(candidates))
    for j, row in enumerate(candidates):
        same = (gtype[seen] == gtype[row])
        prior = ok[same].mean() if same.any() else ok.mean()
        near = same & (cat[seen] == cat[row])
        if not near.any():
            scores[j] = prior
            continue
        d = np.linalg.norm(f_seen[near] - f_cand[j], axis=1)
        nn = np.argsort(d)[:k]
        scores[j] = (ok[near][nn].sum() + prior_weight * prior) / (len(nn) + prior_weight)
    return scores + jitter
