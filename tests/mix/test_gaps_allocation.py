"""Gaps, intervals, allocation and sampling weights on synthetic trials of known gaps (no physics)."""

from __future__ import annotations

import numpy as np
import pytest

from dexfactory.errors import ConfigError
from dexfactory.mix.allocate import allocate, proportional, write_sessions
from dexfactory.mix.config import AllocationConfig, GapPolicy
from dexfactory.mix.gaps import ALL, compute_gaps, gap_interval, wilson


def trials(hand, gtype, category, n, p_sim, p_real, seed):
    """n replay trials with exactly round(n p) sim and real successes (known rates)."""
    rng = np.random.default_rng(seed)
    sim = np.zeros(n, bool)
    sim[: round(n * p_sim)] = True
    real = np.zeros(n, bool)
    real[: round(n * p_real)] = True
    rng.shuffle(sim), rng.shuffle(real)
    return [{"trial_id": f"{gtype}-{category}-{i}", "kind": "replay", "hand": hand, "grasp_type": gtype,
             "object_category": category, "sim_success": bool(s), "sim_soft": float(s), "real_success": bool(r)}
            for i, (s, r) in enumerate(zip(sim, real))]


def test_wilson_matches_the_closed_form():
    for k, n in ((0, 10), (3, 10), (10, 10), (37, 120)):
        z = 1.959963984540054
        p = k / n
        centre = (p + z * z / (2 * n)) / (1 + z * z / n)
        half = z / (1 + z * z / n) * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
        lo, hi = wilson(k, n)
        assert lo == pytest.approx(centre - half, abs=1e-9) and hi == pytest.approx(centre + half, abs=1e-9)


def test_gap_interval_covers_the_true_gap_at_its_level():
    # coverage of Newcombe's interval over many binomial draws with a known gap of 0.3
    rng = np.random.default_rng(0)
    n, p1, p2 = 40, 0.9, 0.6
    hits = 0
    for _ in range(400):
        k1, k2 = rng.binomial(n, p1), rng.binomial(n, p2)
        _, lo, hi = gap_interval(k1, n, k2, n)
        hits += lo <= p1 - p2 <= hi
    assert hits / 400 > 0.92


def test_gaps_per_type_and_category_with_flags_and_the_seed_rule():
    rows = (trials("allegro", 1, "can", 40, 0.95, 0.95, 0)          # power: no gap
            + trials("allegro", 33, "small", 30, 0.9, 0.2, 1)        # precision: large gap -> priority
            + trials("allegro", 33, "pen", 30, 0.9, 0.3, 2)
            + trials("allegro", 14, "ball", 4, 1.0, 0.0, 3))         # too few trials: flagged, no gap
    gaps = {(r.grasp_type, r.category): r for r in compute_gaps(rows, GapPolicy())}
    power, prec, few = gaps[(1, ALL)], gaps[(33, ALL)], gaps[(14, ALL)]
    assert power.gap == pytest.approx(0.0) and power.gap_lo < 0 < power.gap_hi and not power.priority
    assert prec.gap == pytest.approx(0.9 - 0.25) and prec.gap_lo > 0 and prec.significant and prec.priority
    assert prec.n_real == 60 and gaps[(33, "small")].gap == pytest.approx(0.7)
    assert few.flag == "too_few_trials" and few.gap is None and not few.priority
    # the rule is configurable: a stricter real threshold drops the priority
    strict = {(r.grasp_type, r.category): r for r in compute_gaps(rows, GapPolicy(real_below=0.2))}
    assert not strict[(33, ALL)].priority


def test_allocation_is_proportional_to_gap_times_uncertainty_with_floor_and_cap():
    rows = (trials("allegro", 1, "can", 40, 0.95, 0.95, 0) + trials("allegro", 33, "small", 40, 0.9, 0.2, 1)
            + trials("allegro", 26, "pen", 40, 0.9, 0.6, 2) + trials("allegro", 14, "ball", 4, 1.0, 0.0, 3))
    gaps = compute_gaps(rows, GapPolicy())
    cfg = AllocationConfig(budget=200, floor=5, cap=1000)
    cells = {c.grasp_type: c for c in allocate(gaps, cfg)}
    assert sum(c.demos for c in cells.values()) == 200
    assert cells[1].demos == 5 and cells[14].demos == 5          # no gap / unmeasured: floor only
    ratio = (cells[33].demos - 5) / (cells[26].demos - 5)
    assert ratio == pytest.approx(cells[33].score / cells[26].score, rel=0.03)
    capped = {c.grasp_type: c for c in allocate(gaps, AllocationConfig(budget=200, floor=5, cap=60))}
    assert capped[33].demos == 60 and capped[26].demos == 60      # the cap binds; the rest stays unallocated
    with pytest.raises(ConfigError, match="floor"):
        allocate(gaps, AllocationConfig(budget=10, floor=5))


def test_proportional_water_fills_around_caps():
    got = proportional(np.array([8.0, 1.0, 1.0]), 100, np.array([50, 100, 100]))
    assert got.tolist() == [50, 25, 25]


def test_sessions_of_one_allocation_have_distinct_episode_ids(tmp_path):
    """Six types with a gap make two sessions (at most five types each); mixing both is allowed."""
    from dexfactory.real.sessions import SessionPlan

    rows = [t for i, g in enumerate((6, 9, 20, 24, 4, 27)) for t in trials("allegro", g, "pen", 10, 1.0, 0.3, i)]
    cells = allocate(compute_gaps(rows, GapPolicy()), AllocationConfig(budget=18))
    paths = [p for p in write_sessions(cells, tmp_path, AllocationConfig(budget=18)) if p.suffix == ".json"]
    plans = [SessionPlan.load(p) for p in paths]
    assert len(plans) == 2
    ids = [d.episode_id for p in plans for d in p.demos]
    assert len(ids) == len(set(ids))
    assert sum(not d.practice for p in plans for d in p.demos) == 18
