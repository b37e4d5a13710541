"""Sim demonstration episodes end to end: rollout, schema check (sim + real-module episodes), bad
files, loaders, datasheet. Tiny images and short phases keep it to a few seconds per episode."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys

import h5py
import numpy as np
import pytest
from example_job import write_example_job
from typer.testing import CliRunner

from dexfactory.data.episodes import check_episode_dirs, list_episodes, read_episode, read_sidecar
from dexfactory.data.loaders import EpisodeDataset, GraspDataset, iterate_batches
from dexfactory.episodes import EpisodeConfig, plan_episodes, run_episodes
from dexfactory.errors import DataError

# Short phases (the 2 s hold is the default; here 0.5 s) and 32x24 images.
FAST = dict(width=32, height=24, approach_s=0.3, pregrasp_s=0.2, lift_s=0.5, hold_s=0.5, place_s=0.3, release_s=0.2)
N = 3


@pytest.fixture(scope="module")
def sim_set(tmp_path_factory):
    root = tmp_path_factory.mktemp("episodes")
    job = write_example_job(root / "job", hand="leap")
    cfg = EpisodeConfig(**FAST)
    summary = run_episodes(job, root / "sim", N, cfg, workers=1)
    return job, root / "sim", cfg, summary


@pytest.fixture(scope="module")
def real_set(tmp_path_factory):
    """Real-module episodes: the recorder on the sim stand-in (what `dexfactory real collect` writes)."""
    from dexfactory.real.collect import approach_pose
    from dexfactory.real.profiles import load_hardware, load_reality
    from dexfactory.real.recorder import Recorder
    from dexfactory.real.retarget import Retargeter
    from dexfactory.real.sim import SimRig
    from dexfactory.real.teleop import EpisodeScript, PollingSource, ScriptedOperator
    from dexfactory.scene.hands import load_hand
    from dexfactory.scene.objects import get_object

    out = tmp_path_factory.mktemp("real")
    hand = load_hand("leap")
    rig = SimRig(hand, get_object("cube_5cm"), load_hardware("sim"), load_reality("default"))
    r = Retargeter(hand)
    script = EpisodeScript(approach=0.3, pregrasp=0.2, grasp=0.4, hold=0.3, lift=0.5)
    op = ScriptedOperator(noise_mm=1.0, script=script, seed=0)
    r.calibrate(op.open_keypoints())
    rig.reset()
    wrist, quat = approach_pose("tripod", r, op, rig)
    frames, _ = op.episode("tripod", wrist, wrist_quat=quat)
    meta = {"grasp_type": 14, "object_id": "cube_5cm", "object_category": "box", "operator_id": op.operator_id,
            "success": False}
    res = Recorder(rig, r, rig.limits, out, human_model=op.model).record(
        "real-00000", PollingSource(frames), meta, duration=script.duration, phases=script.phase_at)
    rig.close()
    assert res.status == "complete"
    return out


def test_plan_is_round_robin_and_prefix_stable():
    types = np.array([3, 3, 3, 11, 14, 14])
    plan = plan_episodes(types, 9, seed=0)
    assert plan_episodes(types, 4, seed=0).tolist() == plan[:4].tolist()
    assert sorted(set(types[plan[:3]])) == [3, 11, 14]  # every type before any repeats
    assert (plan_episodes(types, 9, seed=1) != plan).any()


def test_sim_episodes_layout_rates_success_and_randomisation(sim_set):
    _, out, cfg, summary = sim_set
    assert summary.written == N and not summary.failed
    files = list_episodes(out)
    assert [p.name for p in files] == [f"ep-{i:05d}.h5" for i in range(N)]
    assert check_episode_dirs([out]) == {}
    T = cfg.n_steps
    draws = []
    for p in files:
        ep = read_episode(p)
        m = ep.metadata
        assert m["source"] == "sim" and m["operator_id"] == "sim" and m["grasp"]["id"].startswith("grasps-00000.h5:")
        assert ep.joint_positions.shape == ep.actions.shape == (T, 16) and np.allclose(np.diff(ep.timestamps), 0.05)
        assert set(ep.images) == {"overview", "wrist"} and ep.images["overview"].shape == (T, 24, 32, 3)
        assert ep.depth["wrist"].shape == (T, 24, 32) and ep.depth["wrist"].dtype == np.uint16
        assert ep.images["overview"].std() > 1.0 and ep.depth["overview"].max() > 0
        assert set(ep.tactile) == {"thumb", "index", "middle"} and ep.tactile["thumb"].shape[0] == T
        # joints come from a 100 Hz source, tactile from 30 Hz; both aligned to the 20 Hz ticks
        raw_t = ep.extras["raw/joint_t"]
        assert abs(1.0 / np.diff(raw_t).mean() - 100.0) < 1e-6 and abs(1 / np.diff(ep.extras["raw/tactile_t"]).mean() - 30) < 1
        bounds = read_sidecar(out)
        q = bounds.denormalize(ep.joint_positions)
        k = np.searchsorted(raw_t, ep.timestamps[5])
        np.testing.assert_allclose(q[5], ep.extras["raw/joint_position"][k], atol=1e-5)
        # the object rests on the randomised table top, and rises by the lift height when held
        rise = ep.extras["object_pose"][:, 2] - ep.extras["object_pose"][0, 2]
        if m["success"]:
            assert rise.max() > cfg.lift_height - cfg.lift_tolerance
        draws.append(m["randomization"])
        assert set(m["cameras"]) == {"overview", "wrist"}
    assert sum(read_episode(p, images=False).metadata["success"] for p in files) >= 1
    assert len({d["table_height"] for d in draws}) == N and len({d["light_intensity"] for d in draws}) == N


def test_randomisation_is_applied_to_the_model_and_cameras(leap):
    from dexfactory.episodes.rollout import _visual_setup, apply_world_params, camera_poses
    from dexfactory.randomize import draw, load_preset
    from dexfactory.scene.objects import get_object
    from dexfactory.validate.lift import tabletop_physics, tabletop_scene

    scene = tabletop_scene(leap, get_object("cube_5cm"), 1.0, tabletop_physics(timestep=0.002))
    p = draw(load_preset("default"), 1, 3)
    m = apply_world_params(scene, p)
    assert np.allclose(m.pair_friction[scene.hand_pairs, 0], p.friction[0])
    assert np.isclose(m.body_mass[scene.object_body], p.object_mass[0])
    assert np.allclose(m.actuator_gainprm[scene.actuator_ids, 0], scene.nominal_kp[scene.actuator_ids] * p.actuator_gain[0])
    table = m.geom("table").id
    assert np.isclose(m.geom_pos[table, 2], scene.model.geom_pos[table, 2] + p.table_height[0])
    light0 = m.light_diffuse.copy()
    _visual_setup(scene, m, 1.3, 32, 24)
    assert np.allclose(m.light_diffuse, light0 * 1.3)
    cfg = EpisodeConfig(cameras=["overview", "overhead"])
    a = camera_poses(cfg, p, np.zeros(3), np.random.default_rng(0))
    b = camera_poses(cfg, p, np.zeros(3), np.random.default_rng(1))
    assert not np.allclose(a["overview"].lookat, b["overview"].lookat)


def test_rerun_skips_done_episodes_and_refuses_another_config(sim_set):
    job, out, cfg, _ = sim_set
    mtime = list_episodes(out)[0].stat().st_mtime_ns
    again = run_episodes(job, out, N, cfg, workers=1)
    assert again.written == 0 and again.skipped == N and list_episodes(out)[0].stat().st_mtime_ns == mtime
    assert json.loads((out / "episodes.json").read_text())["config_hash"] == cfg.digest()
    with pytest.raises(DataError, match="another --out"):
        run_episodes(job, out, N, cfg.model_copy(update={"seed": 7}), workers=1)


def test_a_killed_run_resumes_to_the_same_episode(sim_set, tmp_path):
    """A kill mid-write leaves a .partial (never a finished-looking file); the rerun redoes that episode only."""
    from dexfactory.data.episodes import PARTIAL_SUFFIX, read_episode

    job, out, cfg, _ = sim_set
    killed = tmp_path / "killed"
    shutil.copytree(out, killed)
    lost = sorted(killed.glob("ep-*.h5"))[1]
    lost.unlink()
    lost.with_name(lost.name + PARTIAL_SUFFIX).write_bytes(b"\x89HDF half-written")
    again = run_episodes(job, killed, N, cfg, workers=1)
    assert again.written == 1 and again.skipped == N - 1 and not list(killed.glob("*" + PARTIAL_SUFFIX))
    a, b = read_episode(out / lost.name), read_episode(lost)
    np.testing.assert_array_equal(a.joint_positions, b.joint_positions)
    np.testing.assert_array_equal(a.images["overview"], b.images["overview"])
    runs = json.loads((killed / "episodes.json").read_text())["runs"]
    assert [r["written"] for r in runs][-2:] == [0, 1] and runs[-1]["seconds"] > 0


def _cli(*args):
    import typer

    from dexfactory.data import cli as data_cli

    app = typer.Typer()
    for name in ("check_episodes", "split", "datasheet"):
        app.command(name.replace("_", "-"))(getattr(data_cli, name))
    return CliRunner().invoke(app, [str(a) for a in args])


def test_check_episodes_passes_on_sim_and_real_module_episodes(sim_set, real_set):
    _, sim, _, _ = sim_set
    r = _cli("check-episodes", sim, real_set)
    assert r.exit_code == 0, r.output
    assert f"{N + 1} episodes" in r.output


def test_bad_files_get_one_error_naming_file_and_path(sim_set, real_set, tmp_path):
    _, sim, _, _ = sim_set
    bad = tmp_path / "bad"
    shutil.copytree(sim, bad)
    files = list_episodes(bad)
    data = files[0].read_bytes()
    files[0].write_bytes(data[: len(data) // 3])                             # truncated HDF5
    with h5py.File(files[1], "a") as f:
        a = f["actions"][()]
        del f["actions"]
        f["actions"] = a.astype(np.float64)                                 # wrong dtype
        del f["observations/tactile"]                                       # missing group
    report = check_episode_dirs([bad])
    assert set(report) == {files[0], files[1]}
    assert report[files[0]][0].startswith("/: cannot open as HDF5")
    assert any(p.startswith("/actions: float64") for p in report[files[1]])
    assert "/observations/tactile: missing group" in report[files[1]]
    with pytest.raises(DataError, match="ep-00001.h5: not a valid episode: .*?/actions: float64"):
        read_episode(files[1])
    with pytest.raises(DataError, match=r"ep-00000.h5: not a valid episode: /: cannot open"):
        EpisodeDataset(bad)
    # A real set recorded in another joint order than the sim set: named by its sidecar.
    other = tmp_path / "real_reordered"
    shutil.copytree(real_set, other)
    side = json.loads((other / "normalization.json").read_text())
    for k in ("joint_names", "lower", "upper"):
        side[k] = side[k][4:] + side[k][:4]
    (other / "normalization.json").write_text(json.dumps(side))
    report = check_episode_dirs([sim, other])
    assert any("joint_names: order" in p for p in report[other / "normalization.json"])
    assert any("/observations/joint_positions: joint order" in p for p in report[list_episodes(other)[0]])
    with pytest.raises(DataError, match="normalization.json: joint_names order"):
        EpisodeDataset([sim, other])
    r = subprocess.run([sys.executable, "-m", "dexfactory.cli", "check-episodes", str(bad)], capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 2 and "ep-00000.h5: /: cannot open as HDF5" in r.stderr and "Traceback" not in r.stderr
    assert not list(bad.glob("*.partial"))


def test_episode_loader_windows_padding_and_batches(sim_set):
    _, sim, cfg, _ = sim_set
    ds = EpisodeDataset(sim, obs_horizon=2, action_horizon=8, depth=True)
    T = cfg.n_steps
    assert len(ds) == N * T
    s0 = ds[0]
    assert s0["obs_is_pad"].tolist() == [True, False] and not s0["action_is_pad"].any()
    np.testing.assert_array_equal(s0["joint_positions"][0], s0["joint_positions"][1])  # padded by repetition
    last = ds[T - 1]
    assert last["action_is_pad"].tolist() == [False] + [True] * 7
    np.testing.assert_array_equal(last["actions"][-1], read_episode(list_episodes(sim)[0], images=False).actions[-1])
    batches = list(iterate_batches(ds, 5, shuffle=True, seed=0, drop_last=True))
    assert len(batches) == (N * T) // 5
    b = batches[0]
    assert b["joint_positions"].shape == (5, 2, 16) and b["actions"].shape == (5, 8, 16)
    assert b["images/overview"].shape == (5, 2, 24, 32, 3) and b["depth/wrist"].shape == (5, 2, 24, 32)
    assert b["tactile/thumb"].shape[:2] == (5, 2) and b["grasp_type"].shape == (5,)
    again = next(iterate_batches(ds, 5, shuffle=True, seed=0))
    np.testing.assert_array_equal(again["t"], b["t"])
    assert not (next(iterate_batches(ds, 5, shuffle=True, seed=1))["t"] == b["t"]).all()


def test_grasp_loader_and_split_filter(sim_set, tmp_path):
    from dexfactory.data.splits import split_directory

    job, _, _, _ = sim_set
    bounds = read_sidecar(sim_set[1])
    ds = GraspDataset(job, bounds=bounds)
    assert len(ds) == 10
    b = next(iterate_batches(ds, 4, seed=0))
    assert b["grasp_q"].shape == (4, 16) and b["grasp_q"].dtype == np.float32 and np.abs(b["grasp_q"]).max() <= 1
    split_directory(job, seed=0)
    parts = {s: GraspDataset(job, split=s) for s in ("train", "val", "test")}
    assert sum(len(p) for p in parts.values()) == 10 and len(parts["val"]) >= 1
    assert not set(parts["train"].ids) & set(parts["test"].ids)


def test_split_and_datasheet_commands(sim_set, tmp_path):
    _, sim, _, _ = sim_set
    assert _cli("split", sim, "--seed", 0).exit_code == 0
    r = _cli("datasheet", sim, "--out", tmp_path / "sheet.md")
    assert r.exit_code == 0, r.output
    text = (tmp_path / "sheet.md").read_text()
    for heading in ("## Per grasp type", "## Per object category", "## Splits", "## Randomisation", "## Quality",
                    "## Known limits"):
        assert heading in text
    assert f"episodes: **{N}** (sim {N})" in text and f"{N} of {N} files pass" in text
    assert "| friction |" in text and "object_scale" not in text.split("## Randomisation")[1].split("## Quality")[0]


def test_torch_dataset_batches_with_a_dataloader(sim_set):
    torch = pytest.importorskip("torch")
    from dexfactory.data.loaders import torch_dataset

    ds = torch_dataset(EpisodeDataset(sim_set[1], obs_horizon=2, action_horizon=4, cameras=["overview"]))
    b = next(iter(torch.utils.data.DataLoader(ds, batch_size=3, shuffle=False)))
    assert tuple(b["actions"].shape) == (3, 4, 16) and tuple(b["images/overview"].shape) == (3, 2, 24, 32, 3)


def test_torch_dataset_without_torch_is_one_clear_error(sim_set, monkeypatch):
    import builtins

    from dexfactory.data.loaders import torch_dataset

    real_import = builtins.__import__

    def no_torch(name, *a, **k):
        if name == "torch" or name.startswith("torch."):
            raise ImportError("no torch")
        return real_import(name, *a, **k)

    monkeypatch.setattr(builtins, "__import__", no_torch)
    with pytest.raises(DataError, match=r"dexfactory\[torch\]"):
        torch_dataset(GraspDataset(sim_set[0]))
