"""Exporters: each format read back by its consumer's own library (LeRobot, TFDS, robomimic)."""

from __future__ import annotations

import json
import subprocess
import sys

import h5py
import numpy as np
import pytest

from dexfactory.data.episodes import EpisodeData, NormBounds, read_episode, write_episode
from dexfactory.errors import DataError

FPS = 20
CAMS = {"overview": (32, 48), "wrist": (32, 48)}
FINGERS = {"thumb": (6, 8), "index": (6, 8), "middle": (6, 8)}
LENGTHS = (10, 8, 12)


def make_episode(bounds: NormBounds, T: int, k: int, *, real: bool = False, cams=CAMS) -> EpisodeData:
    rng = np.random.default_rng(k)
    lo, hi = bounds.lower, bounds.upper
    q = lo + (hi - lo) * rng.uniform(0.1, 0.9, (T, len(lo)))
    yy, xx = np.mgrid[0:1:1j * 64, 0:1:1j * 64]
    images = {}
    for c, (h, w) in cams.items():
        # Smooth frames that move over time: lossy video keeps them close to the source.
        base = np.stack([yy, xx, 0.5 * (yy + xx)], -1)[:h, :w]
        images[c] = np.stack([(255 * np.clip(base * (0.5 + 0.5 * t / T) + 0.1 * k, 0, 1)) for t in range(T)]).astype(np.uint8)
    tactile = {f: rng.integers(0, 255, (T,) + s, dtype=np.uint8) for f, s in FINGERS.items()}
    meta = {"grasp_type": [2, 24, 11][k % 3], "object_id": ["mug", "soda_can", "tennis_ball"][k % 3],
            "object_category": "household", "success": k != 1, "operator_id": "op_a" if real else "sim",
            "source": "real" if real else "sim", "practice": False}
    depth = {"overview": rng.integers(200, 1500, (T,) + cams["overview"], dtype=np.uint16)} if "overview" in cams else {}
    return EpisodeData(timestamps=np.arange(T) / FPS, joint_positions=q, joint_torques=rng.normal(0, 0.2, q.shape),
                       actions=np.clip(q + 0.01, lo, hi), metadata=meta, images=images, tactile=tactile, depth=depth,
                       human_keypoints=rng.normal(size=(T, 25, 3)) if real else None,
                       residual_mm=rng.uniform(0, 2, T) if real else None)


@pytest.fixture(scope="module")
def episodes(tmp_path_factory, leap):
    d = tmp_path_factory.mktemp("episodes")
    bounds = NormBounds.from_hand(leap)
    for k, T in enumerate(LENGTHS):
        write_episode(d / f"ep-{k:03d}.h5", make_episode(bounds, T, k, real=k == 2), bounds)
    return d


def source(episodes_dir):
    from dexfactory.data.episodes import list_episodes

    return [read_episode(p) for p in list_episodes(episodes_dir)]


def import_torchvision():
    """Import torchvision under the CPU torch CI installs.

    The registry's torchvision wheel is built against CUDA torch: with a CPU torch its C++ ops do
    not load, and its import then registers fake kernels for two ops it never defined. Define
    their schemas and import again (LeRobot's and robomimic's dataset code call no torchvision op).
    """
    pytest.importorskip("torch")
    try:
        import torchvision  # noqa: F401
    except RuntimeError:
        import torch

        for name in [m for m in sys.modules if m == "torchvision" or m.startswith("torchvision.")]:
            del sys.modules[name]
        for op in ("nms", "qnms"):
            torch.library.define(f"torchvision::{op}", "(Tensor dets, Tensor scores, float iou_threshold) -> Tensor")
        import torchvision  # noqa: F401


def test_lerobot_round_trip(episodes, tmp_path, leap):
    pytest.importorskip("av")
    pytest.importorskip("lerobot")
    import_torchvision()
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    from dexfactory.data.export.lerobot import export_lerobot

    out = export_lerobot(episodes, tmp_path / "lerobot")
    ds = LeRobotDataset("dexfactory/test", root=out, delta_timestamps={"action": [0.0, 0.05, 0.1]})
    src = source(episodes)
    assert ds.fps == FPS and ds.num_episodes == 3 and len(ds) == sum(LENGTHS)
    assert ds.meta.features["action"]["shape"] == (16,)
    assert ds.meta.robot_type == "leap"
    assert sorted(ds.meta.video_keys) == ["observation.images.overview", "observation.images.wrist"]
    i = 0
    for e, ep in enumerate(src):
        for t in range(len(ep.timestamps)):
            item = ds[i]
            assert item["episode_index"].item() == e and item["frame_index"].item() == t
            assert item["timestamp"].item() == pytest.approx(t / FPS)
            np.testing.assert_array_equal(item["observation.state"].numpy(), ep.joint_positions[t])
            np.testing.assert_array_equal(item["observation.effort"].numpy(), ep.joint_torques[t])
            chunk = item["action"].numpy()  # (3, 16): action chunking through LeRobot's delta_timestamps
            np.testing.assert_array_equal(chunk[0], ep.actions[t])
            np.testing.assert_array_equal(chunk[2], ep.actions[min(t + 2, len(ep.timestamps) - 1)])
            np.testing.assert_array_equal(item["observation.tactile.thumb"].numpy(), ep.tactile["thumb"][t])
            np.testing.assert_array_equal(item["observation.depth.overview"].numpy(), ep.depth["overview"][t])
            for cam in CAMS:
                frame = item[f"observation.images.{cam}"].numpy()  # (3, H, W) float in [0, 1], decoded from MP4
                assert frame.shape == (3,) + CAMS[cam]
                err = np.abs(frame.transpose(1, 2, 0) * 255 - ep.images[cam][t]).mean()
                assert err < 4.0, (cam, e, t, err)
            assert "grasp" in item["task"]
            i += 1
    allact = np.concatenate([ep.actions for ep in src])
    np.testing.assert_allclose(ds.meta.stats["action"]["max"], allact.max(0), rtol=1e-6)
    np.testing.assert_allclose(ds.meta.stats["action"]["mean"], allact.mean(0), rtol=1e-5)
    info = json.loads((out / "meta/info.json").read_text())
    assert info["dexfactory"]["normalization"]["joint_names"] == list(leap.joint_names)


def test_rlds_round_trip(episodes, tmp_path):
    tfds = pytest.importorskip("tensorflow_datasets")
    from dexfactory.data.export.rlds import export_rlds

    ds_dir = export_rlds(episodes, tmp_path / "rlds")
    builder = tfds.builder_from_directory(str(ds_dir))
    steps_spec = builder.info.features["steps"]
    assert steps_spec["action"].shape == (16,)  # the extended (not 7-DoF) action
    src = source(episodes)
    got = list(tfds.as_numpy(builder.as_dataset(split="train")))
    assert len(got) == 3
    for ep, g in zip(src, got):
        steps = list(g["steps"])
        assert len(steps) == len(ep.timestamps)
        act = np.stack([s["action"] for s in steps])
        np.testing.assert_array_equal(act, ep.actions)
        np.testing.assert_array_equal(np.stack([s["observation"]["joint_positions"] for s in steps]), ep.joint_positions)
        np.testing.assert_array_equal(np.stack([s["observation"]["image_wrist"] for s in steps]), ep.images["wrist"])
        np.testing.assert_array_equal(np.stack([s["observation"]["tactile_index"] for s in steps]), ep.tactile["index"])
        np.testing.assert_array_equal(np.stack([s["observation"]["depth_overview"][..., 0] for s in steps]), ep.depth["overview"])
        assert [bool(s["is_first"]) for s in steps].count(True) == 1 and bool(steps[-1]["is_last"])
        assert steps[-1]["reward"] == float(ep.metadata["success"])
        np.testing.assert_allclose([s["timestamp"] for s in steps], ep.timestamps)
        m = g["episode_metadata"]
        assert m["object_id"].decode() == ep.metadata["object_id"] and bool(m["success"]) == ep.metadata["success"]
        assert m["source"].decode() == ep.metadata["source"]
    assert json.loads((ds_dir / "dexfactory.json").read_text())["fps"] == FPS


def test_robomimic_round_trip(episodes, tmp_path):
    pytest.importorskip("robomimic")
    import_torchvision()
    import robomimic.utils.file_utils as FileUtils
    import robomimic.utils.obs_utils as ObsUtils
    from robomimic.utils.dataset import SequenceDataset

    from dexfactory.data.export.robomimic import export_robomimic

    path = export_robomimic(episodes, tmp_path / "robomimic")
    env = FileUtils.get_env_metadata_from_dataset(str(path))
    assert env["env_kwargs"]["fps"] == FPS and len(env["env_kwargs"]["joint_names"]) == 16
    keys = env["env_kwargs"]["obs_keys"]
    ObsUtils.initialize_obs_utils_with_obs_specs({"obs": keys})
    shapes = FileUtils.get_shape_metadata_from_dataset(str(path), all_obs_keys=sum(keys.values(), []))
    assert shapes["ac_dim"] == 16 and shapes["all_shapes"]["overview_image"] == [3, 32, 48]
    src = source(episodes)
    ds = SequenceDataset(str(path), obs_keys=sum(keys.values(), []), dataset_keys=("actions", "rewards", "dones"),
                         seq_length=4, pad_seq_length=True, load_next_obs=True)
    try:
        assert len(ds) == sum(LENGTHS)
        start = 0
        for ep in src:
            item = ds[start + 1]  # steps 1..4 of this demo
            np.testing.assert_array_equal(item["actions"], ep.actions[1:5])
            np.testing.assert_array_equal(item["obs"]["joint_positions"], ep.joint_positions[1:5])
            np.testing.assert_array_equal(item["next_obs"]["joint_positions"], ep.joint_positions[2:6])
            np.testing.assert_array_equal(item["obs"]["wrist_image"], ep.images["wrist"][1:5])
            np.testing.assert_array_equal(item["obs"]["tactile_thumb"][..., 0], ep.tactile["thumb"][1:5])
            np.testing.assert_array_equal(item["obs"]["overview_depth"][..., 0], ep.depth["overview"][1:5])
            start += len(ep.timestamps)
    finally:
        ds.close_and_delete_hdf5_handle()
    with h5py.File(path, "r") as f:
        train = {d.decode() for d in f["mask/train"][()]}
        valid = {d.decode() for d in f["mask/valid"][()]}
        assert train | valid == set(f["data"]) and not train & valid and valid
        assert [d.decode() for d in f["mask/real"][()]] == ["demo_2"]
        last = f["data/demo_0/dones"][()]
        assert last[-1] == 1 and last[:-1].sum() == 0


def test_bad_sets_fail_whole_and_leave_nothing(episodes, tmp_path, leap, allegro):
    from dexfactory.data.export.robomimic import export_robomimic

    bad = tmp_path / "bad"
    bounds = NormBounds.from_hand(leap)
    write_episode(bad / "a.h5", make_episode(bounds, 6, 0), bounds)
    write_episode(bad / "b.h5", make_episode(bounds, 6, 1, cams={"overview": (32, 48)}), bounds)
    with pytest.raises(DataError, match=r"b\.h5.*observations/images"):
        export_robomimic(bad, tmp_path / "out")
    assert not (tmp_path / "out").exists()
    assert not [p for p in tmp_path.iterdir() if "partial" in p.name]

    (bad / "b.h5").unlink()
    (bad / "c.h5").write_bytes(b"not hdf5")  # a truncated / foreign file
    with pytest.raises(DataError, match=r"c\.h5.*cannot open"):
        export_robomimic(bad, tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_failure_mid_export_removes_the_staging_directory(tmp_path, leap):
    pytest.importorskip("av")
    pytest.importorskip("pyarrow")
    from dexfactory.data.export.lerobot import export_lerobot

    d = tmp_path / "odd"
    bounds = NormBounds.from_hand(leap)
    write_episode(d / "a.h5", make_episode(bounds, 4, 0, cams={"overview": (31, 48)}), bounds)
    with pytest.raises(DataError, match="must be even"):  # raised after the episode's parquet was written
        export_lerobot(d, tmp_path / "out")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["odd"]


def test_cli_export_and_errors(episodes, tmp_path):
    from typer.testing import CliRunner

    from dexfactory.cli import _add_stage_apps, app

    _add_stage_apps()
    runner = CliRunner()
    r = runner.invoke(app, ["export", "robomimic", str(episodes), "--out", str(tmp_path / "rm")])
    assert r.exit_code == 0, r.output
    assert (tmp_path / "rm/dataset.hdf5").exists() and "3/3 episodes" in r.output
    r = subprocess.run([sys.executable, "-m", "dexfactory.cli", "export", "robomimic", str(episodes), "--out",
                        str(tmp_path / "rm")], capture_output=True, text=True, timeout=300)
    assert r.returncode == 2 and "already exists" in r.stderr and "Traceback" not in r.stderr
    before = (tmp_path / "rm/dataset.hdf5").stat().st_ino
    r = runner.invoke(app, ["export", "robomimic", str(episodes), "--out", str(tmp_path / "rm"), "--overwrite"])
    assert r.exit_code == 0, r.output
    assert (tmp_path / "rm/dataset.hdf5").stat().st_ino != before  # replaced whole, once complete
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rm"]


def test_split_manifest_carries_into_every_format(episodes, tmp_path):
    """A ``splits.json`` beside the episodes (``dexfactory split``) becomes each format's own splits."""
    import shutil

    pq = pytest.importorskip("pyarrow.parquet")
    tfds = pytest.importorskip("tensorflow_datasets")
    pytest.importorskip("av")
    from dexfactory.data.export.lerobot import export_lerobot
    from dexfactory.data.export.rlds import export_rlds
    from dexfactory.data.export.robomimic import export_robomimic
    from dexfactory.data.splits import write_split_manifest

    d = tmp_path / "eps"
    shutil.copytree(episodes, d)
    write_split_manifest(d, ["ep-000.h5", "ep-001.h5", "ep-002.h5"], ["test", "train", "val"])

    root = export_lerobot(d, tmp_path / "lerobot")
    info = json.loads((root / "meta/info.json").read_text())
    assert info["splits"] == {"train": "0:1", "val": "1:2", "test": "2:3"}
    eps = pq.read_table(root / "meta/episodes/chunk-000/file-000.parquet").to_pydict()
    assert eps["source_file"] == ["ep-001.h5", "ep-002.h5", "ep-000.h5"] and eps["split"] == ["train", "val", "test"]

    with h5py.File(export_robomimic(d, tmp_path / "rm"), "r") as f:
        masks = {k: [x.decode() for x in f[f"mask/{k}"][()]] for k in f["mask"]}
        assert masks["train"] == ["demo_0"] and masks["valid"] == ["demo_1"] and masks["test"] == ["demo_2"]
        assert f["data/demo_2"].attrs["source_file"] == "ep-000.h5"

    builder = tfds.builder_from_directory(str(export_rlds(d, tmp_path / "rlds")))
    assert {k: v.num_examples for k, v in builder.info.splits.items()} == {"train": 1, "val": 1, "test": 1}
    (ep,) = tfds.as_numpy(builder.as_dataset(split="test"))
    assert ep["episode_metadata"]["file_path"].decode().endswith("ep-000.h5")

    (d / "extra.h5").write_bytes((d / "ep-000.h5").read_bytes())  # an episode the manifest does not list
    with pytest.raises(DataError, match=r"splits\.json.*extra\.h5"):
        export_robomimic(d, tmp_path / "rm2")
