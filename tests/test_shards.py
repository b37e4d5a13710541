"""Grasp shards: round trip, filters, atomic writes, resume bookkeeping, config-hash guard."""

from __future__ import annotations

import json

import h5py
import numpy as np
import pytest

from dexfactory.data import ShardStore, load_manifest, open_grasps, read_shard, write_shard
from dexfactory.data.shards import GRASP_COLUMNS
from dexfactory.errors import DataError

DOF, FINGERS, H, W, K = 16, 3, 8, 6, 2


def fake_rows(n: int, rng: np.random.Generator, types=(11, 24), cats=("ball", "mug")) -> tuple[dict, dict]:
    """A batch of grasp rows with every record column (values are arbitrary but typed)."""
    cols = {
        "hand": np.array(["allegro"] * n),
        "object_id": np.array([f"obj{i % 3}" for i in range(n)]),
        "object_category": np.array([cats[i % len(cats)] for i in range(n)]),
        "object_scale": rng.uniform(0.8, 1.2, n),
        "grasp_type": np.array([types[i % len(types)] for i in range(n)]),
        "root_pos": rng.normal(size=(n, 3)),
        "root_quat": rng.normal(size=(n, 4)),
        "pregrasp_q": rng.normal(size=(n, DOF)),
        "grasp_q": rng.normal(size=(n, DOF)),
        "squeeze_q": rng.normal(size=(n, DOF)),
        "success": rng.random(n) > 0.5,
        "soft_success": rng.random(n),
        "disp": rng.random((n, 6)),
        "rot_deg": rng.random((n, 6)),
        "q1": rng.random(n),
        "n_contacts": rng.integers(0, 10, n),
        "finger_contacts": rng.integers(0, 32, n),
        "max_penetration": rng.random(n) * 1e-3,
        "qp_residual": rng.random(n) * 1e-3,
        "tactile_depth": rng.random((n, FINGERS, H, W)),
        "tactile_contact": rng.random((n, FINGERS, H, W)) > 0.7,
        "seed": rng.integers(0, 2**40, n),
        "template_id": np.array([f"t{i}" for i in range(n)]),
        "generation": rng.integers(0, 3, n),
        "code_version": np.array(["0.1.0"] * n),
    }
    params = {"friction": rng.random((n, K, 3)), "object_mass": rng.random((n, K))}
    return cols, params


def test_round_trip_preserves_every_column(tmp_path):
    rng = np.random.default_rng(0)
    cols, params = fake_rows(7, rng)
    path = tmp_path / "grasps-00000.h5"
    assert write_shard(path, cols, params) == 7
    assert not list(tmp_path.glob("*.tmp"))
    back, back_params = read_shard(path)
    assert set(back) == set(GRASP_COLUMNS)
    for name, (dtype, _) in GRASP_COLUMNS.items():
        if dtype == "str":
            assert back[name].tolist() == cols[name].tolist(), name
        else:
            np.testing.assert_allclose(back[name], np.asarray(cols[name]).astype(dtype), err_msg=name)
            assert back[name].dtype == np.dtype(dtype), name
    np.testing.assert_allclose(back_params["friction"], params["friction"])
    with h5py.File(path) as fh:
        assert fh["tactile_depth"].compression == "lzf"


def test_missing_column_or_ragged_rows_is_a_data_error(tmp_path):
    cols, params = fake_rows(4, np.random.default_rng(1))
    bad = dict(cols)
    del bad["squeeze_q"]
    with pytest.raises(DataError, match="squeeze_q"):
        write_shard(tmp_path / "x.h5", bad, params)
    ragged = dict(cols, q1=cols["q1"][:3])
    with pytest.raises(DataError, match="row counts"):
        write_shard(tmp_path / "x.h5", ragged, params)
    assert not list(tmp_path.iterdir())


def test_store_manifest_counts_and_filters(tmp_path):
    rng = np.random.default_rng(2)
    store = ShardStore.open(tmp_path, {"n": 10, "hand": "allegro"}, code_version="0.1.0")
    a, pa = fake_rows(6, rng)
    b, pb = fake_rows(5, rng, types=(1,), cats=("bottle",))
    store.append(a, pa, round=0, chunk=0)
    store.append(b, pb, round=0, chunk=1)
    empty = {k: v[:0] for k, v in a.items()}
    store.append(empty, {k: v[:0] for k, v in pa.items()}, round=1, chunk=0)
    manifest = load_manifest(tmp_path)
    assert manifest["total_rows"] == 11
    assert [s["file"] for s in manifest["shards"]] == ["grasps-00000.h5", "grasps-00001.h5", None]
    assert manifest["total_success"] == int(a["success"].sum() + b["success"].sum())
    counts = {(c["grasp_type"], c["object_category"]): c["rows"] for c in manifest["counts"]}
    assert counts == {(11, "ball"): 3, (24, "mug"): 3, (1, "bottle"): 5}
    assert store.completed_chunks() == {(0, 0), (0, 1), (1, 0)}

    everything = open_grasps(tmp_path)
    assert len(everything) == 11
    assert len(everything.params["friction"]) == 11
    only_one = open_grasps(tmp_path, grasp_type=1)
    assert len(only_one) == 5 and set(only_one["object_category"]) == {"bottle"}
    mugs_ok = open_grasps(tmp_path, category="mug", success=True)
    assert set(mugs_ok["grasp_type"]) <= {24} and mugs_ok["success"].all()
    assert len(mugs_ok) == int(sum(a["success"][i] for i in range(6) if a["object_category"][i] == "mug"))
    by_name = open_grasps(tmp_path, grasp_type="power sphere")
    assert set(by_name["grasp_type"]) == {11}
    with pytest.raises(DataError, match="already stored"):
        store.append(a, pa, round=0, chunk=0)


def test_resume_drops_unlisted_files_and_checks_config(tmp_path):
    rng = np.random.default_rng(3)
    config = {"n": 10, "hand": "allegro"}
    store = ShardStore.open(tmp_path, config)
    a, pa = fake_rows(4, rng)
    store.append(a, pa, round=0, chunk=0)
    # A shard renamed into place just before a kill (manifest not yet updated) and a temp file.
    write_shard(tmp_path / "grasps-00001.h5", a, pa)
    (tmp_path / "grasps-00002.h5.tmp").write_bytes(b"partial")
    resumed = ShardStore.open(tmp_path, dict(config))
    assert resumed.completed_chunks() == {(0, 0)}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["grasps-00000.h5", "manifest.json"]
    assert len(open_grasps(tmp_path)) == 4
    with pytest.raises(DataError, match="different config.*\\bn\\b"):
        ShardStore.open(tmp_path, {"n": 11, "hand": "allegro"})


def test_reader_rejects_missing_or_foreign_files(tmp_path):
    with pytest.raises(DataError, match="no manifest"):
        open_grasps(tmp_path)
    (tmp_path / "manifest.json").write_text(json.dumps({"format": "other"}))
    with pytest.raises(DataError, match="not a dexfactory grasp manifest"):
        open_grasps(tmp_path)
    with h5py.File(tmp_path / "foreign.h5", "w") as fh:
        fh["x"] = np.zeros(3)
    with pytest.raises(DataError, match="not a dexfactory grasp shard"):
        open_grasps(tmp_path / "foreign.h5")
