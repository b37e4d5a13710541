"""The grasp generator on a real small synthesis run: conditioning beats a type-blind baseline,
a killed training run resumes to the same result, evaluate validates generated grasps."""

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

pytest.importorskip("flax")

from dexfactory.errors import ConfigError, DataError  # noqa: E402
from dexfactory.learn.config import load_learn_config  # noqa: E402
from dexfactory.learn.dataset import decode_outputs, encode_targets, load_grasp_set, quat_to_rot6, rot6_to_quat  # noqa: E402

def _cfg(**train):
    return load_learn_config("small", **train)


def _cli(*args) -> list[str]:
    return [sys.executable, "-m", "dexfactory.cli", *map(str, args)]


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
    # The same call on a finished run returns at once, with the same summary.
    from dexfactory.learn.trainer import train

    again = train(runs["data"], _cfg(), out, display="none")
    assert again.resumed_from == _cfg().train.steps and again.metrics == reference


def test_evaluate_validates_generated_grasps_on_held_out_objects(runs, tmp_path):
    report_path = tmp_path / "eval.json"
    res = subprocess.run(_cli("evaluate", "--ckpt", runs["cond_dir"], "--per-type", 2, "--out", report_path),
                         capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    report = json.loads(report_path.read_text())
    assert report["objects"] == _cfg().train.holdout_objects
    assert set(map(int, report["per_type"])) == set(runs["gs"].types)
    for r in report["per_type"].values():
        assert r["generated"] == 2 and 0.0 <= r["success"] <= 1.0 and 0.0 <= r["type_accuracy"] <= 1.0
    assert report["objects"][0] in res.stdout  # the per-type table names the objects


def test_finetune_starts_from_the_pretrained_parameters(runs, tmp_path):
    from dexfactory.learn.trainer import read_run

    out = tmp_path / "ft"
    res = subprocess.run(_cli("finetune", "--from", runs["cond_dir"], "--data", runs["data"], "--out", out,
                              "--steps", 20, "--quiet"), capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    rec = read_run(out)
    assert rec["init_from"] == str((runs["cond_dir"]).resolve()) and rec["model"] == read_run(runs["cond_dir"])["model"]
    # 20 fine-tuning steps from the pretrained model keep its low joint loss; untrained parameters are far from it.
    from dexfactory.learn.model import GraspGenerator
    from dexfactory.learn.trainer import device_data, eval_losses, init_params
    from dexfactory.scene.objects import get_object

    ft = json.loads((out / "summary.json").read_text())
    gs, cfg = runs["gs"], _cfg()
    rows = gs.select(gs.objects_mask(rec["holdout_objects"])) if rec["holdout_objects"] else gs  # the run's eval rows
    data = device_data(rows, _hand(), [get_object(i, set=gs.object_set) for i in gs.object_ids], cfg.model, 0)
    model = GraspGenerator(cfg.model, _hand().dof)
    untrained = eval_losses(model, init_params(model, data, 0), data, rec["train"]["seed"])
    assert ft["eval_joint_loss"] < 0.2 * untrained["eval_joint_loss"]


def test_bad_input_is_one_clear_error(runs, tmp_path):
    from dexfactory.learn.trainer import train

    res = subprocess.run(_cli("train", "--data", tmp_path / "nowhere", "--out", tmp_path / "o"), capture_output=True, text=True)
    assert res.returncode == 2 and "nowhere" in res.stderr and "Traceback" not in res.stderr
    with pytest.raises(DataError, match="fields that differ: .*train"):
        train(runs["data"], _cfg(seed=1), runs["cond_dir"], display="none")
    bad = tmp_path / "bad.yaml"
    bad.write_text("train: {steps: -3}\n")
    with pytest.raises(ConfigError, match=r"bad.yaml: field 'train.steps'"):
        load_learn_config(bad)
    with pytest.raises(ConfigError, match="multiple of train.log_every"):
        train(runs["data"], _cfg(checkpoint_every=75), tmp_path / "o2", display="none")
    assert not os.path.exists(tmp_path / "o2" / "checkpoints")
