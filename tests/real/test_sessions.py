"""Session plans from targets, operator qualification, coverage per (grasp type, category)."""

from __future__ import annotations

import pytest

from dexfactory.errors import ConfigError, DataError
from dexfactory.real.profiles import SplitTargets, load_qualification, load_session_template
from dexfactory.real.sessions import SessionPlan, coverage, make_plan, qualify, split_of


def test_plan_structure_from_the_template(tmp_path):
    tpl = load_session_template("precision_gap")
    plan = make_plan(tpl)
    assert 3 <= len(plan.grasp_types) <= 5 and 5 <= len(plan.objects) <= 10
    kinds = [b.kind for b in plan.blocks]
    assert kinds[:4] == ["warmup", "production", "break", "production"]
    prod = [b for b in plan.blocks if b.kind == "production"]
    assert all(b.end_min - b.start_min == 60 for b in prod) and sum(b.n_demos for b in prod) == 50   # 2 x 25/h
    brk = [b for b in plan.blocks if b.kind == "break"]
    assert all(b.end_min - b.start_min == 10 for b in brk)
    assert len(plan.production_demos) == 50
    assert all(d.practice for d in plan.demos if d.episode_id.startswith("practice"))
    # coverage-balanced: every (type, object) pair gets a demo before any gets a third
    pairs = {}
    for d in plan.production_demos:
        pairs[(d.grasp_type, d.object_id)] = pairs.get((d.grasp_type, d.object_id), 0) + 1
    assert len(pairs) == len(plan.grasp_types) * len(plan.objects) and max(pairs.values()) - min(pairs.values()) <= 1
    plan.save(tmp_path / "p.json")
    again = SessionPlan.load(tmp_path / "p.json")
    assert again.demos == plan.demos and again.blocks == plan.blocks


def test_operators_rotate_every_two_hours():
    tpl = load_session_template("precision_gap").model_copy(update={"blocks": 5})
    plan = make_plan(tpl)
    prod = [b for b in plan.blocks if b.kind == "production"]
    ops = [b.operator_id for b in prod]
    assert ops == ["op_a", "op_a", "op_b", "op_b", "op_a"]
    warmups = [b.operator_id for b in plan.blocks if b.kind == "warmup"]
    assert warmups == ["op_a", "op_b", "op_a"]          # each shift starts with practice


def test_plan_rejects_out_of_range_targets():
    tpl = load_session_template("precision_gap")
    with pytest.raises(ConfigError, match="3-5"):
        make_plan(tpl.model_copy(update={"grasp_types": ("tripod", "tip_pinch")}))
    with pytest.raises(ConfigError, match="5-10"):
        make_plan(tpl.model_copy(update={"n_objects": 3}))


def test_qualification_needs_more_than_85_percent():
    test = load_qualification()
    assert test.n_objects == 10 and test.pass_rate == 0.85
    assert qualify("a", [True] * 9 + [False]).qualified            # 90 %
    assert not qualify("b", [True] * 8 + [False] * 2).qualified    # 80 %
    with pytest.raises(DataError):
        qualify("c", [True] * 5)


def test_coverage_counts_and_splits():
    recs = [{"episode_id": f"ep-{i:05d}", "grasp_type": 14, "grasp_name": "Tripod", "object_category": "mug",
             "accepted": i % 4 != 0} for i in range(140)]
    recs.append({"episode_id": "x", "grasp_type": 24, "grasp_name": "Tip Pinch", "object_category": "pen",
                 "accepted": True})
    cells = coverage(recs, SplitTargets())
    tripod = next(c for c in cells if c.grasp_type == 14)
    assert tripod.recorded == 140 and tripod.accepted == 105
    assert tripod.train + tripod.val + tripod.test == 105
    assert 60 <= tripod.train <= 90 and tripod.val >= 5 and tripod.test >= 5          # ~50/10/10 proportions
    assert tripod.remaining({"train": 50, "val": 10, "test": 10})["train"] == 0
    assert split_of("ep-00001", {"train": 50, "val": 10, "test": 10}) == split_of("ep-00001", SplitTargets())


def test_qualification_run_on_the_stand_in(tmp_path):
    from dexfactory.real.collect import run_qualification
    from dexfactory.real.teleop import EpisodeScript, ScriptedOperator

    short = EpisodeScript(approach=0.2, pregrasp=0.1, grasp=0.4, hold=0.2, lift=0.6, lift_height=0.08)
    q = run_qualification(ScriptedOperator("op_q", script=short, squeeze=1.2), tmp_path)
    assert q.trials == 10 and 0 <= q.successes <= 10
    assert q.qualified == (q.successes / 10 > 0.85)
    assert len(list(tmp_path.glob("qual-op_q-*.h5"))) == 10


def test_a_short_allegro_session_passes_qa(tmp_path):
    """The stand-in's Allegro sessions failed QA on the retargeting residual every time (the
    operator's closed grasps were out of the Allegro's reach); calibrated, they follow within 5 mm."""
    import json

    from dexfactory.real.collect import run_session
    from dexfactory.real.sessions import Block, DemoSpec, SessionPlan

    demos = [DemoSpec(f"ep-{i:05d}", 20, "Writing Tripod", "marker", "pen", "op_a", 0) for i in range(2)]
    plan = SessionPlan("allegro-short", "allegro", [(20, "Writing Tripod")], [("marker", "pen")], 25.0,
                       [Block("production", 0.0, 5.0, "op_a", len(demos))], demos)
    res = run_session(plan, tmp_path, hardware="sim_allegro", cameras=False, seed=0)
    report = json.loads((tmp_path / "qa_report.json").read_text())
    assert res.recorded == 2 and res.accepted >= 1, report["summary"]
    assert all(e["metrics"]["max_residual_mm"] < 5.0 for e in report["episodes"])
