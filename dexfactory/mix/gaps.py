"""Transfer gaps: sim vs real success per (hand, grasp type) and per (type, object category).

Success rates carry Wilson score intervals (``scipy.stats.binomtest(...).proportion_ci``). The
gap is sim − real; its interval is Newcombe's hybrid score interval for a difference of two
proportions (Newcombe 1998, method 10), built from the two Wilson intervals:
``[d - sqrt((p1 - l1)^2 + (u2 - p2)^2), d + sqrt((u1 - p1)^2 + (p2 - l2)^2)]``. It treats the two
samples as independent, which is conservative when sim and real are the same grasps. A row with
fewer trials than the policy's minimum is flagged ``too_few_trials`` and gets no gap.
"""

from __future__ import annotations

import math
from collections import defaultdict
from dataclasses import asdict, dataclass

from dexfactory.mix.config import GapPolicy

ALL = "*"          # the category of a per-type row (all categories pooled)


def wilson(k: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval of ``k`` successes in ``n`` trials (``(0, 1)`` when ``n == 0``).

    Args:
      k: successes.
      n: trials.
      confidence: two-sided level.

    Returns:
      (lower, upper).
    """
    if n == 0:
        return 0.0, 1.0
    from scipy.stats import binomtest  # noqa: PLC0415

    ci = binomtest(int(k), int(n)).proportion_ci(confidence_level=confidence, method="wilson")
    return float(ci.low), float(ci.high)


def gap_interval(k_sim: int, n_sim: int, k_real: int, n_real: int, confidence: float = 0.95) -> tuple[float, float, float]:
    """The gap sim − real and its Newcombe hybrid score interval.

    Args:
      k_sim, n_sim: sim successes and trials.
      k_real, n_real: real successes and trials.
      confidence: two-sided level.

    Returns:
      (gap, lower, upper).
    """
    p1, p2 = k_sim / n_sim, k_real / n_real
    l1, u1 = wilson(k_sim, n_sim, confidence)
    l2, u2 = wilson(k_real, n_real, confidence)
    d = p1 - p2
    return d, d - math.sqrt((p1 - l1) ** 2 + (u2 - p2) ** 2), d + math.sqrt((u1 - p1) ** 2 + (p2 - l2) ** 2)


@dataclass
class GapRow:
    hand: str
    grasp_type: int
    grasp_name: str
    category: str                     # ALL for the per-type row
    n_sim: int
    k_sim: float
    n_real: int
    k_real: int
    n_demo: int                       # of n_real, trials that were collected demonstrations
    sim_success: float | None
    sim_lo: float | None
    sim_hi: float | None
    real_success: float | None
    real_lo: float | None
    real_hi: float | None
    gap: float | None
    gap_lo: float | None
    gap_hi: float | None
    flag: str                         # ok | too_few_trials
    priority: bool                    # the policy's rule holds (sim > sim_above and real < real_below)
    significant: bool                 # the gap's interval excludes 0

    @property
    def uncertainty(self) -> float:
        """Width of the real-success interval (1 where nothing was measured)."""
        return 1.0 if self.real_lo is None else self.real_hi - self.real_lo

    def to_json(self) -> dict:
        return asdict(self)


def _row(hand, gtype, name, cat, sims, reals, n_demo, policy: GapPolicy) -> GapRow:
    n_sim, n_real = len(sims), len(reals)
    k_sim = float(sum(sims))
    k_real = int(sum(bool(r) for r in reals))
    conf = policy.confidence
    need = policy.min_trials if cat == ALL else policy.per_category_min_trials
    sim = k_sim / n_sim if n_sim else None
    real = k_real / n_real if n_real else None
    # a soft sim metric is a mean of replica fractions: its interval uses the rounded count
    s_lo, s_hi = wilson(round(k_sim), n_sim, conf) if n_sim else (None, None)
    r_lo, r_hi = wilson(k_real, n_real, conf) if n_real else (None, None)
    enough = n_sim >= need and n_real >= need
    gap = lo = hi = None
    if enough:
        gap, lo, hi = gap_interval(round(k_sim), n_sim, k_real, n_real, conf)
        gap = sim - real
    priority = bool(enough and sim > policy.sim_above and real < policy.real_below)
    return GapRow(hand, gtype, name, cat, n_sim, k_sim, n_real, k_real, n_demo, sim, s_lo, s_hi, real, r_lo, r_hi,
                  gap, lo, hi, "ok" if enough else "too_few_trials", priority,
                  bool(enough and (lo > 0 or hi < 0)))


def compute_gaps(trials: list[dict], policy: GapPolicy = GapPolicy()) -> list[GapRow]:
    """Gap rows per (hand, type) (category ``ALL``) and per (hand, type, category).

    Args:
      trials: trial rows (``dexfactory.mix.transfer``): ``hand``, ``grasp_type``, ``object_category``,
        ``real_success``, and for replays ``sim_success``/``sim_soft`` (demos have them empty).
      policy: thresholds, minimum counts and the sim metric.

    Returns:
      Rows sorted by hand, type, then category (the per-type row first).
    """
    from dexfactory.taxonomy import grasp_type  # noqa: PLC0415

    key_sim = "sim_success" if policy.sim_metric == "success" else "sim_soft"
    sims, reals, demos = defaultdict(list), defaultdict(list), defaultdict(int)
    cats = defaultdict(set)
    for t in trials:
        hand, g, cat = str(t.get("hand")), int(t["grasp_type"]), str(t.get("object_category") or "?")
        cats[(hand, g)].add(cat)
        for key in ((hand, g, ALL), (hand, g, cat)):
            if t.get(key_sim) is not None:
                sims[key].append(float(t[key_sim]))
            if t.get("real_success") is not None:
                reals[key].append(bool(t["real_success"]))
                demos[key] += t.get("kind") == "demo"
    rows = []
    for (hand, g), cs in sorted(cats.items()):
        name = grasp_type(g).name
        rows.append(_row(hand, g, name, ALL, sims[(hand, g, ALL)], reals[(hand, g, ALL)], demos[(hand, g, ALL)], policy))
        for c in sorted(cs):
            rows.append(_row(hand, g, name, c, sims[(hand, g, c)], reals[(hand, g, c)], demos[(hand, g, c)], policy))
    return rows
