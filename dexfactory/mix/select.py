"""Grasp selection with and without real trials (closing the loop before a learned generator exists).

``sim`` policy: rank a type's validated grasps by what sim knows, the soft success over the
randomised replicas (ties broken at random). ``hybrid`` policy: the same grasps ranked by a
k-nearest-neighbour estimate of real success from the real-side trials of the hybrid (each
trial episode names the sim grasp it replayed), over standardised grasp features (the hand's
pose on the object, object scale; same type and object category only), shrunk towards the type's
real rate where few neighbours are close. Selecting with either and replaying the picks on
the station measures how much of a type's gap the real data closes.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from dexfactory.errors import DataError


def grasp_features(table, rows: np.ndarray) -> np.ndarray:
    """Per-grasp features: the hand's pose on the object (root position, rotation matrix) and the
    object scale. Under gravity a grasp fails along the directions its fingers do not wrap, so the
    pose is what tells a type's grasps apart; its joint targets are near-identical within a type
    and only added noise dimensions to the neighbour search."""
    import mujoco  # noqa: PLC0415

    axes = np.zeros((len(rows), 9))
    for j, q in enumerate(np.asarray(table["root_quat"][rows], float)):
        m = np.zeros(9)
        mujoco.mju_quat2Mat(m, q / np.linalg.norm(q))
        axes[j] = m
    return np.concatenate([table["root_pos"][rows], axes, table["object_scale"][rows, None]], axis=1).astype(float)


def trial_features(trials: list[dict]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Features, type, category and real outcome of every trial that names the sim grasp it replayed."""
    from dexfactory.data import open_grasps  # noqa: PLC0415

    by_job: dict[str, list] = {}
    for t in trials:
        src = t.get("source") or t.get("sim_source")
        if src and t.get("real_success") is not None and "#" in src:
            path, _, row = src.rpartition("#")
            by_job.setdefault(path, []).append((int(row), bool(t["real_success"])))
    feats, types, cats, ok = [], [], [], []
    for path, pairs in by_job.items():
        table = open_grasps(path)
        rows = np.array([r for r, _ in pairs])
        feats.append(grasp_features(table, rows))
        types.append(table["grasp_type"][rows]), cats.append(np.asarray(table["object_category"][rows]).astype(str))
        ok.append(np.array([o for _, o in pairs]))
    if not feats:
        return np.zeros((0, 0)), np.zeros(0, int), np.zeros(0, str), np.zeros(0, bool)
    return np.concatenate(feats), np.concatenate(types), np.concatenate(cats), np.concatenate(ok)


def rank(job: str | Path, candidates: np.ndarray, policy: str, trials: list[dict] | None = None, *,
         k: int = 3, prior_weight: float = 2.0, seed: int = 0) -> np.ndarray:
    """Scores of ``candidates`` (row indices of ``job``) under a policy; higher = pick first.

    Args:
      job: the synthesis job (read with ``open_grasps``).
      candidates: row indices to score.
      policy: ``sim`` (soft success) or ``hybrid`` (kNN estimate of real success from ``trials``).
      trials: real-side trial rows (``read_trials``) for ``hybrid``; they may come from other jobs
        (each names its job and row), so a policy learnt on one job ranks another's grasps.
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
    f_seen, t_seen, c_seen, ok = trial_features(trials or [])
    if len(ok) == 0:
        raise DataError("no real trials that name their sim grasp; run `dexfactory transfer` first")
    f_cand = grasp_features(table, candidates)
    both = np.concatenate([f_seen, f_cand])
    mu, sd = both.mean(0), both.std(0) + 1e-9
    f_seen, f_cand = (f_seen - mu) / sd, (f_cand - mu) / sd
    gtype, cat = table["grasp_type"], np.asarray(table["object_category"]).astype(str)
    scores = np.empty(len(candidates))
    for j, row in enumerate(candidates):
        same = t_seen == gtype[row]
        prior = ok[same].mean() if same.any() else ok.mean()
        near = same & (c_seen == cat[row])
        if not near.any():
            scores[j] = prior
            continue
        d = np.linalg.norm(f_seen[near] - f_cand[j], axis=1)
        nn = np.argsort(d)[:k]
        scores[j] = (ok[near][nn].sum() + prior_weight * prior) / (len(nn) + prior_weight)
    return scores + jitter
