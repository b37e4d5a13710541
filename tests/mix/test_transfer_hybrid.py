"""Transfer trials on the real stand-in (real MuJoCo, real HDF5) and the hybrid builder's inputs checks."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from dexfactory.data import write_shard
from dexfactory.errors import ConfigError, DataError
from dexfactory.mix.config import Recipe
from dexfactory.mix.hybrid import HybridSampler, build_hybrid
from dexfactory.mix.transfer import read_trials, run_transfer, sample_grasps

CATEGORY = {"tennis_ball": "ball", "baseball": "ball", "cube_5cm": "box"}


def _shard_from_examples(path: Path, hand: str, picks, grasp_type: int = 31) -> Path:
    """A one-shard 'job' holding bundled example grasps with their expected labels."""
    from dexfactory.data.shards import GRASP_COLUMNS
    from dexfactory.validate.grasp_files import load_grasp_file, resolve_grasp_file

    rows = [(g, i) for g in load_grasp_file(resolve_grasp_file("examples")) if g.hand == hand for i in range(len(g))]
    rows = [rows[i] for i in picks]
    n = len(rows)
    cols = {"hand": np.array([g.hand for g, _ in rows]), "object_id": np.array([g.object for g, _ in rows]),
            "object_category": np.array([CATEGORY[g.object] for g, _ in rows]),
            "object_scale": np.array([g.grasps.object_scale[i] for g, i in rows]), "grasp_type": np.full(n, grasp_type),
            "success": np.array([bool(g.expected_success[i]) for g, i in rows]),
            "soft_success": np.array([float(g.expected_success[i]) for g, i in rows])}
    for c in ("root_pos", "root_quat", "pregrasp_q", "grasp_q", "squeeze_q"):
        cols[c] = np.array([getattr(g.grasps, c)[i] for g, i in rows], float)
    for c, (dtype, rank) in GRASP_COLUMNS.items():
        if c not in cols:
            cols[c] = (np.array(["x"] * n) if dtype == "str" else np.zeros((n,) + (1,) * rank, dtype))
    path.parent.mkdir(parents=True, exist_ok=True)
    write_shard(path, cols)
    return path


@pytest.fixture(scope="module")
def replay(tmp_path_factory):
    """Three allegro example grasps (two validated, one not) replayed under the ideal profile."""
    tmp = tmp_path_factory.mktemp("transfer")
    job = _shard_from_examples(tmp / "job" / "grasps-00000.h5", "allegro", [0, 3, 7])
    out = tmp / "ideal"
    rows = run_transfer(job, out, per_type=10, hardware="sim_allegro", reality="ideal")
    return {"job": job, "out": out, "rows": rows, "tmp": tmp}


def test_ideal_profile_replays_grasps_as_sim_labelled_them(replay):
    rows = replay["rows"]
    assert len(rows) == 3 and sum(r["sim_success"] for r in rows) == 2
    assert [r["real_success"] for r in rows] == [r["sim_success"] for r in rows]
    held = [r for r in rows if r["real_success"]]
    assert all(max(r["disp"]) < 0.05 for r in held)
    # each trial's gravity-down run is an episode in the common format that the real module's QA read
    for r in rows:
        assert Path(r["episode"]).exists() and isinstance(r["qa_accepted"], bool)
    assert all(r["qa_accepted"] for r in held)
    assert (replay["out"] / "trials.parquet").exists()
    assert all(r["clamped_deg"] >= 0.0 for r in rows)


def test_transfer_resumes_without_rerunning_trials(replay):
    before = (replay["out"] / "trials.jsonl").read_text()
    rows = run_transfer(replay["job"], replay["out"], per_type=10, hardware="sim_allegro", reality="ideal")
    assert len(rows) == 3 and (replay["out"] / "trials.jsonl").read_text() == before
    with pytest.raises(DataError, match="another job/profile"):
        run_transfer(replay["job"], replay["out"], per_type=10, hardware="sim_allegro", reality="default")


def test_sample_is_stratified_and_excludes_tried_rows(replay):
    picks = sample_grasps(replay["job"], 2, seed=1)
    assert len(picks) == 2 and len({p.trial_id for p in picks}) == 2
    left = sample_grasps(replay["job"], 5, exclude={int(p.source.rpartition("#")[2]) for p in picks})
    assert len(left) == 1 and left[0].trial_id not in {p.trial_id for p in picks}


def test_hybrid_weights_provenance_and_realised_sampling(replay, tmp_path):
    job = replay["job"]
    recipe = Recipe(base_real_weight=0.3, gap_gain=1.0)
    m = build_hybrid([job], [replay["out"]], recipe, tmp_path / "h", gaps={31: 0.25})
    w = m["weights"]["31"]
    # real samples: the trial episodes that passed the real module's QA (a dropped grasp does not)
    assert w["real"] == pytest.approx(0.55) and w["n_sim"] == 2
    assert w["n_real"] == sum(r["qa_accepted"] for r in replay["rows"]) == 2
    assert (tmp_path / "h" / "normalization.json").exists()
    s = HybridSampler.open(tmp_path / "h")
    assert {r["tactile"] for r in s.rows if r["source"] == "sim"} == {"mask"}
    assert all(json.loads(r["provenance"]) for r in s.rows)
    draws = s.sample(20000, split=None, seed=0)
    real_share = np.mean([d["source"] == "real" for d in draws])
    assert real_share == pytest.approx(0.55, abs=0.015)
    sample = s.load(next(r for r in s.rows if r["source"] == "sim"))
    assert sample["joint_positions"].shape == (3, 16) and sample["tactile"] is None
    # the same job twice: its grasps are de-duplicated
    m2 = build_hybrid([job, job], [replay["out"]], recipe, tmp_path / "h2")
    assert m2["duplicates_dropped"]["sim"] == 2 and m2["n_samples"] == m["n_samples"]


def test_inconsistent_inputs_get_one_clear_error_each(replay, tmp_path):
    job, real = replay["job"], replay["out"]
    leap = _shard_from_examples(tmp_path / "leap" / "grasps-00000.h5", "leap", [0])
    with pytest.raises(DataError, match="different hands"):
        build_hybrid([job, leap], [real], Recipe(), tmp_path / "a")
    with pytest.raises(ConfigError, match="field 'types'.*'not_a_grasp'"):
        build_hybrid([job], [real], Recipe(types=("not_a_grasp",)), tmp_path / "b")
    bad = tmp_path / "no_norm"
    shutil.copytree(real / "episodes", bad)
    (bad / "normalization.json").unlink()
    with pytest.raises(DataError, match="missing normalisation"):
        build_hybrid([job], [bad], Recipe(), tmp_path / "c")
    swapped = tmp_path / "swapped"
    shutil.copytree(real / "episodes", swapped)
    side = json.loads((swapped / "normalization.json").read_text())
    side["joint_names"] = side["joint_names"][::-1]
    (swapped / "normalization.json").write_text(json.dumps(side))
    with pytest.raises(DataError, match="joint order"):
        build_hybrid([job], [swapped], Recipe(), tmp_path / "d")
    clash = tmp_path / "clash"
    shutil.copytree(real / "episodes", clash)
    import h5py

    victim = sorted(clash.glob("*.h5"))[0]
    with h5py.File(victim, "r+") as f:
        f["actions"][0, 0] += 0.5
    with pytest.raises(DataError, match="episode id .* in both"):
        build_hybrid([job], [real, clash], Recipe(), tmp_path / "e")
    assert not (tmp_path / "e" / "hybrid.json").exists()


def test_mix_refuses_sim_runs_of_different_configs_or_hands(replay, tmp_path):
    """The merge guard of open_grasps (data.integrity.check_mergeable) on mix's --sim runs."""
    import subprocess
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from example_job import write_example_job

    a = write_example_job(tmp_path / "a")
    b = write_example_job(tmp_path / "b", config={"seed": 7})
    leap = write_example_job(tmp_path / "leap", hand="leap")
    with pytest.raises(DataError, match=r"different job configs.*\bseed\b"):
        build_hybrid([a, b], [], Recipe(), tmp_path / "h1")
    with pytest.raises(DataError, match="different hands.*allegro.*leap"):
        build_hybrid([a, leap], [], Recipe(), tmp_path / "h2")
    m = build_hybrid([a, a], [], Recipe(), tmp_path / "h3")      # one run twice is one run
    assert m["n_samples"] > 0
    r = subprocess.run([sys.executable, "-m", "dexfactory.cli", "mix", "--sim", str(a), "--sim", str(b),
                        "--out", str(tmp_path / "h4")], capture_output=True, text=True, timeout=300)
    assert r.returncode == 2 and "Traceback" not in r.stderr and "different job configs" in r.stderr
    assert not (tmp_path / "h4" / "hybrid.json").exists()


def test_collection_directories_count_as_trials(tmp_path):
    d = tmp_path / "session"
    d.mkdir()
    (d / "qa_report.json").write_text(json.dumps({"episodes": [
        {"episode_id": "ep-1", "accepted": True, "success": True, "grasp_type": 33, "object_category": "small"},
        {"episode_id": "ep-2", "accepted": False, "success": True, "grasp_type": 33, "object_category": "small"}]}))
    rows = read_trials(d)
    assert len(rows) == 1 and rows[0]["kind"] == "demo" and rows[0]["real_success"] and rows[0]["sim_success"] is None


def test_selection_policies_rank_by_sim_or_by_the_real_trials(replay):
    from dexfactory.mix.select import rank

    rows = np.arange(3)
    sim = rank(replay["job"], rows, "sim")
    hybrid = rank(replay["job"], rows, "hybrid", replay["rows"])
    real = np.array([r["real_success"] for r in replay["rows"]])
    assert np.argmin(sim) == 1                       # the example grasp sim labelled a failure
    assert hybrid[real].min() > hybrid[~real].max()  # grasps that held on the station rank first
    assert np.array_equal(rank(replay["job"], rows, "hybrid", []), sim)   # no trials: the sim ranking


def test_reality_profile_reaches_the_model_as_world_params(allegro, tennis_ball):
    from dexfactory.real.profiles import load_hardware, load_reality
    from dexfactory.real.sim import SimRig
    from dexfactory.sim import world_fields

    reality = load_reality("default")
    rig = SimRig(allegro, tennis_ball, load_hardware("sim_allegro"), reality, cameras=False, tactile=False)
    m, s = rig.model, rig.scene
    assert np.allclose(m.pair_friction[s.hand_pairs, 0], 0.6 * reality.friction_scale)
    assert np.allclose(m.actuator_gainprm[s.actuator_ids, 0], s.nominal_kp[s.actuator_ids] * reality.actuator_gain_scale)
    assert m.body_mass[s.object_body] == pytest.approx(0.1 * reality.object_mass_scale)
    # exactly the arrays the engines apply to a nominal model for the same one-world WorldParams
    nominal = SimRig(allegro, tennis_ball, load_hardware("sim_allegro"), load_reality("ideal"), cameras=False,
                     tactile=False)
    for name, values in world_fields(nominal.scene, rig.world).items():
        assert np.allclose(getattr(m, name), values[0]), name
    # the arm carries the hand: its weight is cancelled at every hand body, the object's is not
    rig.set_gravity((1.0, 0.0, 0.0))
    f = rig.data.xfrc_applied
    assert np.allclose(f[rig._hand_bodies, 0], -m.body_mass[rig._hand_bodies] * 9.81)
    assert f[s.object_body, 0] == 0.0
    rig.support_object(True)
    assert f[s.object_body, 0] == pytest.approx(-m.body_mass[s.object_body] * 9.81)


def test_cli_names_the_recipe_field_and_exits_2(replay, tmp_path):
    import subprocess
    import sys

    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\ntypes: [tip_pinch, not_a_grasp]\n")
    r = subprocess.run([sys.executable, "-m", "dexfactory.cli", "mix", "--sim", str(replay["job"]), "--real",
                        str(replay["out"]), "--recipe", str(bad), "--out", str(tmp_path / "h")],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert "bad.yaml" in r.stderr and "field 'types'" in r.stderr and "not_a_grasp" in r.stderr
    assert not (tmp_path / "h" / "hybrid.json").exists()


def test_clamped_deg_is_the_targets_excess_over_the_safe_range(allegro):
    """What the 5 deg safety margin takes from a grasp: its worst close/squeeze target past the range."""
    from dexfactory.mix.transfer import TrialGrasp, clamped_deg
    from dexfactory.real.profiles import load_hardware
    from dexfactory.real.safety import SafetyLimits

    limits = SafetyLimits.from_profile(load_hardware("sim_allegro"), allegro.lower, allegro.upper)
    inside = 0.5 * (limits.safe_lower + limits.safe_upper)
    squeeze = inside.copy()
    squeeze[1] = limits.safe_upper[1] + np.radians(2.5)          # a pinch pressing past the safe stop
    grasp = inside.copy()
    grasp[12] = limits.safe_lower[12] - np.radians(1.0)
    g = TrialGrasp("t", "allegro", "pen", "pen", 1.0, 24, np.zeros(3), np.array([1.0, 0, 0, 0]),
                   inside, grasp, squeeze, True, 1.0, "job#0")
    assert clamped_deg(g, limits) == pytest.approx(2.5)
    assert clamped_deg(TrialGrasp(*[*g.__dict__.values()][:9], inside, inside, True, 1.0, "job#0"), limits) == 0.0


def test_ideal_station_closes_a_grasp_as_validation_does(allegro):
    """A validated marker grasp whose light object starts rolling on the palm: on the ideal
    station it must hold, turning the marker as much as validation did (the protocol's ramps,
    timing and per-step commands), not the ~18 deg of a close stretched to the velocity limit
    and held at 20 Hz."""
    from dexfactory.mix.transfer import Station, TrialGrasp, replay_limits, replay_rate, replay_velocity
    from dexfactory.scene.objects import get_object
    from dexfactory.validate.disturbance import disturbance_test
    from dexfactory.validate.grasp_files import load_grasp_file

    (group,) = load_grasp_file(Path(__file__).with_name("marker_small_diameter.yaml"))
    gr = group.grasps
    sim = disturbance_test(allegro, get_object(group.object), gr, replicas=0)
    assert bool(sim.success[0])
    g = TrialGrasp("marker-0", "allegro", group.object, "pen", float(gr.object_scale[0]), 2, gr.root_pos[0],
                   gr.root_quat[0], gr.pregrasp_q[0], gr.grasp_q[0], gr.squeeze_q[0], True, 1.0, "yaml#0")
    station = Station("sim_allegro", "ideal")
    try:
        row = station.trial(g)
        limits = station.rig(g).limits
    finally:
        station.close()
    assert row["real_success"] and not row["diverged"]
    assert np.allclose(row["rot_deg"], sim.rot_deg[0], atol=1.5)
    assert max(row["disp"]) < 0.01
    # one command per protocol step; the close asks more than the teleop velocity limit, so the replay's is raised
    assert row["replay_hz"] == pytest.approx(1.0 / station.protocol.physics.timestep)
    assert row["replay_velocity"] == pytest.approx(replay_velocity(g, station.protocol)) and row["replay_velocity"] > 3.0
    assert replay_limits(limits, g, station.protocol).max_velocity >= row["replay_velocity"]
    slow = TrialGrasp(*[*g.__dict__.values()][:9], g.pregrasp_q, g.pregrasp_q, True, 1.0, "yaml#0")
    assert replay_limits(limits, slow, station.protocol) is limits
