"""Grasp selection with and without real trials (closing the loop before a learned generator exists).

``sim`` policy: rank a type's validated grasps by what sim knows, the soft success over the
randomised replicas (ties broken at random). ``hybrid`` policy: the same grasps ranked by a
beta-binomial posterior of real success (:func:`posterior`) whose prior is each grasp's sim soft
success and whose likelihood is the real-side trials of the hybrid (each trial episode names the
sim grasp it replayed) of the same type and object category, each weighted by a Gaussian kernel
over standardised grasp features (the hand's pose on the object, object scale). With no trials
the hybrid ranks as sim; real evidence near a grasp moves it. Selecting with either and replaying
the picks on the station measures how much of a type's gap the real data closes.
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


def posterior(soft: np.ndarray, f_cand: np.ndarray, f_seen: np.ndarray, ok: np.ndarray, *,
              prior_strength: float = 2.0, bandwidth: float = 1.0) -> np.ndarray:
    """Beta-binomial posterior mean of real success per candidate, trials kernel-weighted by distance.

    For candidate ``j`` with sim soft success ``s_j`` and trials ``i`` (features ``x_i``, outcome
    ``y_i`` in {0, 1}) of the same type and category::

        w_ij = exp(-|x_i - f_j|^2 / (2 h^2)),   h = bandwidth * median_j min_i |x_i - f_j|
        p_j  = (prior_strength * s_j + sum_i w_ij y_i) / (prior_strength + sum_i w_ij)

    (the median over candidates that are not themselves among the trials), i.e. a Beta(prior_strength * s_j, prior_strength * (1 - s_j)) prior from sim, updated with
    each trial counted as ``w_ij`` of a real trial. With no trials ``p_j = s_j`` (the sim policy);
    trials near a candidate move it towards their real rate, far ones (``w -> 0``) leave it alone.

    Args:
      soft: (m,) the candidates' sim soft success, the prior mean.
      f_cand: (m, d) candidate features (standardised, as :func:`grasp_features` + scaling).
      f_seen: (n, d) the trials' features (same scaling); n may be 0.
      ok: (n,) the trials' real outcomes.
      prior_strength: pseudo-trials the sim prior counts as (> 0); large values keep the sim ranking.
      bandwidth: kernel width as a multiple of the median candidate-to-nearest-trial distance (> 0).

    Returns:
      (m,) posterior means in [0, 1].
    """
    soft = np.asarray(soft, float)
    if prior_strength <= 0 or bandwidth <= 0:
        raise DataError(f"selection prior_strength={prior_strength}, bandwidth={bandwidth}: both must be > 0")
    if len(ok) == 0 or len(soft) == 0:
        return soft.copy()
    d2 = ((f_cand[:, None, :] - f_seen[None, :, :]) ** 2).sum(-1)
    nearest = np.sqrt(d2.min(1))
    nearest = nearest[nearest > 1e-9]          # candidates that were replayed themselves set no width
    h = bandwidth * (float(np.median(nearest)) if len(nearest) else 1e-6)
    w = np.exp(-d2 / (2 * h * h))
    return (prior_strength * soft + w @ np.asarray(ok, float)) / (prior_strength + w.sum(1))


def rank(job: str | Path, candidates: np.ndarray, policy: str, trials: list[dict] | None = None, *,
         prior_strength: float = 2.0, bandwidth: float = 1.0, seed: int = 0) -> np.ndarray:
    """Scores of ``candidates`` (row indices of ``job``) under a policy; higher = pick first.

    Args:
      job: the synthesis job (read with ``open_grasps``).
      candidates: row indices to score.
      policy: ``sim`` (soft success) or ``hybrid`` (:func:`posterior`: sim soft success as the
        prior, ``trials`` of the same type and category as kernel-weighted evidence).
      trials: real-side trial rows (``read_trials``) for ``hybrid``; they may come from other jobs
        (each names its job and row), so a policy learnt on one job ranks another's grasps. None
        or no trial naming its sim grasp: the hybrid scores equal the sim scores.
      prior_strength: pseudo-trials the sim soft success counts as in the hybrid posterior.
      bandwidth: the hybrid's kernel width, a multiple of the median distance from a candidate to
        its nearest trial (per type and category, in standardised features).
      seed: tie-breaking noise (the same for both policies).

    Returns:
      (len(candidates),) scores.
    """
    from dexfactory.data import open_grasps  # noqa: PLC0415

    job = Path(job)
    table = open_grasps(job)
    rng = np.random.default_rng(seed)
    jitter = rng.uniform(0, 1e-6, len(candidates))
    soft = table["soft_success"] if "soft_success" in table else table["success"].astype(float)
    soft = np.asarray(soft, float)[candidates]
    if policy == "sim":
        return soft + jitter
    if policy != "hybrid":
        raise DataError(f"unknown selection policy {policy!r}; use sim or hybrid")
    f_seen, t_seen, c_seen, ok = trial_features(trials or [])
    if len(ok) == 0:
        return posterior(soft, np.zeros((len(candidates), 0)), np.zeros((0, 0)), ok,
                         prior_strength=prior_strength, bandwidth=bandwidth) + jitter
    f_cand = grasp_features(table, candidates)
    both = np.concatenate([f_seen, f_cand])
    mu, sd = both.mean(0), both.std(0) + 1e-9
    f_seen, f_cand = (f_seen - mu) / sd, (f_cand - mu) / sd
    gtype = np.asarray(table["grasp_type"])[candidates]
    cat = np.asarray(table["object_category"]).astype(str)[candidates]
    scores = soft.copy()
    for t, c in sorted(set(zip(gtype.tolist(), cat.tolist()))):
        here = (gtype == t) & (cat == c)
        near = (t_seen == t) & (c_seen == c)
        scores[here] = posterior(soft[here], f_cand[here], f_seen[near], ok[near],
                                 prior_strength=prior_strength, bandwidth=bandwidth)
    return scores + jitter
