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


def test_schema_declares_every_column_once_with_units_and_meaning():
    from dexfactory.data.record import RECORD, REQUIRED

    names = [c.name for c in RECORD]
    assert len(names) == len(set(names))
    assert set(GRASP_COLUMNS) == set(REQUIRED) and len(REQUIRED) == 25
    for c in RECORD:
        assert c.meaning and np.dtype(c.dtype if c.dtype != "str" else object)
        assert all(isinstance(s, int) or s in ("dof", "C", "S", "H", "W", "K") for s in c.shape), c.name
    # the columns template growth reads are declared, not ad-hoc
    assert {"contact_body", "contact_pos", "contact_normal", "pregrasp_clearance", "replica_success"} <= set(names)
    assert "from the hand into the object" in {c.name: c for c in RECORD}["contact_normal"].meaning


def test_undeclared_column_is_refused_by_builder_and_writer(tmp_path):
    from dexfactory.data.record import build_record

    cols, params = fake_rows(3, np.random.default_rng(4))
    with pytest.raises(DataError, match="not in the grasp record.*record.py"):
        write_shard(tmp_path / "x.h5", dict(cols, my_score=np.zeros(3)), params)
    with pytest.raises(DataError, match="my_score"):
        build_record(3, **cols, my_score=np.zeros(3))
    with pytest.raises(DataError, match="contact_pos"):  # a declared optional column of the wrong rank
        write_shard(tmp_path / "x.h5", dict(cols, contact_pos=np.zeros((3, 3))), params)
    assert not list(tmp_path.iterdir())


def test_builder_casts_to_the_declared_dtypes_and_repeats_scalars():
    from dexfactory.data.record import COLUMNS, build_record

    cols, _ = fake_rows(4, np.random.default_rng(5))
    del cols["hand"], cols["seed"]
    rows = build_record(4, hand="leap", seed=7, **cols)
    assert list(rows) == [c for c in COLUMNS if c in rows]  # record order
    assert rows["hand"].tolist() == ["leap"] * 4 and rows["seed"].tolist() == [7] * 4
    for name, arr in rows.items():
        if COLUMNS[name].dtype != "str":
            assert arr.dtype == np.dtype(COLUMNS[name].dtype), name
    with pytest.raises(DataError, match="row counts"):
        build_record(5, hand="leap", seed=7, **cols)
    with pytest.raises(DataError, match="expected 5"):
        build_record(5, **fake_rows(4, np.random.default_rng(5))[0])


def test_table_grasps_are_the_pose_columns(tmp_path):
    rng = np.random.default_rng(6)
    cols, params = fake_rows(5, rng)
    write_shard(tmp_path / "grasps-00000.h5", cols, params)
    table = open_grasps(tmp_path / "grasps-00000.h5")
    g = table.grasps()
    assert len(g) == 5 and g.root_pos.dtype == np.float64
    np.testing.assert_array_equal(g.squeeze_q, table["squeeze_q"].astype(float))
    np.testing.assert_array_equal(g.object_scale, table["object_scale"].astype(float))
    np.testing.assert_allclose(np.linalg.norm(g.root_quat, axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(g.root_quat * np.linalg.norm(table["root_quat"], axis=1, keepdims=True),
                               table["root_quat"], rtol=1e-6)
    with pytest.raises(DataError, match="squeeze_q"):
        open_grasps(tmp_path / "grasps-00000.h5", columns=["root_pos", "root_quat"]).grasps()


def test_a_shard_written_without_the_builder_still_reads(tmp_path):
    """Shards of older code: h5py datasets of the same names (float64 extras, a missing optional one)."""
    cols, _ = fake_rows(3, np.random.default_rng(7))
    path = tmp_path / "grasps-00000.h5"
    with h5py.File(path, "w") as fh:
        fh.attrs["format"] = "dexfactory-grasps"
        fh.attrs["format_version"] = 1
        for name, values in cols.items():
            arr = np.asarray(values)
            fh.create_dataset(name, data=arr.astype(object) if arr.dtype.kind == "U" else arr,
                              dtype=h5py.string_dtype() if arr.dtype.kind == "U" else None)
        fh.create_dataset("pregrasp_clearance", data=np.full(3, 0.04))
    table = open_grasps(path)
    assert len(table) == 3 and "contact_pos" not in table and table["pregrasp_clearance"].tolist() == [0.04] * 3
    assert table["hand"].tolist() == ["allegro"] * 3 and len(table.grasps()) == 3


def test_architecture_doc_shows_the_declared_schema():
    from dexfactory.data.record import schema_table
    from dexfactory.resources import tree

    doc = (tree("scenes").parent / "docs" / "architecture.md")
    if not doc.exists():
        pytest.skip("docs/ not shipped in this install")
    assert schema_table() in doc.read_text(), "regenerate the table with dexfactory.data.record.schema_table()"
