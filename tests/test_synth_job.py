"""The synthesis job end to end on the cpu engine: a tiny job, resume after a real kill, labels re-validated."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from dexfactory.data import load_manifest, open_grasps
from dexfactory.errors import DataError
from dexfactory.resources import tree
from dexfactory.synth.config import load_config
from dexfactory.synth.pipeline import run_job
from dexfactory.synth.plan import plan_path

pytest.importorskip("dexfactory.synth.templates", reason="templates (synth A) not in the tree yet")

OBJECTS = ("tennis_ball", "soda_can", "juice_box")
TYPES = "1,3,11,14,24"  # large diameter, medium wrap, power sphere, tripod, tip pinch


def tiny_config(tmp: Path, **extra) -> Path:
    """A job config (YAML) small enough for a CPU test: 3 objects, a few types, one scale."""
    household = yaml.safe_load((tree("scenes") / "objects" / "household.yaml").read_text())
    household["objects"] = [o for o in household["objects"] if o["id"] in OBJECTS]
    household["name"] = "tiny"
    objects = tmp / "tiny_objects.yaml"
    objects.write_text(yaml.safe_dump(household))
    cfg = {
        "objects": str(objects), "types": TYPES, "n": 1_000_000, "replicas": 1, "max_rounds": 2,
        "candidates_per_round": 24, "align_seeds": 4, "max_chunk": 6,
        "refine": {"scale_range": [1.0, 1.0]}, "growth": {"per_type": 2},
        # Stage 1 loose (stage 2 applies the strict filters): enough candidates from few seeds;
        # one pass, no retry or resampling (the rest of the section is the quick start's).
        "align": {"max_contact_error": 0.005, "max_normal_error": 0.6, "max_penetration": 0.01, "max_qp_residual": 0.5,
                  "steps": 40, "loss_collider_points": 96, "retry_seeds": 0, "near_miss_seeds": 0, "resample_seeds": 0,
                  "resample_pairs": 0,
                  "keep_per_pair": 16},
    } | extra
    path = tmp / "job.yaml"
    path.write_text(yaml.safe_dump(cfg))
    return path


@pytest.fixture(scope="module")
def job(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("synth")
    cfg_path = tiny_config(tmp)
    out = tmp / "job"
    summary = run_job(load_config(cfg_path), out)
    return dict(tmp=tmp, cfg_path=cfg_path, out=out, summary=summary)


def _cli(cfg_path: Path, out: Path) -> list[str]:
    return [sys.executable, "-m", "dexfactory.synth.cli", "--config", str(cfg_path), "--out", str(out), "--quiet"]


def test_tiny_job_writes_shards_manifest_and_report(job):
    out = job["out"]
    manifest = load_manifest(out)
    assert manifest["complete"]
    assert manifest["total_rows"] > 0
    assert manifest["total_rows"] == sum(s["rows"] for s in manifest["shards"])
    grasps = open_grasps(out)
    assert len(grasps) == manifest["total_rows"]
    assert int(grasps["success"].sum()) == manifest["total_success"]
    assert set(grasps["grasp_type"]) <= {1, 3, 11, 14, 24}
    assert set(grasps["object_id"]) <= set(OBJECTS)
    n = len(grasps)
    assert grasps["grasp_q"].shape == (n, 16) and grasps["tactile_depth"].shape[:2] == (n, 3)
    assert grasps["tactile_contact"].dtype == bool
    assert (grasps["code_version"] != "").all() and (grasps["template_id"] != "").all()
    assert (grasps["qp_residual"] <= 1e-3).all() and (grasps["max_penetration"] <= 1e-3).all()
    assert ((grasps["soft_success"] >= 0) & (grasps["soft_success"] <= 1)).all()
    assert "friction" in grasps.params and grasps.params["friction"].shape == (n, 1)
    # Tactile: pads pressed in at the squeeze register contact on some grasps.
    assert grasps["tactile_contact"].any()
    report = (out / "report.md").read_text()
    assert "Per grasp type" in report and "Per-round acceptance" in report
    for png in ("acceptance_per_type.png", "per_round_acceptance.png", "throughput.png"):
        assert (out / png).stat().st_size > 1000
    # Rounds: both rounds ran, and round 1 was planned with grown templates when round 0 had successes.
    rounds = manifest["state"]["rounds"]
    assert set(rounds) == {"0", "1"}
    if any(s["success"] for s in manifest["shards"] if s["round"] == 0):
        assert rounds["1"]["grown_templates"] > 0
        # Type quota (every type under its share of n = 1,000,000): round 1 aligns only the
        # templates grown from round 0 (at most quota_growth_templates), not the base ones again.
        cfg = load_config(job["cfg_path"])
        assert rounds["1"]["aligned_templates"] == min(rounds["1"]["grown_templates"], cfg.quota_growth_templates)
    # The job names its inputs by path and content (validate JOB reads them from there).
    from dexfactory.scene.hands import hand_identity, load_hand

    inputs = manifest["state"]["inputs"]
    assert inputs["hand"] == hand_identity(load_hand("allegro"))
    assert inputs["objects"] == str((job["tmp"] / "tiny_objects.yaml").resolve())
    assert inputs["templates"]["dir"] == str((tree("scenes") / "templates" / "allegro").resolve())


def test_job_passes_its_integrity_check_with_no_duplicate_rows(job):
    from dexfactory.data.integrity import check_run

    result = check_run(job["out"])
    assert result.rows == job["summary"].total_rows > 0
    assert result.verified == result.shards > 0  # every shard's sha256 recorded and matching
    assert result.duplicates == 0 and result.ok, [str(p) for p in result.problems]


def test_stored_labels_agree_with_independent_revalidation(job):
    from dexfactory.scene.hands import load_hand
    from dexfactory.scene.objects import load_object_set
    from dexfactory.validate.disturbance import Grasps, disturbance_test

    grasps = open_grasps(job["out"])
    hand = load_hand("allegro")
    objects = {o.id: o for o in load_object_set(load_manifest(job["out"])["config"]["objects"])}
    rng = np.random.default_rng(0)
    sample = rng.choice(len(grasps), size=min(24, len(grasps)), replace=False)
    checked = 0
    for oid in sorted(set(grasps["object_id"][sample])):
        rows = sample[grasps["object_id"][sample] == oid]
        g = Grasps(root_pos=grasps["root_pos"][rows], root_quat=grasps["root_quat"][rows],
                   pregrasp_q=grasps["pregrasp_q"][rows], grasp_q=grasps["grasp_q"][rows],
                   squeeze_q=grasps["squeeze_q"][rows], object_scale=grasps["object_scale"][rows])
        fresh = disturbance_test(hand, objects[oid], g, engine="cpu", replicas=0, randomization="none")
        np.testing.assert_array_equal(fresh.success, grasps["success"][rows])
        # Poses are stored as float32, so trajectories match closely while the grasp holds
        # (a failing push is chaotic past the failure point; only its label must agree).
        held = grasps["disp"][rows] < 0.05
        np.testing.assert_allclose(fresh.disp[held], grasps["disp"][rows][held], atol=2e-3)
        checked += len(rows)
    assert checked == len(sample)


def test_validate_command_rechecks_a_jobs_stored_labels_per_type(job, tmp_path):
    # What a user runs on a GPU job's output: a stratified sample re-validated on the cpu
    # engine against the stored labels, summarised per grasp type.
    out = tmp_path / "recheck.json"
    r = subprocess.run([sys.executable, "-m", "dexfactory.cli", "validate", str(job["out"]), "--sample", "8", "--replicas", "0",
                        "--out", str(out)], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    assert "match their stored label" in r.stdout and "per grasp type" in r.stdout
    data = json.loads(out.read_text())
    stored = open_grasps(job["out"])
    assert len(data["results"]) == min(8, len(stored))
    assert all(d["success"] == d["expected_success"] for d in data["results"])
    # The sample spreads over the types present: each type gets a share before any gets two.
    per_type = {int(k.split()[1]): v["checked"] for k, v in data["per_type"].items()}
    types, counts = np.unique(stored["grasp_type"], return_counts=True)
    assert len(types) <= 8 and set(per_type) == set(types.tolist())
    for t, c in zip(types.tolist(), counts.tolist()):
        assert per_type[t] >= min(c, 8 // len(types))
    assert sum(per_type.values()) == len(data["results"])
    # A YAML-only option on a YAML list is a clear error.
    bad = subprocess.run([sys.executable, "-m", "dexfactory.cli", "validate", "examples", "--sample", "3"],
                         capture_output=True, text=True, timeout=600)
    assert bad.returncode == 2 and "select stored grasps" in bad.stderr
    # One line however long the path: a long checkout path once split the message mid-phrase.
    assert len(bad.stderr.strip().splitlines()) == 1


def test_restart_with_other_config_is_a_data_error(job):
    cfg = load_config(job["cfg_path"], seed=99)
    with pytest.raises(DataError, match="different config.*seed"):
        run_job(cfg, job["out"])


def _start_until_shards(cfg_path: Path, out: Path, env: dict, shards: int) -> subprocess.Popen:
    """The CLI job started into ``out``, returned once its manifest lists ``shards`` shards."""
    proc = subprocess.Popen(_cli(cfg_path, out), env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    deadline = time.time() + 300
    while time.time() < deadline and proc.poll() is None:
        try:
            if len(json.loads((out / "manifest.json").read_text())["shards"]) >= shards:
                break
        except (FileNotFoundError, json.JSONDecodeError):
            pass
        time.sleep(0.05)
    assert proc.poll() is None, "the job finished before it could be stopped: " + proc.stdout.read().decode()[-2000:]
    return proc


def test_killed_job_resumes_without_loss_or_duplicates(job):
    if len(load_manifest(job["out"])["shards"]) < 3:
        pytest.skip("stage 1 gave the tiny job fewer than 3 chunks: nothing to kill in between")
    out = job["tmp"] / "killed"
    env = dict(os.environ, PYTHONHASHSEED="0")
    proc = _start_until_shards(job["cfg_path"], out, env, 2)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    partial = load_manifest(out)
    assert not partial["complete"] and 0 < len(partial["shards"]) < len(load_manifest(job["out"])["shards"])
    assert plan_path(out, 0).exists()  # the restart reads round 0's plan instead of aligning again

    done = subprocess.run(_cli(job["cfg_path"], out), env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    resumed, reference = load_manifest(out), load_manifest(job["out"])
    assert resumed["complete"]
    assert [(s["round"], s["chunk"], s["rows"]) for s in resumed["shards"]] == \
        [(s["round"], s["chunk"], s["rows"]) for s in reference["shards"]]
    a, b = open_grasps(out), open_grasps(job["out"])
    key = lambda g: np.lexsort((g["grasp_q"][:, 0], g["template_id"], g["object_id"]))  # noqa: E731
    ia, ib = key(a), key(b)
    assert a["template_id"][ia].tolist() == b["template_id"][ib].tolist()
    np.testing.assert_allclose(a["grasp_q"][ia], b["grasp_q"][ib], atol=1e-6)
    np.testing.assert_array_equal(a["success"][ia], b["success"][ib])
    assert sorted(p.name for p in out.glob("grasps-*")) == sorted(s["file"] for s in resumed["shards"] if s["file"])


def test_ctrl_c_stops_the_job_after_the_chunk_in_flight(job):
    if len(load_manifest(job["out"])["shards"]) < 3:
        pytest.skip("stage 1 gave the tiny job fewer than 3 chunks: nothing to stop in between")
    out = job["tmp"] / "interrupted"
    proc = _start_until_shards(job["cfg_path"], out, dict(os.environ, PYTHONHASHSEED="0"), 1)
    os.kill(proc.pid, signal.SIGINT)
    text = proc.communicate(timeout=300)[0].decode()
    assert proc.returncode == 130, text[-2000:]
    assert "run the same command again to resume" in text
    partial = load_manifest(out)
    assert not partial["complete"] and 0 < len(partial["shards"]) < len(load_manifest(job["out"])["shards"])
    assert sorted(p.name for p in out.glob("grasps-*")) == sorted(s["file"] for s in partial["shards"] if s["file"])
    assert not list(out.glob(".*tmp*")) and (out / "report.md").exists()


def test_growth_turns_validated_grasps_into_next_generation_templates():
    from dexfactory.scene.hands import load_hand
    from dexfactory.synth.config import GrowthConfig
    from dexfactory.synth.growth import grow
    from dexfactory.synth.templates import check_template, load_templates, template_id

    hand = load_hand("allegro")
    parent = load_templates(hand, "24")[0]
    pid = template_id(parent)
    n = 4
    bodies = np.full((n, 3), "", dtype=object)
    bodies[:, 0], bodies[:, 1] = "ff_distal", "th_distal"
    pts, nrm = parent.contact_arrays()
    pos = np.zeros((n, 3, 3))
    pos[:, :2] = pts[:2]
    normal = np.zeros((n, 3, 3))
    normal[:, :2] = nrm[:2]
    rows = {
        "grasp_type": np.full(n, 24), "object_id": np.array(["a", "a", "b", "c"]),
        "success": np.array([True, True, True, False]), "soft_success": np.array([0.5, 1.0, 1.0, 0.0]),
        "q1": np.zeros(n), "template_id": np.array([pid] * n),
        "grasp_q": np.tile(np.asarray(parent.q), (n, 1)) + 0.002 * np.arange(1, n + 1)[:, None],
        "contact_body": bodies.astype(str),
        "contact_pos": pos, "contact_normal": normal,
    }
    grown = grow(hand, [parent], rows, round_index=0, config=GrowthConfig(per_type=2, max_generation=2))
    assert len(grown) == 2
    # One template per object first (a, b), best soft success first; the failure on "c" never grows.
    assert {g.source.rsplit(" ", 1)[-1] for g in grown} == {"a", "b"}
    for g in grown:
        assert g.feix_id == 24 and g.generation == parent.generation + 1
        assert g.required_groups == parent.required_groups
        assert [c.body for c in g.contacts] == ["ff_distal", "th_distal"]
        check_template(g, hand, "grown")  # a valid template for the loader's checks
    row = {"a": 1, "b": 2}  # a's best soft success is row 1, b's only success row 2
    for g in grown:
        np.testing.assert_allclose(g.q, rows["grasp_q"][row[g.source.rsplit(" ", 1)[-1]]])
    # Two grasps with the same joints and contacts (a symmetric object's two placements) grow
    # one template: a second copy would be aligned to the same candidates and stored twice.
    same = dict(rows, grasp_q=np.tile(np.asarray(parent.q), (n, 1)) + 0.01)
    twins = grow(hand, [parent], same, round_index=0, config=GrowthConfig(per_type=2, max_generation=2))
    assert len(twins) == 1 and len({template_id(g) for g in twins}) == 1
    # A parent already at the last generation does not grow.
    capped = grow(hand, [parent], rows, round_index=0, config=GrowthConfig(per_type=2, max_generation=parent.generation))
    assert capped == []


def test_chunks_are_interleaved_over_grasp_types():
    from dexfactory.synth.plan import interleave_types, make_chunks

    # Objects 0..2; type 11 only on objects 0 and 1, types 13 and 24 only on object 2 (last).
    obj = np.array([0, 0, 1, 1, 2, 2, 2, 2])
    types = np.array([11, 11, 11, 11, 13, 13, 24, 24])
    chunks = make_chunks(obj, np.ones(len(obj)), max_chunk=2)
    out = interleave_types(chunks, types)
    assert sorted(np.concatenate(out).tolist()) == list(range(len(obj)))
    # Four chunks (two of type 11 first): a job that stops after three has tried every type.
    assert len(out) == 4
    assert {int(t) for c in out[:3] for t in types[c]} == {11, 13, 24}


def test_a_types_candidate_cut_and_chunks_go_round_robin_over_categories_then_objects():
    from dexfactory.synth.plan import balanced_subset, interleave_types, make_chunks, round_robin

    # Type 11 has 12 candidates on two bottles (objects 0, 1), 2 on a ball (2), 1 on a box (3).
    obj = np.array([0] * 6 + [1] * 6 + [2, 2, 3])
    cat = np.array(["bottle"] * 12 + ["ball", "ball", "box"], dtype=object)
    types = np.full(len(obj), 11)
    assert round_robin([0, 1, 6, 7, 12, 14], [cat, obj]) == [0, 12, 14, 6, 1, 7]
    for seed in range(5):
        # Three picks: every category; five: every category's second too, the other bottle.
        assert set(cat[balanced_subset(types, 3, np.random.default_rng(seed), [cat, obj])]) == {"bottle", "ball", "box"}
        assert set(obj[balanced_subset(types, 5, np.random.default_rng(seed), [cat, obj])]) == {0, 1, 2, 3}
    # Chunks of one (object, scale): a type's first three span its three categories.
    chunks = make_chunks(obj, np.ones(len(obj)), max_chunk=3, types=types)
    out = interleave_types(chunks, types, [cat, obj])
    assert [set(cat[c]) for c in out[:3]] == [{"bottle"}, {"ball"}, {"box"}]
    assert int(obj[out[3][0]]) == 1  # then the other bottle
    assert [c.tolist() for c in interleave_types(chunks, types)] == [c.tolist() for c in chunks]


def test_the_probe_takes_a_chunk_of_every_category_a_type_has():
    from types import SimpleNamespace

    from dexfactory.synth.plan import Plan, chunk_order

    # Type 11: chunks 0, 1 on a bottle (object 0), chunk 2 on a ball (1); type 24: chunk 3 on the
    # bottle. A probe of 2 candidates a type fills with one chunk of each type.
    tidx = np.array([0] * 6 + [1] * 2)
    obj = np.array([0, 0, 0, 0, 1, 1, 0, 0])
    z = np.zeros(8)
    plan = Plan(round=0, templates=[SimpleNamespace(feix_id=11), SimpleNamespace(feix_id=24)], object_index=obj,
                template_index=tidx, scale=z, root_pos=z, root_quat=z, targets=z, target_normals=z,
                chunks=[np.arange(i, i + 2) for i in range(0, 8, 2)])

    def first_two(categories):
        store = SimpleNamespace(manifest={"shards": []})
        gen = chunk_order(plan, store, 0, probe_per_type=2, categories=categories)
        return [next(gen), next(gen), next(gen)]

    # Without categories the ball comes after the bottle's second chunk (the second probe, for types with no success).
    assert first_two(None) == [0, 3, 1]
    assert first_two(["bottle", "ball"]) == [0, 2, 3]


def test_type_quota_holds_a_category_at_its_part_of_the_share_while_others_are_untried():
    from types import SimpleNamespace

    from dexfactory.synth.plan import Plan, category_part, quota_order

    # Type 11 (share 4) on a bottle (chunks 0-2, every candidate validates) and a ball (chunks
    # 3, 4, one of two validates). Its part per category is 2.
    objects = [SimpleNamespace(id="bottle_a", category="bottle"), SimpleNamespace(id="ball_a", category="ball")]
    tidx = np.zeros(10, int)
    obj = np.array([0] * 6 + [1] * 4)
    z = np.zeros(10)
    plan = Plan(round=0, templates=[SimpleNamespace(feix_id=11)], object_index=obj, template_index=tidx, scale=z,
                root_pos=z, root_quat=z, targets=z, target_normals=z, chunks=[np.arange(i, i + 2) for i in range(0, 10, 2)])
    assert category_part(plan, objects, 4) == {11: 2} and category_part(plan, objects, 5) == {11: 3}
    results = {0: 2, 1: 2, 2: 2, 3: 1, 4: 1}

    def run(spread_over):
        store = SimpleNamespace(manifest={"shards": []})
        order = []
        for c in quota_order(plan, store, 0, probe_per_type=2, share=4, max_candidates=8, objects=spread_over):
            order.append(c)
            store.manifest["shards"].append({"round": 0, "chunk": c, "stats": {
                "object_id": objects[obj[plan.chunks[c][0]]].id,
                "per_type": {"11": {"candidates": 2, "success": results[c]}}}})
        return order

    assert run(None) == [0, 1]          # the bottle takes the whole share
    assert run(objects) == [0, 3, 4]    # the bottle waits at 2 while the ball has chunks
    # A ball that fails: the bottle's waiting chunks run after it, up to the share.
    results.update({3: 0, 4: 0})
    assert run(objects) == [0, 3, 4, 1]


def test_chunk_order_probes_every_type_then_follows_success_rates():
    from types import SimpleNamespace

    from dexfactory.synth.plan import Plan, chunk_order

    # Chunks of 2 candidates: type 11 x4 (objects 0, 0, 1, 1), type 20 x3, type 24 x2 (object 0).
    templates = [SimpleNamespace(feix_id=t) for t in (11, 20, 24)]
    tidx = np.array([0] * 8 + [1] * 6 + [2] * 4)
    obj = np.array([0, 0, 0, 0, 1, 1, 1, 1] + [0] * 10)
    chunks = [np.arange(i, i + 2) for i in range(0, 18, 2)]
    z = np.zeros(len(tidx))
    plan = Plan(round=0, templates=templates, object_index=obj, template_index=tidx, scale=z, root_pos=z,
                root_quat=z, targets=z, target_normals=z, chunks=chunks)
    # Stored results (type, candidates, successes): 11 holds object 0, fails on object 1; 20
    # always fails; 24 passes half.
    results = {0: (11, 2, 2), 1: (11, 2, 2), 2: (11, 8, 0), 3: (11, 8, 0), 4: (20, 2, 0), 5: (20, 2, 0),
               6: (20, 2, 0), 7: (24, 2, 1), 8: (24, 2, 1)}
    store = SimpleNamespace(manifest={"shards": []})
    order = []
    for c in chunk_order(plan, store, 0, probe_per_type=2):  # each chunk stored before the next choice
        order.append(c)
        t, n, ok = results[c]
        store.manifest["shards"].append({"round": 0, "chunk": c,
                                         "stats": {"per_type": {str(t): {"candidates": n, "success": ok}}}})
    assert order[:3] == [0, 4, 7]            # one probe chunk per type
    assert order[3] == 5                     # a second probe for the type that validated nothing
    # Then the best estimate first: 11 again (its rate 1, object 1 unseen), then, once object 1
    # failed, 24 (1/2) before 11's other object-1 chunk; 20 last.
    assert order[4:] == [1, 2, 8, 3, 6]
    assert sorted(order) == list(range(len(chunks)))
    # A resumed job (every chunk already stored) walks the same order.
    assert list(chunk_order(plan, store, 0, probe_per_type=2)) == order


def _fake_plan(types: tuple, chunk_types: list, round_index: int = 0):
    """A plan of 2-candidate chunks on object 0, chunk k of grasp type ``chunk_types[k]``."""
    from types import SimpleNamespace

    from dexfactory.synth.plan import Plan

    templates = [SimpleNamespace(feix_id=t) for t in types]
    tidx = np.repeat([types.index(t) for t in chunk_types], 2)
    z = np.zeros(len(tidx))
    return Plan(round=round_index, templates=templates, object_index=np.zeros(len(tidx), int), template_index=tidx,
                scale=z, root_pos=z, root_quat=z, targets=z, target_normals=z,
                chunks=[np.arange(i, i + 2) for i in range(0, len(tidx), 2)])


def _store_chunk(store, round_index: int, chunk: int, t: int, n: int, ok: int) -> None:
    store.manifest["shards"].append({"round": round_index, "chunk": chunk, "stats": {
        "object_id": "mug", "per_type": {str(t): {"candidates": n, "success": ok}}}})


def test_type_quota_holds_a_type_at_its_share_then_growth_and_the_fill_take_over():
    from types import SimpleNamespace

    from dexfactory.synth.plan import fill_order, growth_round_templates, quota_order, type_share

    assert type_share(1000, [1, 11, 11, 24]) == 334 and type_share(5, [3]) == 5
    # Type 11 validates every candidate, type 24 one of its first two and then none.
    plan = _fake_plan((11, 24), [11, 11, 11, 11, 24, 24, 24, 24])
    results = {0: (11, 2, 2), 1: (11, 2, 2), 2: (11, 2, 2), 3: (11, 2, 2),
               4: (24, 2, 1), 5: (24, 2, 0), 6: (24, 2, 0), 7: (24, 2, 1)}
    store = SimpleNamespace(manifest={"shards": []})
    order = []
    for c in quota_order(plan, store, 0, probe_per_type=2, share=3, max_candidates=6):
        order.append(c)
        _store_chunk(store, 0, c, *results[c])
    # 11 stops once it holds its share (4 >= 3 after two chunks), 24 once it ran 6 candidates.
    assert order == [0, 4, 1, 5, 6]
    # The growth round: the templates grown for 24 (under its share) and for 13 (no grasp yet,
    # so first), none for 11 (over it); at most the budget.
    grown = [SimpleNamespace(feix_id=t) for t in (11, 24, 11, 24, 13)]
    assert growth_round_templates(grown, 2, store, share=3, budget=8) == [4, 3]
    assert growth_round_templates(grown, 0, store, share=3, budget=2) == [4, 1]
    assert growth_round_templates(grown, 5, store, share=3, budget=8) == []  # nothing grown: no round
    assert growth_round_templates(grown, 2, store, share=3, budget=0) == []  # the job's budget spent
    # The fill (no growth round left): what is left of n goes where it is cheapest, 11's chunks
    # (every candidate validated) before 24's last one.
    fill = []
    for k in fill_order([plan], store, ["mug"]):
        fill.append(k)
        _store_chunk(store, *k, *results[k[1]])
    assert fill == [(0, 2), (0, 3), (0, 7)]
    assert list(fill_order([plan], store, ["mug"])) == []  # nothing left


def test_mjx_engine_gets_gpu_sizing_unless_set():
    from dexfactory.synth.config import load_config

    cpu = load_config(None)
    gpu = load_config(None, engine="mjx", n=100_000)
    assert (cpu.max_chunk, cpu.chunk_by_type, cpu.candidates_per_round) == (64, True, 3000)
    assert (gpu.max_chunk, gpu.chunk_by_type, gpu.candidates_per_round) == (4096, False, 300_000)
    assert gpu.align.keep_per_pair > cpu.align.keep_per_pair
    # Stage 1 keeps more poses per pair for a bigger job (fuller chunks, not more rounds).
    small = load_config(None, engine="mjx", n=30_000)
    assert (small.align.resample_seeds, small.align.keep_per_pair) == (2048, 1024)
    assert (gpu.align.resample_seeds, gpu.align.keep_per_pair) == (8192, 4096)
    assert gpu.align.steps == cpu.align.steps  # sizing only: the quick start's optimiser and filters
    assert load_config(None, engine="mjx", max_chunk=8).max_chunk == 8
    assert "host_workers" not in gpu.hashed()  # process count changes no result: resume across machines
    # A section changes only the fields it names; the rest stay the quick start's (and GPU sizing).
    strict = load_config(None, align={"max_contact_error": 1e-3})
    assert strict.align.max_contact_error == 1e-3
    assert strict.align.model_dump(exclude={"max_contact_error"}) == cpu.align.model_dump(exclude={"max_contact_error"})
    assert load_config(None, engine="mjx", align={"steps": 7}).align.batch_size == gpu.align.batch_size


def test_stored_plan_round_trips_and_belongs_to_its_job(tmp_path):
    from dexfactory.synth.plan import Plan, load_plan, save_plan

    rng = np.random.default_rng(0)
    n = 7
    plan = Plan(round=1, templates=["a", "b"], object_index=rng.integers(0, 3, n), template_index=rng.integers(0, 2, n),
                scale=rng.uniform(0.8, 1.2, n), root_pos=rng.normal(size=(n, 3)), root_quat=rng.normal(size=(n, 4)),
                targets=rng.normal(size=(n, 4, 3)), target_normals=rng.normal(size=(n, 4, 3)),
                chunks=[np.array([0, 3]), np.array([1, 2, 4, 5, 6])], align_seconds=2.5, aligned=40, align_accepted=9)
    path = plan_path(tmp_path, 1)
    save_plan(plan, path, "hash-a")
    back = load_plan(path, 1, ["a", "b"], "hash-a")
    for k in ("object_index", "template_index", "scale", "root_pos", "root_quat", "targets", "target_normals"):
        np.testing.assert_array_equal(getattr(back, k), getattr(plan, k))
    assert [c.tolist() for c in back.chunks] == [[0, 3], [1, 2, 4, 5, 6]]
    assert (back.aligned, back.align_accepted, back.align_seconds) == (40, 9, 2.5)
    assert back.align_templates is None  # every template aligned
    plan.align_templates = 1  # a growth round's: what the job's budget of grown templates counts
    save_plan(plan, path, "hash-a")
    assert load_plan(path, 1, ["a", "b"], "hash-a").align_templates == 1
    assert load_plan(path, 1, ["a", "b"], "hash-b") is None  # another job's plan
    assert load_plan(path, 1, ["a", "b", "c"], "hash-a") is None  # other templates (growth differs)
    path.write_bytes(b"not a plan")
    assert load_plan(path, 1, ["a", "b"], "hash-a") is None


def test_dead_type_object_pairs_are_pruned_after_enough_candidates():
    from types import SimpleNamespace

    from dexfactory.synth.plan import dead_types

    def shard(rnd, obj, per_type):
        return {"round": rnd, "stats": {"object_id": obj, "per_type": {
            str(t): {"candidates": n, "success": ok} for t, (n, ok) in per_type.items()}}}

    store = SimpleNamespace(manifest={"shards": [
        shard(0, "mug", {3: (300, 0), 9: (300, 0), 17: (100, 0)}),
        shard(0, "mug", {3: (300, 0), 9: (300, 2)}),
        shard(0, "egg", {17: (900, 0)}),
        shard(1, "mug", {17: (900, 0)}),
    ]})
    # type 3: 600 tried, none validated; 9 validated some; 17 only 100 on the mug this round.
    assert dead_types(store, 0, "mug", 512) == {3}
    assert dead_types(store, 0, "egg", 512) == {17}
    assert dead_types(store, 1, "mug", 512) == {17}
    assert dead_types(store, 0, "mug", 0) == set()  # pruning off (the cpu default)


def test_batched_chunks_give_each_chunk_its_own_results(tmp_path):
    """``batch_candidates``: chunks refine and validate together, objects of one layout (two
    balls) in one engine batch over a scene set, yet each chunk's labels are its own run's."""
    household = yaml.safe_load((tree("scenes") / "objects" / "household.yaml").read_text())
    household["objects"] = [o for o in household["objects"] if o["id"] in ("tennis_ball", "baseball")]
    household["name"] = "balls"
    objects = tmp_path / "balls.yaml"
    objects.write_text(yaml.safe_dump(household))
    base = yaml.safe_load(tiny_config(tmp_path).read_text()) | {"objects": str(objects), "types": "11,14",
                                                                 "max_rounds": 1, "candidates_per_round": 36}
    runs = {}
    for batch in (0, 24):
        cfg = tmp_path / f"job{batch}.yaml"
        cfg.write_text(yaml.safe_dump(base | {"batch_candidates": batch}))
        run_job(load_config(cfg), tmp_path / f"out{batch}")
        runs[batch] = (load_manifest(tmp_path / f"out{batch}"), open_grasps(tmp_path / f"out{batch}"))
    (m0, g0), (m1, g1) = runs[0], runs[24]
    assert m0["config_hash"] != m1["config_hash"]
    assert sorted((s["chunk"], s["rows"]) for s in m0["shards"]) == sorted((s["chunk"], s["rows"]) for s in m1["shards"])
    assert {s["stats"]["object_id"] for s in m1["shards"]} == {"tennis_ball", "baseball"}  # one set, both members
    key = lambda g: np.lexsort((g["template_id"], g["object_id"], g["root_pos"][:, 0]))  # noqa: E731
    i0, i1 = key(g0), key(g1)
    agree = (g0["success"][i0] == g1["success"][i1]).mean()
    assert agree >= 0.9, agree  # the baseball runs with the set's mean inertia (solver tolerance only)
    assert g0["success"].any()
