"""The grasp generator on a real small synthesis run: conditioning beats a type-blind baseline,
a killed training run resumes to the same result, evaluate validates generated grasps."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

pytest.importorskip("flax")

from dexfactory.errors import ConfigError, DataError  # noqa: E402
from dexfactory.learn.config import load_learn_config  # noqa: E402
from dexfactory.learn.dataset import decode_outputs, encode_targets, load_grasp_set, quat_to_rot6, rot6_to_quat  # noqa: E402

def _cfg(**train):
    return load_learn_config("small", **train)


def _cli(*args) -> list[str]:
    return [sys.executable, "-m", "dexfactory.cli", *map(str, args)]


def _invoke(*args):
    """The learning commands in this process (no new interpreter, imports and compiles shared)."""
    import typer
    from typer.testing import CliRunner

    from dexfactory.learn import cli as learn_cli

    app = typer.Typer()
    app.command("finetune")(learn_cli.finetune_cmd)
    app.command("evaluate")(learn_cli.evaluate_cmd)
    return CliRunner().invoke(app, [str(a) for a in args])


@pytest.fixture(scope="module")
def hybrid(small_run):
    """The small run's hybrid build (transfer trials on the stand-in + the job's grasps), where notebook 3 builds it."""
    from dexfactory.learn.small import small_hybrid

    return small_hybrid(small_run)


@pytest.fixture(scope="module")
def runs(small_run):
    """A conditioned and a type-blind run of the same recipe on the small run's grasps, where
    notebook 2 trains them (it then finds them finished)."""
    from dexfactory.learn.trainer import train

    gs = load_grasp_set(small_run / "job")
    cfg = _cfg()
    blind = cfg.model_copy(update={"model": cfg.model.model_copy(update={"type_conditioning": False})})
    return {"gs": gs, "data": small_run / "job", "cond_dir": small_run / "generator", "blind_dir": small_run / "generator-blind",
            "cond": train(small_run / "job", cfg, small_run / "generator", display="none"),
            "blind": train(small_run / "job", blind, small_run / "generator-blind", display="none")}


def test_targets_round_trip(allegro):
    from scipy.spatial.transform import Rotation

    quat = Rotation.random(64, random_state=0).as_quat()[:, [3, 0, 1, 2]]
    back = rot6_to_quat(quat_to_rot6(quat))
    assert np.allclose(np.abs(np.sum(back * quat, axis=1)), 1.0, atol=1e-9)
    # Any 6-vector decodes to a unit quaternion (Gram-Schmidt), as the flow's samples must.
    assert np.allclose(np.linalg.norm(rot6_to_quat(np.random.default_rng(0).normal(size=(8, 6))), axis=1), 1.0)


def test_small_run_has_several_types_for_the_check(runs):
    gs = runs["gs"]
    held = _cfg().train.holdout_objects
    assert len(gs.types) >= 3, gs.types
    assert set(held) < set(gs.object_ids)
    # Conditioning can only be learnt where types share an object: some training object holds two.
    train = gs.select(~gs.objects_mask(held))
    assert max(len(set(train.grasp_type[train.row_object == o])) for o in set(train.row_object)) >= 2
    pose, joints = encode_targets(gs, _hand())
    back = decode_outputs(pose, joints, _hand())
    assert np.allclose(back["root_pos"], gs.root_pos, atol=1e-6)
    assert np.allclose(back["grasp_q"], np.clip(gs.grasp_q, _hand().lower, _hand().upper), atol=1e-5)


def _hand():
    from dexfactory.scene.hands import load_hand

    return load_hand("allegro")


def test_conditioning_beats_a_type_blind_baseline_on_type_accuracy(runs):
    from dexfactory.learn.evaluation import data_type_accuracy, evaluate

    cond = evaluate(runs["cond_dir"], "train", per_type=16, validate=False)
    blind = evaluate(runs["blind_dir"], "train", per_type=16, validate=False)
    ceiling = data_type_accuracy(runs["gs"], _hand())
    print(f"type accuracy: conditioned {cond.overall['type_accuracy']:.3f}, type-blind {blind.overall['type_accuracy']:.3f}, "
          f"data {ceiling:.3f}")
    assert cond.overall["type_accuracy"] >= blind.overall["type_accuracy"] + 0.25
    assert cond.overall["type_accuracy"] >= 0.6
    # Diversity: the flow does not collapse each type onto one pose.
    assert all(r["diversity"]["pos_mm"] > 1.0 for r in cond.per_type.values())


def test_killed_training_resumes_to_the_same_final_metrics(runs, tmp_path):
    out = tmp_path / "killed"
    cmd = _cli("train", "--data", runs["data"], "--config", "small", "--out", out, "--quiet")
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    deadline = time.monotonic() + 300
    while not (out / "checkpoints" / "100").is_dir() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    assert proc.poll() is None, "training ended before it could be killed: " + proc.stdout.read().decode()
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert not (out / "summary.json").exists()
    again = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert again.returncode == 0, again.stderr
    assert "resumed at step" in again.stderr
    done = json.loads((out / "summary.json").read_text())
    reference = runs["cond"].metrics
    assert done == reference
    lines = (out / "metrics.jsonl").read_text().splitlines()
    assert lines == (runs["cond_dir"] / "metrics.jsonl").read_text().splitlines()
    # The same call on a finished run returns at once, with the same summary: no model built, nothing compiled.
    from dexfactory.learn import trainer

    def never(*a, **k):
        raise AssertionError("a finished run built its data or model")

    mp = pytest.MonkeyPatch()
    mp.setattr(trainer, "device_data", never)
    mp.setattr(trainer, "init_params", never)
    try:
        again = trainer.train(runs["data"], _cfg(), out, display="none")
    finally:
        mp.undo()
    assert again.resumed_from == _cfg().train.steps and again.metrics == reference


def test_evaluate_validates_generated_grasps_on_held_out_objects_and_the_stand_in(runs, tmp_path):
    report_path = tmp_path / "eval.json"
    res = _invoke("evaluate", "--ckpt", runs["cond_dir"], "--per-type", 2, "--reality", "default", "--out", report_path)
    assert res.exit_code == 0, res.output
    report = json.loads(report_path.read_text())
    assert report["objects"] == _cfg().train.holdout_objects
    assert set(map(int, report["per_type"])) == set(runs["gs"].types)
    assert report["settings"]["reality"] == "default" and report["settings"]["station"] == "sim:sim_allegro"
    for r in report["per_type"].values():
        assert r["generated"] == 2 and 0.0 <= r["success"] <= 1.0 and 0.0 <= r["type_accuracy"] <= 1.0
        assert r["real_success"] in (0.0, 0.5, 1.0)  # two grasps replayed on the stand-in
    assert report["objects"][0] in res.stdout and "stand-in (default)" in res.stdout  # the per-type table


def test_hybrid_reader_keeps_the_hybrids_per_type_weights_and_provenance(hybrid):
    from dexfactory.data import open_grasps
    from dexfactory.learn.dataset import hybrid_grasp_rows
    from dexfactory.mix.hybrid import HybridSampler

    manifest = hybrid["manifest"]
    gs = load_grasp_set(hybrid["hybrid"])
    assert set(gs.sources) == {"sim", "real"} and gs.object_set.endswith("small_objects.yaml")
    assert gs.weight.sum() == pytest.approx(1.0)
    # every real row is a trial that held on the stand-in; its grasp is the job row it replayed
    rows = {r["sample_id"]: r for r in HybridSampler.open(hybrid["hybrid"]).rows}
    picked, no_pose = hybrid_grasp_rows(list(rows.values()))
    assert no_pose == 0
    job = open_grasps(hybrid["transfer"].parent / "job")
    for i in np.flatnonzero(gs.source == "real"):
        r = rows[gs.sample_id[i]]
        assert r["success"] and r["split"] == "train"
        src = json.loads(r["provenance"])["sim_source"]
        k = int(src.rpartition("#")[2])
        assert np.allclose(gs.root_pos[i], job["root_pos"][k]) and np.allclose(gs.grasp_q[i], job["grasp_q"][k])
    # per type, sim and real rows keep the hybrid's shares (a source with no row kept gives its share away)
    type_share = {int(t): w["type_share"] for t, w in manifest["weights"].items()}
    kept = sum(type_share[t] for t in gs.types)
    for t in gs.types:
        w = manifest["weights"][str(t)]
        in_t = gs.grasp_type == t
        assert gs.weight[in_t].sum() == pytest.approx(type_share[t] / kept)
        if {"sim", "real"} <= set(gs.source[in_t]):
            assert gs.weight[in_t & (gs.source == "real")].sum() == pytest.approx(w["real"] * type_share[t] / kept)
    # success_only: false keeps the trials that dropped the object; 'all' reads every split
    everything = load_grasp_set(hybrid["hybrid"], success_only=False, split="all")
    assert len(everything) == len(picked) and sum(everything.source == "real") == sum(r["source"] == "real" for r in rows.values())


def test_finetune_on_a_hybrid_starts_from_the_pretrained_parameters(runs, hybrid, small_run):
    from dexfactory.learn.trainer import read_run

    out = small_run / "generator-hybrid"  # where notebook 3 fine-tunes (it then finds the run finished)
    res = _invoke("finetune", "--from", runs["cond_dir"], "--data", hybrid["hybrid"], "--config", "small_finetune",
                  "--out", out, "--quiet")
    assert res.exit_code == 0, res.output
    rec = read_run(out)
    assert rec["init_from"] == str((runs["cond_dir"]).resolve()) and rec["model"] == read_run(runs["cond_dir"])["model"]
    # the pretrained run's held-out object stays out of fine-tuning; rows of both sources trained it
    assert rec["holdout_objects"] == _cfg().train.holdout_objects
    assert rec["sources"]["real"] > 0 and rec["sources"]["sim"] > 0
    # fine-tuning from the pretrained model keeps its low joint loss; untrained parameters are far from it.
    from dexfactory.learn.model import GraspGenerator
    from dexfactory.learn.trainer import device_data, eval_losses, init_params
    from dexfactory.scene.objects import get_object

    ft = json.loads((out / "summary.json").read_text())
    gs, cfg = runs["gs"], _cfg()
    rows = gs.select(gs.objects_mask(rec["holdout_objects"]))  # the run's eval rows
    data = device_data(rows, _hand(), [get_object(i, set=gs.object_set) for i in gs.object_ids], cfg.model, 0)
    model = GraspGenerator(cfg.model, _hand().dof)
    untrained = eval_losses(model, init_params(model, data, 0), data, rec["train"]["seed"])
    assert ft["eval_joint_loss"] < 0.2 * untrained["eval_joint_loss"]


def test_bad_input_is_one_clear_error(runs, tmp_path, capsys, monkeypatch):
    from dexfactory import cli
    from dexfactory.learn.trainer import train

    # the CLI's entry point in this process: one message, exit 2
    monkeypatch.setattr(sys, "argv", ["dexfactory", "train", "--data", str(tmp_path / "nowhere"), "--out", str(tmp_path / "o")])
    with pytest.raises(SystemExit) as exc:
        cli.main()
    err = capsys.readouterr().err
    assert exc.value.code == 2 and "nowhere" in err and "Traceback" not in err
    assert "hybrid build" in err  # the message lists what --data takes
    with pytest.raises(DataError, match="fields that differ: .*train"):
        train(runs["data"], _cfg(seed=1), runs["cond_dir"], display="none")
    bad = tmp_path / "bad.yaml"
    bad.write_text("train: {steps: -3}\n")
    with pytest.raises(ConfigError, match=r"bad.yaml: field 'train.steps'"):
        load_learn_config(bad)
    with pytest.raises(ConfigError, match="multiple of train.log_every"):
        train(runs["data"], _cfg(checkpoint_every=75), tmp_path / "o2", display="none")
    assert not os.path.exists(tmp_path / "o2" / "checkpoints")


def test_unsupported_training_input_is_one_clear_error(hybrid, runs, tmp_path):
    from dexfactory.learn.trainer import train

    # a transfer directory holds trials, not a training set: the error says to build a hybrid from it
    with pytest.raises(DataError, match=r"transfer: trials/episodes, not a training set; build a hybrid"):
        load_grasp_set(hybrid["transfer"])
    with pytest.raises(DataError, match=r"hybrid split 'holdout' not in the build"):
        load_grasp_set(hybrid["hybrid"], split="holdout")
    with pytest.raises(DataError, match="not a grasp set the generator reads"):
        train(hybrid["transfer"] / "trials.jsonl", _cfg(), tmp_path / "o", display="none")
    assert not (tmp_path / "o").exists()
