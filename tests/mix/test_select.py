"""The hybrid selection policy on synthetic jobs and trials of known outcome."""

from __future__ import annotations

import numpy as np
import pytest

from dexfactory.data import write_shard
from dexfactory.data.shards import GRASP_COLUMNS
from dexfactory.errors import DataError
from dexfactory.mix.select import posterior, rank


def _job(tmp_path, x, soft, grasp_type=None, category=None):
    """A one-shard job of allegro grasps along a line in x (identity rotation, scale 1)."""
    n = len(x)
    cols = {"hand": np.array(["allegro"] * n), "object_id": np.array(["marker"] * n),
            "object_category": np.array(category if category is not None else ["pen"] * n),
            "object_scale": np.ones(n), "grasp_type": np.array(grasp_type if grasp_type is not None else [2] * n),
            "success": np.ones(n, bool), "soft_success": np.asarray(soft, float),
            "root_pos": np.stack([np.asarray(x, float), np.zeros(n), np.full(n, 0.1)], 1),
            "root_quat": np.tile([1.0, 0, 0, 0], (n, 1))}
    for c, (dtype, nd) in GRASP_COLUMNS.items():
        if c not in cols:
            cols[c] = np.array(["x"] * n) if dtype == "str" else np.zeros((n,) + (1,) * nd, dtype)
    path = tmp_path / "job" / "grasps-00000.h5"
    path.parent.mkdir(parents=True, exist_ok=True)
    write_shard(path, cols)
    return path


def _trials(job, rows, outcomes):
    return [{"source": f"{job}#{int(r)}", "real_success": bool(o)} for r, o in zip(rows, outcomes)]


def test_no_trials_ranks_as_sim(tmp_path):
    rng = np.random.default_rng(0)
    soft = rng.choice([0.0, 0.5, 1.0], 30)
    job = _job(tmp_path, rng.uniform(-1, 1, 30), soft)
    rows = np.arange(30)
    sim = rank(job, rows, "sim", seed=3)
    for trials in (None, [], [{"source": f"{job}#0", "real_success": None}]):
        assert np.array_equal(rank(job, rows, "hybrid", trials, seed=3), sim)
    assert np.allclose(posterior(soft, np.zeros((30, 2)), np.zeros((0, 2)), np.zeros(0)), soft)


def test_a_region_where_real_trials_fail_is_ranked_down(tmp_path):
    # 40 grasps on x in [-1, 1], all sim soft success 1; the real station drops every grasp at x > 0
    x = np.linspace(-1, 1, 40)
    job = _job(tmp_path, x, np.ones(40))
    seen = np.r_[np.arange(0, 40, 4), 39]                # trials span the whole line
    trials = _trials(job, seen, x[seen] < 0)
    cand = np.setdiff1d(np.arange(40), seen)
    score = rank(job, cand, "hybrid", trials)
    bad, good = x[cand] > 0.2, x[cand] < -0.2
    assert score[bad].max() < score[good].min()
    assert np.all(score[good] > 0.99) and np.all(score[bad] < 0.95)      # soft 1 with real fails nearby
    picks = cand[np.argsort(-score)[:len(cand) // 2]]
    assert np.all(x[picks] < 0.05)                      # the top half comes from the region that held
    # a stronger sim prior pulls the scores back towards the soft success (1) but keeps the order
    strong = rank(job, cand, "hybrid", trials, prior_strength=50.0)
    assert np.all(strong[bad] > score[bad]) and strong[bad].max() < strong[good].min()


def test_trials_of_another_type_or_category_do_not_move_a_grasp(tmp_path):
    x = np.linspace(-1, 1, 20)
    gtype = [2] * 10 + [6] * 10
    category = ["pen"] * 5 + ["box"] * 5 + ["plate"] * 10
    soft = np.r_[np.full(10, 0.5), np.ones(10)]
    job = _job(tmp_path, x, soft, gtype, category)
    trials = _trials(job, [0, 1, 2, 10, 11], [False] * 5)           # pen small diameter + plate fails
    score = rank(job, np.arange(20), "hybrid", trials)
    assert np.allclose(score[5:10], 0.5, atol=1e-5)                 # small diameter on a box: no trial
    assert np.all(score[3:5] < 0.5) and np.all(score[12:] < 1.0)


def test_bad_prior_strength_is_one_clear_error(tmp_path):
    job = _job(tmp_path, [0.0, 1.0], [1.0, 0.5])
    with pytest.raises(DataError, match="prior_strength=0.*> 0"):
        rank(job, np.arange(2), "hybrid", _trials(job, [0], [True]), prior_strength=0)


def test_cli_hybrid_selection_without_trials_is_one_clear_error(tmp_path):
    import subprocess
    import sys

    job = _job(tmp_path, [0.0, 1.0], [1.0, 0.5])
    r = subprocess.run([sys.executable, "-m", "dexfactory.cli", "transfer", "--grasps", str(job), "--out",
                        str(tmp_path / "t"), "--select", "hybrid"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 2 and "Traceback" not in r.stderr and "--trials" in r.stderr
    assert not (tmp_path / "t").exists()
