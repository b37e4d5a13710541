"""Run integrity: shard checksums in the manifest, `dexfactory check`, refusing to merge unrelated runs."""

from __future__ import annotations

import json

import numpy as np
import pytest
from test_shards import fake_rows
from typer.testing import CliRunner

from dexfactory.data import ShardStore, load_manifest, open_grasps
from dexfactory.data.integrity import check_run, duplicate_rows, file_sha256
from dexfactory.errors import DataError


def _run(tmp_path, name="run", config=None, shards=3, seed=0):
    rng = np.random.default_rng(seed)
    out = tmp_path / name
    store = ShardStore.open(out, config or {"n": 10, "hand": "allegro"}, code_version="test")
    for c in range(shards):
        cols, params = fake_rows(5, rng)
        store.append(cols, params, round=0, chunk=c)
    store.update_state(complete=True)
    return out


def _cli(*args):
    from dexfactory.cli import _add_stage_apps, app

    _add_stage_apps()
    return CliRunner().invoke(app, list(map(str, args)))


def test_manifest_records_each_shards_sha256_and_a_clean_run_checks_ok(tmp_path):
    out = _run(tmp_path)
    manifest = load_manifest(out)
    for s in manifest["shards"]:
        assert s["sha256"] == file_sha256(out / s["file"])
    result = check_run(out)
    assert result.ok and not result.problems
    assert (result.shards, result.verified, result.rows) == (3, 3, 15)
    res = _cli("check", out)
    assert res.exit_code == 0, res.output
    assert "ok" in res.output and "3/3" in res.output


def test_flipped_byte_in_a_shard_is_caught_by_check_and_by_verified_reads(tmp_path):
    out = _run(tmp_path)
    shard = out / "grasps-00001.h5"
    data = bytearray(shard.read_bytes())
    data[len(data) // 2] ^= 0x01
    shard.write_bytes(bytes(data))
    result = check_run(out)
    assert [p.where for p in result.errors] == [str(shard)]
    assert "sha256" in result.errors[0].what and "corrupted" in result.errors[0].what
    res = _cli("check", out)
    assert res.exit_code == 2
    assert "grasps-00001.h5" in res.output and "sha256" in res.output
    with pytest.raises(DataError, match="grasps-00001.h5.*sha256"):
        open_grasps(out, verify=True)


def test_missing_shard_is_caught_with_its_own_message(tmp_path):
    out = _run(tmp_path)
    (out / "grasps-00002.h5").unlink()
    result = check_run(out)
    assert len(result.errors) == 1
    assert result.errors[0].where.endswith("grasps-00002.h5") and "missing" in result.errors[0].what
    res = _cli("check", out)
    assert res.exit_code == 2 and "listed in the manifest" in res.output


def test_manifest_count_mismatch_is_caught_with_its_own_message(tmp_path):
    out = _run(tmp_path)
    path = out / "manifest.json"
    manifest = json.loads(path.read_text())
    manifest["shards"][0]["rows"] += 2
    manifest["total_rows"] += 2
    path.write_text(json.dumps(manifest))
    result = check_run(out)
    messages = [str(p) for p in result.errors]
    assert len(messages) == 1 and "holds 5 rows, the manifest (shards[0].rows) says 7" in messages[0]
    manifest["total_rows"] -= 1  # now the total disagrees with its shards too
    path.write_text(json.dumps(manifest))
    assert any("total_rows" in p.where for p in check_run(out).errors)
    assert _cli("check", out).exit_code == 2


def test_old_manifest_without_checksums_is_a_warning_not_a_failure(tmp_path):
    out = _run(tmp_path)
    path = out / "manifest.json"
    manifest = json.loads(path.read_text())
    for s in manifest["shards"]:
        del s["sha256"]
    path.write_text(json.dumps(manifest))
    result = check_run(out)
    assert result.ok and result.verified == 0
    assert [p.severity for p in result.problems] == ["warning"]
    assert "no checksums recorded" in result.problems[0].what and "written before" in result.problems[0].what
    res = _cli("check", out)
    assert res.exit_code == 0 and "no checksums recorded" in res.output
    assert len(open_grasps(out, verify=True)) == 15  # nothing to verify against: read unchecked


def test_schema_and_duplicate_rows_are_reported(tmp_path):
    out = tmp_path / "dups"
    store = ShardStore.open(out, {"n": 1}, code_version="test")
    cols, params = fake_rows(4, np.random.default_rng(5))
    store.append(cols, params, round=0, chunk=0)
    store.append(cols, params, round=0, chunk=1)  # the same four grasps again
    result = check_run(out)
    assert result.duplicates == 4
    assert any("4 rows repeat another row" in p.what for p in result.errors)
    np.testing.assert_array_equal(duplicate_rows({k: np.concatenate([v, v[:1]]) for k, v in cols.items()}), [4])
    moved = dict(cols, root_pos=cols["root_pos"] + 1e-3)  # a millimetre away: another grasp
    assert len(duplicate_rows({k: np.concatenate([cols[k], moved[k]]) for k in cols})) == 0

    import h5py

    with h5py.File(out / "grasps-00001.h5", "a") as fh:  # an undeclared column slipped in
        fh["bogus"] = np.zeros(4)
    manifest = json.loads((out / "manifest.json").read_text())
    for s in manifest["shards"]:
        del s["sha256"]
    (out / "manifest.json").write_text(json.dumps(manifest))
    assert any("column bogus" in p.where and "not in the grasp record" in p.what for p in check_run(out).errors)


def test_runs_of_different_configs_or_hands_refuse_to_merge(tmp_path):
    a = _run(tmp_path, "a", seed=1)
    b = _run(tmp_path, "b", seed=2)
    both = open_grasps([a, b])
    assert len(both) == 30
    c = _run(tmp_path, "c", config={"n": 11, "hand": "allegro"})
    with pytest.raises(DataError, match=r"different job configs.*\bn\b"):
        open_grasps([a, c])
    rng = np.random.default_rng(3)
    leap = tmp_path / "leap"
    store = ShardStore.open(leap, {"n": 10, "hand": "allegro"}, code_version="test")
    cols, params = fake_rows(5, rng)
    store.append(dict(cols, hand=np.array(["leap"] * 5)), params, round=0, chunk=0)
    with pytest.raises(DataError, match="different hands.*allegro.*leap"):
        open_grasps([a, leap])
